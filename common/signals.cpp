#include "signals.hpp"

#include <csignal>

namespace gg {
namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int sig) { g_signal = sig; }
} // namespace

void install_stop_handlers() {
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    std::signal(SIGXFSZ, SIG_IGN);
}

int stop_signal() { return static_cast<int>(g_signal); }

void clear_stop_request() { g_signal = 0; }

} // namespace gg
