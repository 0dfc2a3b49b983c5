// edmd: event-driven hard-sphere engine. See docs/cli.md.
#include "driver.hpp"
#include "engine.hpp"

int main(int argc, char** argv) {
    const gg::EngineInfo info{"edmd", gg::edmd::run, gg::edmd::validate, gg::edmd::describe};
    return gg::cli_main(argc, argv, info);
}
