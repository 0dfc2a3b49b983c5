// softdem: soft-sphere DEM engine (Walton-Braun + Cundall-Strack). See docs/cli.md.
#include "driver.hpp"
#include "engine.hpp"

int main(int argc, char** argv) { return gg::cli_main(argc, argv, gg::softdem::engine_info()); }
