#include "io/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <functional>

#include "error.hpp"

namespace gg {

namespace fs = std::filesystem;

OutputLock::OutputLock(const std::string& output) : path_(output + ".lock") {
    // The lock file is removed when a run ends. A run that opened it just before that removal
    // would lock a file nobody else can see, so after locking, the open file must still be the
    // one at the path; otherwise open again.
    for (int attempt = 0; attempt < 1000; ++attempt) {
        const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (fd < 0)
            throw ConfigError(fmt::format("output.file: cannot create the lock file '{}' ({}); is the output's "
                                          "directory missing or not writable?",
                                          path_, std::strerror(errno)));
        if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
            const int err = errno;
            char buf[32] = {};
            const ssize_t got = ::pread(fd, buf, sizeof(buf) - 1, 0);
            ::close(fd);
            const std::string pid = got > 0 ? std::string(buf, static_cast<std::size_t>(got)) : std::string("?");
            if (err == EWOULDBLOCK)
                throw ConfigError(fmt::format("output.file: '{}' is in use by another run (process {} holds {}); "
                                              "nothing was written. Wait for it, or choose another --output",
                                              output, pid.substr(0, pid.find('\n')), path_));
            throw ConfigError(fmt::format("output.file: cannot lock '{}' ({})", path_, std::strerror(err)));
        }
        struct stat a {}, b {};
        if (::fstat(fd, &a) == 0 && ::stat(path_.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino) {
            fd_ = fd;
            const std::string pid = fmt::format("{}\n", static_cast<long>(::getpid()));
            if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
                // The pid is only for the message of a refused run; a full disk must not stop this one.
            }
            return;
        }
        ::close(fd);
    }
    throw ConfigError(fmt::format("output.file: cannot lock '{}' (it keeps being replaced)", path_));
}

void OutputLock::release() {
    if (fd_ < 0) return;
    ::unlink(path_.c_str()); // while still locked: see the constructor
    ::close(fd_);
    fd_ = -1;
}

bool is_regular_file(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool path_exists(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0;
}

void check_distinct(const std::vector<FileRole>& files) {
    struct Entry {
        const FileRole* role;
        fs::path canonical;
        bool exists;
        struct stat st;
    };
    std::vector<Entry> entries;
    for (const auto& f : files) {
        if (f.second.empty() || f.second == "-") continue;
        Entry e{&f, {}, false, {}};
        std::error_code ec;
        e.canonical = fs::weakly_canonical(fs::path(f.second), ec);
        if (ec) e.canonical = fs::absolute(fs::path(f.second), ec).lexically_normal();
        e.exists = ::stat(f.second.c_str(), &e.st) == 0;
        if (e.exists && S_ISDIR(e.st.st_mode))
            throw ConfigError(fmt::format("{}: '{}' is a directory, not a file", f.first, f.second));
        entries.push_back(e);
    }
    for (std::size_t i = 0; i < entries.size(); ++i)
        for (std::size_t j = i + 1; j < entries.size(); ++j) {
            const Entry &a = entries[i], &b = entries[j];
            const bool same = a.canonical == b.canonical ||
                              (a.exists && b.exists && a.st.st_dev == b.st.st_dev && a.st.st_ino == b.st.st_ino);
            if (same)
                throw ConfigError(fmt::format("{} and {} name the same file ('{}' and '{}'); the later write would "
                                              "destroy the other: give each its own path",
                                              a.role->first, b.role->first, a.role->second, b.role->second));
        }
}

void write_file_whole(const std::string& path, const std::string& text) {
    struct stat st {};
    const bool special = ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
    auto fail = [&](const std::string& target) {
        throw IoError(fmt::format("cannot write '{}' ({})", target, std::strerror(errno)));
    };
    auto write_all = [&](int fd) {
        std::size_t done = 0;
        while (done < text.size()) {
            const ssize_t k = ::write(fd, text.data() + done, text.size() - done);
            if (k < 0) {
                if (errno == EINTR) continue;
                return false;
            }
            done += static_cast<std::size_t>(k);
        }
        return true;
    };
    if (special) { // a device or a pipe: no rename possible
        const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
        if (fd < 0) fail(path);
        const bool ok = write_all(fd);
        const int err = errno;
        ::close(fd);
        errno = err;
        if (!ok) fail(path);
        return;
    }
    const std::string tmp = path + ".tmp";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail(tmp);
    const bool ok = write_all(fd) && ::fsync(fd) == 0;
    const int err = errno;
    const bool closed = ::close(fd) == 0;
    if (!ok || !closed || ::rename(tmp.c_str(), path.c_str()) != 0) {
        const int e = ok && closed ? errno : err;
        ::unlink(tmp.c_str());
        errno = e;
        fail(path);
    }
}

std::string make_run_id(const std::string& output) {
    const auto now = static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
    const auto mono = static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
    std::uint64_t h = std::hash<std::string>{}(output);
    for (std::uint64_t x : {now, mono, static_cast<std::uint64_t>(::getpid())}) {
        h ^= x + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
        h *= 0xff51afd7ed558ccdull;
        h ^= h >> 33;
    }
    return fmt::format("{:016x}", h);
}

} // namespace gg
