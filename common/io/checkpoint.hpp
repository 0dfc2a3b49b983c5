#pragma once
// Checkpoint files: everything a run needs to continue bit for bit (engine state, observer
// accumulators, sampling position, H5MD frame counts, the resolved scene).
//
// Format: "GGCKPT01", then records (name length u32, name, size u64, bytes), then a CRC-32 of
// everything before it. Written to FILE.tmp, flushed, then renamed over FILE, so the file on disk
// is always either the old or the new checkpoint, never a torn one. Reading checks the magic,
// the CRC and the engine, and refuses anything else with a ConfigError (exit 2).
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "error.hpp"

namespace gg {

class CheckpointWriter {
public:
    void put_bytes(const std::string& name, const void* data, std::size_t bytes);
    template <class T> void put(const std::string& name, const T& value) {
        static_assert(std::is_trivially_copyable_v<T>);
        put_bytes(name, &value, sizeof(T));
    }
    template <class T> void put_vector(const std::string& name, const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        put_bytes(name, v.data(), v.size() * sizeof(T));
    }
    void put_string(const std::string& name, const std::string& s) { put_bytes(name, s.data(), s.size()); }
    /// Writes FILE.tmp and renames it to `path` (atomic on POSIX file systems).
    void commit(const std::string& path) const;

private:
    std::string buffer_;
};

class CheckpointReader {
public:
    /// Reads and verifies a checkpoint (ConfigError naming the file and the problem).
    explicit CheckpointReader(const std::string& path);
    bool has(const std::string& name) const { return records_.count(name) > 0; }
    template <class T> T get(const std::string& name) const {
        static_assert(std::is_trivially_copyable_v<T>);
        const std::string& r = record(name);
        if (r.size() != sizeof(T)) corrupt("record '" + name + "' has the wrong size");
        T value;
        std::memcpy(&value, r.data(), sizeof(T));
        return value;
    }
    template <class T> std::vector<T> get_vector(const std::string& name) const {
        static_assert(std::is_trivially_copyable_v<T>);
        const std::string& r = record(name);
        if (r.size() % sizeof(T) != 0) corrupt("record '" + name + "' has the wrong size");
        std::vector<T> v(r.size() / sizeof(T));
        if (!v.empty()) std::memcpy(v.data(), r.data(), r.size());
        return v;
    }
    /// A vector that must have exactly n elements.
    template <class T> std::vector<T> get_vector(const std::string& name, std::size_t n) const {
        auto v = get_vector<T>(name);
        if (v.size() != n) corrupt("record '" + name + "' has the wrong length");
        return v;
    }
    std::string get_string(const std::string& name) const { return record(name); }
    /// Refuses the checkpoint (ConfigError naming the file) unless `ok`: every index and size
    /// read from a checkpoint is checked before use, as a CRC only guards against damage.
    void require(bool ok, const std::string& what) const {
        if (!ok) corrupt(what);
    }
    const std::string& path() const { return path_; }

private:
    const std::string& record(const std::string& name) const;
    [[noreturn]] void corrupt(const std::string& what) const;
    std::string path_;
    std::map<std::string, std::string> records_;
};

} // namespace gg
