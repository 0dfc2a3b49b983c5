// softdem: soft-sphere DEM engine (Walton-Braun + Cundall-Strack). See docs/cli.md.
#include "driver.hpp"
#include "engine.hpp"
#include "impact.hpp"

int main(int argc, char** argv) {
    const gg::EngineInfo info{"softdem", gg::softdem::run, gg::softdem::validate, gg::softdem::describe,
                              gg::softdem::max_threads(), "this build has no OpenMP (cmake -DGG_OPENMP=ON)",
                              gg::softdem::warnings, gg::softdem::impact_table};
    return gg::cli_main(argc, argv, info);
}
