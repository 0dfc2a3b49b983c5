// edmd: event-driven hard-sphere engine. See docs/cli.md.
#include "driver.hpp"
#include "engine.hpp"

int main(int argc, char** argv) { return gg::cli_main(argc, argv, gg::edmd::engine_info()); }
