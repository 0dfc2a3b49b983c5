#pragma once
// A small RAII layer over the HDF5 C API (1.10, numbered functions). This and h5.cpp are the
// only files that include hdf5.h. Every failure throws IoError naming the object.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gg::h5 {

using hid = std::int64_t;

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
public:
    enum class Kind { File, Group, Dataset, Dataspace, Datatype, Attribute, Plist };
    Handle() = default;
    Handle(hid id, Kind kind) : id_(id), kind_(kind) {}
    Handle(Handle&& o) noexcept : id_(o.id_), kind_(o.kind_) { o.id_ = -1; }
    Handle& operator=(Handle&& o) noexcept;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { close(); }
    hid id() const { return id_; }
    bool valid() const { return id_ >= 0; }
    void close();
    /// Gives up the identifier without closing it (a file whose writes failed is abandoned, not
    /// flushed again: docs/cli.md, "Files").
    void release() { id_ = -1; }

private:
    hid id_ = -1;
    Kind kind_ = Kind::File;
};

/// Creates a new file; fails (IoError) if `path` exists: an existing file is never truncated.
Handle create_file(const std::string& path);
Handle open_file_readwrite(const std::string& path);
void remove_link(const Handle& loc, const std::string& name);
Handle open_file_readonly(const std::string& path);
Handle create_group(const Handle& loc, const std::string& name);
Handle open_group(const Handle& loc, const std::string& name);
bool exists(const Handle& loc, const std::string& path);
void flush(const Handle& file);
/// The POSIX file descriptor of a file opened with the default (sec2) driver, or -1.
int file_descriptor(const Handle& file);

/// Scalar attributes.
void attr_string(const Handle& obj, const std::string& name, std::string_view value); // fixed length
void attr_vlstring(const Handle& obj, const std::string& name, std::string_view value); // variable length
void attr_int(const Handle& obj, const std::string& name, std::int64_t value);
void attr_double(const Handle& obj, const std::string& name, double value);
void attr_ints(const Handle& obj, const std::string& name, std::span<const std::int32_t> values);
void attr_strings(const Handle& obj, const std::string& name, const std::vector<std::string>& values);

void dataset_attr_vlstring(const Handle& loc, const std::string& dataset, const std::string& name,
                           std::string_view value);

/// Fixed datasets.
void write_string(const Handle& loc, const std::string& name, std::string_view text);
void write_doubles(const Handle& loc, const std::string& name, std::span<const double> data,
                   const std::vector<std::uint64_t>& dims);
void write_ints(const Handle& loc, const std::string& name, std::span<const std::int64_t> data);
void hard_link(const Handle& target_loc, const std::string& target, const Handle& link_loc,
               const std::string& link);

/// A dataset that grows along its first dimension: [var][shape...].
class Extendible {
public:
    enum class Type { Double, Int64, Int32 };
    Extendible() = default;
    Extendible(const Handle& loc, const std::string& name, Type type, std::vector<std::uint64_t> shape);
    /// Opens an existing one that continues after `frames` frames (a resumed run). Frames beyond
    /// are cut off at the first append() or apply_cut(), not here: a resume refused after this
    /// (a checkpoint found invalid) leaves the file as it was.
    static Extendible reopen(const Handle& loc, const std::string& name, Type type,
                             std::vector<std::uint64_t> shape, std::uint64_t frames);
    void append(const void* data); // one frame of prod(shape) elements
    void apply_cut();
    const Handle& handle() const { return dset_; }
    void release() { dset_.release(); }
    std::uint64_t frames() const { return frames_; }
    const std::vector<std::uint64_t>& shape() const { return shape_; }

private:
    Handle dset_;
    Type type_ = Type::Double;
    std::vector<std::uint64_t> shape_;
    std::uint64_t frames_ = 0;
    bool cut_pending_ = false;
};

/// The dimensions of a dataset (IoError if it is missing or not a dataset).
std::vector<std::uint64_t> dims_of(const Handle& loc, const std::string& path);

/// Reading, for tests and restarts.
std::vector<double> read_doubles(const Handle& loc, const std::string& path, std::vector<std::uint64_t>* dims = nullptr);
std::vector<std::int64_t> read_ints(const Handle& loc, const std::string& path);
std::string read_string(const Handle& loc, const std::string& path);
/// One frame (first index) of a dataset, any numeric type converted.
std::vector<double> read_frame_doubles(const Handle& loc, const std::string& path, std::uint64_t frame);
std::vector<std::int64_t> read_frame_ints(const Handle& loc, const std::string& path, std::uint64_t frame);

} // namespace gg::h5
