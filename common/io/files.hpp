#pragma once
// File safety for the command line (docs/cli.md, "Files"): one run per output, no two roles on
// one path, results written whole or not at all.
#include <string>
#include <utility>
#include <vector>

namespace gg {

/// Holds an exclusive lock on OUTPUT.lock for the lifetime of a run, so that a second run on
/// the same output (a second sweep runner, a resume while the run still goes on) is refused
/// before it touches anything. flock() locks die with the process, so a killed run leaves no
/// stale lock: its lock file is simply locked again by the next run.
class OutputLock {
public:
    /// ConfigError if another process holds the lock (naming its pid) or the lock file cannot
    /// be created (the output's directory is missing or not writable).
    explicit OutputLock(const std::string& output);
    ~OutputLock() { release(); }
    OutputLock(const OutputLock&) = delete;
    OutputLock& operator=(const OutputLock&) = delete;
    /// Removes the lock file and unlocks (idempotent).
    void release();
    const std::string& path() const { return path_; }

private:
    std::string path_;
    int fd_ = -1;
};

/// The path of a role's file, for `check_distinct`: {role, path}; empty paths and "-" are skipped.
using FileRole = std::pair<std::string, std::string>;
/// ConfigError naming both roles if two of the files are the same (same canonical path, or the
/// same existing file through another name), or if a file that must be written is a directory.
void check_distinct(const std::vector<FileRole>& files);

/// True if `path` names an existing regular file.
bool is_regular_file(const std::string& path);
/// True if something (file, directory, device) exists at `path`.
bool path_exists(const std::string& path);

/// Writes `text` to `path` so that the file is either complete or absent/unchanged: a regular
/// file (or a new one) is written to PATH.tmp, synced and renamed; a device or pipe (/dev/stdout)
/// is written directly. IoError naming the file if any write, sync or rename fails.
void write_file_whole(const std::string& path, const std::string& text);

/// An identifier for one run, stored in its output and its checkpoints, so that a resume can tell
/// the run's own output from another file at the same path. Not random in the physics sense: it
/// mixes the clock, the process id and the path (no std::random_device, no effect on results).
std::string make_run_id(const std::string& output);

} // namespace gg
