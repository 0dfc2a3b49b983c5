#pragma once
// Stop requests by SIGINT/SIGTERM, shared by every long loop of the toolkit (the engines, the
// initial-state builder): the handler only records the signal, and the loops poll it at points
// where they can stop cleanly (docs/cli.md, "Checkpoints and restarts").
namespace gg {

/// Installs the SIGINT/SIGTERM handlers (idempotent) and ignores SIGXFSZ, so that a write past
/// a file-size limit fails with an error the writer reports instead of killing the process.
void install_stop_handlers();
/// The signal that asked the run to stop, or 0.
int stop_signal();
inline bool stop_requested() { return stop_signal() != 0; }
/// Forgets a recorded signal (tests).
void clear_stop_request();

} // namespace gg
