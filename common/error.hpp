#pragma once
// Error kinds and the exit codes of the command-line contract (docs/cli.md):
//   ConfigError -> 2 (usage, scene file, values), PhysicsError -> 3 (collapse, unstable step),
//   IoError -> 1 (files), Interrupted -> 1 (SIGINT/SIGTERM), anything else -> 1.
#include <stdexcept>
#include <string>

namespace gg {

struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};
struct ConfigError : Error {
    using Error::Error;
};
struct PhysicsError : Error {
    using Error::Error;
};
struct IoError : Error {
    using Error::Error;
};
/// The run was stopped by SIGINT/SIGTERM (after writing a checkpoint, where one was due).
struct Interrupted : Error {
    using Error::Error;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitOther = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitPhysics = 3;

} // namespace gg
