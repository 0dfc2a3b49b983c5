// edmd: event-driven hard-sphere engine. See docs/cli.md.
#include "driver.hpp"
#include "engine.hpp"

int main(int argc, char** argv) {
    const gg::EngineInfo info{"edmd", gg::edmd::run, gg::edmd::validate, gg::edmd::describe, 1,
                              "event-driven dynamics processes one event at a time (use softdem for threads)"};
    return gg::cli_main(argc, argv, info);
}
