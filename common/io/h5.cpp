#include "io/h5.hpp"

#include <hdf5.h>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <algorithm>
#include <numeric>

#include "error.hpp"

namespace gg::h5 {
namespace {

struct Silence {
    Silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const Silence silence_once;

hid check(hid id, std::string_view what) {
    if (id < 0) throw IoError(fmt::format("HDF5: cannot {}", what));
    return id;
}
void check_status(herr_t s, std::string_view what) {
    if (s < 0) throw IoError(fmt::format("HDF5: cannot {}", what));
}
hid native(Extendible::Type t) {
    switch (t) {
    case Extendible::Type::Double: return H5T_NATIVE_DOUBLE;
    case Extendible::Type::Int64: return H5T_NATIVE_INT64;
    case Extendible::Type::Int32: return H5T_NATIVE_INT32;
    }
    return H5T_NATIVE_DOUBLE;
}
Handle fixed_string_type(std::size_t len) {
    Handle t(H5Tcopy(H5T_C_S1), Handle::Kind::Datatype);
    check_status(H5Tset_size(t.id(), std::max<std::size_t>(len, 1)), "size string type");
    check_status(H5Tset_strpad(t.id(), H5T_STR_NULLPAD), "pad string type");
    return t;
}

} // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
    if (this != &o) {
        close();
        id_ = o.id_;
        kind_ = o.kind_;
        o.id_ = -1;
    }
    return *this;
}

void Handle::close() {
    if (id_ < 0) return;
    switch (kind_) {
    case Kind::File: H5Fclose(id_); break;
    case Kind::Group: H5Gclose(id_); break;
    case Kind::Dataset: H5Dclose(id_); break;
    case Kind::Dataspace: H5Sclose(id_); break;
    case Kind::Datatype: H5Tclose(id_); break;
    case Kind::Attribute: H5Aclose(id_); break;
    case Kind::Plist: H5Pclose(id_); break;
    }
    id_ = -1;
}

Handle create_file(const std::string& path) {
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), Handle::Kind::Plist);
    H5Pset_libver_bounds(fapl.id(), H5F_LIBVER_V18, H5F_LIBVER_V110);
    // H5F_ACC_EXCL: HDF5 truncates before it checks its own file lock, so TRUNC on the file of a
    // live run would destroy it. The caller removes a file it is allowed to replace.
    const hid f = H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl.id());
    if (f < 0) throw IoError(fmt::format("cannot create output file '{}'", path));
    return Handle(f, Handle::Kind::File);
}

Handle open_file_readwrite(const std::string& path) {
    const hid f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (f < 0) throw IoError(fmt::format("cannot open HDF5 file '{}' for appending", path));
    return Handle(f, Handle::Kind::File);
}

void remove_link(const Handle& loc, const std::string& name) {
    check_status(H5Ldelete(loc.id(), name.c_str(), H5P_DEFAULT), "remove " + name);
}

Handle open_file_readonly(const std::string& path) {
    const hid f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw IoError(fmt::format("cannot open HDF5 file '{}'", path));
    return Handle(f, Handle::Kind::File);
}

Handle create_group(const Handle& loc, const std::string& name) {
    return Handle(check(H5Gcreate2(loc.id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                        "create group " + name),
                  Handle::Kind::Group);
}

Handle open_group(const Handle& loc, const std::string& name) {
    return Handle(check(H5Gopen2(loc.id(), name.c_str(), H5P_DEFAULT), "open group " + name),
                  Handle::Kind::Group);
}

bool exists(const Handle& loc, const std::string& path) {
    // Check each component so that a missing parent is not an error.
    std::size_t pos = 0;
    while (true) {
        pos = path.find('/', pos + 1);
        const std::string part = path.substr(0, pos);
        if (H5Lexists(loc.id(), part.c_str(), H5P_DEFAULT) <= 0) return false;
        if (pos == std::string::npos) return true;
    }
}

void flush(const Handle& file) { check_status(H5Fflush(file.id(), H5F_SCOPE_GLOBAL), "flush file"); }

int file_descriptor(const Handle& file) {
    void* handle = nullptr;
    if (H5Fget_vfd_handle(file.id(), H5P_DEFAULT, &handle) < 0 || handle == nullptr) return -1;
    return *static_cast<int*>(handle);
}

void attr_string(const Handle& obj, const std::string& name, std::string_view value) {
    Handle type = fixed_string_type(value.size());
    Handle space(H5Screate(H5S_SCALAR), Handle::Kind::Dataspace);
    Handle a(check(H5Acreate2(obj.id(), name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT),
                   "create attribute " + name),
             Handle::Kind::Attribute);
    std::string buf(value);
    buf.resize(std::max<std::size_t>(value.size(), 1), '\0');
    check_status(H5Awrite(a.id(), type.id(), buf.data()), "write attribute " + name);
}

void attr_vlstring(const Handle& obj, const std::string& name, std::string_view value) {
    Handle type(H5Tcopy(H5T_C_S1), Handle::Kind::Datatype);
    H5Tset_size(type.id(), H5T_VARIABLE);
    Handle space(H5Screate(H5S_SCALAR), Handle::Kind::Dataspace);
    Handle a(check(H5Acreate2(obj.id(), name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT),
                   "create attribute " + name),
             Handle::Kind::Attribute);
    const std::string buf(value);
    const char* ptr = buf.c_str();
    check_status(H5Awrite(a.id(), type.id(), &ptr), "write attribute " + name);
}

void dataset_attr_vlstring(const Handle& loc, const std::string& dataset, const std::string& name,
                           std::string_view value) {
    Handle d(check(H5Dopen2(loc.id(), dataset.c_str(), H5P_DEFAULT), "open dataset " + dataset),
             Handle::Kind::Dataset);
    attr_vlstring(d, name, value);
}

void attr_int(const Handle& obj, const std::string& name, std::int64_t value) {
    Handle space(H5Screate(H5S_SCALAR), Handle::Kind::Dataspace);
    Handle a(check(H5Acreate2(obj.id(), name.c_str(), H5T_STD_I64LE, space.id(), H5P_DEFAULT, H5P_DEFAULT),
                   "create attribute " + name),
             Handle::Kind::Attribute);
    check_status(H5Awrite(a.id(), H5T_NATIVE_INT64, &value), "write attribute " + name);
}

void attr_double(const Handle& obj, const std::string& name, double value) {
    Handle space(H5Screate(H5S_SCALAR), Handle::Kind::Dataspace);
    Handle a(check(H5Acreate2(obj.id(), name.c_str(), H5T_IEEE_F64LE, space.id(), H5P_DEFAULT, H5P_DEFAULT),
                   "create attribute " + name),
             Handle::Kind::Attribute);
    check_status(H5Awrite(a.id(), H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
}

void attr_ints(const Handle& obj, const std::string& name, std::span<const std::int32_t> values) {
    const hsize_t n = values.size();
    Handle space(H5Screate_simple(1, &n, nullptr), Handle::Kind::Dataspace);
    Handle a(check(H5Acreate2(obj.id(), name.c_str(), H5T_STD_I32LE, space.id(), H5P_DEFAULT, H5P_DEFAULT),
                   "create attribute " + name),
             Handle::Kind::Attribute);
    check_status(H5Awrite(a.id(), H5T_NATIVE_INT32, values.data()), "write attribute " + name);
}

void attr_strings(const Handle& obj, const std::string& name, const std::vector<std::string>& values) {
    std::size_t len = 1;
    for (const auto& v : values) len = std::max(len, v.size());
    Handle type = fixed_string_type(len);
    const hsize_t n = values.size();
    Handle space(H5Screate_simple(1, &n, nullptr), Handle::Kind::Dataspace);
    Handle a(check(H5Acreate2(obj.id(), name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT),
                   "create attribute " + name),
             Handle::Kind::Attribute);
    std::string buf(len * values.size(), '\0');
    for (std::size_t k = 0; k < values.size(); ++k) buf.replace(k * len, values[k].size(), values[k]);
    check_status(H5Awrite(a.id(), type.id(), buf.data()), "write attribute " + name);
}

void write_string(const Handle& loc, const std::string& name, std::string_view text) {
    Handle type = fixed_string_type(text.size());
    Handle space(H5Screate(H5S_SCALAR), Handle::Kind::Dataspace);
    Handle d(check(H5Dcreate2(loc.id(), name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT,
                              H5P_DEFAULT),
                   "create dataset " + name),
             Handle::Kind::Dataset);
    std::string buf(text);
    buf.resize(std::max<std::size_t>(text.size(), 1), '\0');
    check_status(H5Dwrite(d.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()),
                 "write dataset " + name);
}

void write_doubles(const Handle& loc, const std::string& name, std::span<const double> data,
                   const std::vector<std::uint64_t>& dims) {
    std::vector<hsize_t> d(dims.begin(), dims.end());
    Handle space(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), Handle::Kind::Dataspace);
    Handle ds(check(H5Dcreate2(loc.id(), name.c_str(), H5T_IEEE_F64LE, space.id(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT),
                    "create dataset " + name),
              Handle::Kind::Dataset);
    check_status(H5Dwrite(ds.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
                 "write dataset " + name);
}

void write_ints(const Handle& loc, const std::string& name, std::span<const std::int64_t> data) {
    const hsize_t n = data.size();
    Handle space(H5Screate_simple(1, &n, nullptr), Handle::Kind::Dataspace);
    Handle ds(check(H5Dcreate2(loc.id(), name.c_str(), H5T_STD_I64LE, space.id(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT),
                    "create dataset " + name),
              Handle::Kind::Dataset);
    check_status(H5Dwrite(ds.id(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
                 "write dataset " + name);
}

void hard_link(const Handle& target_loc, const std::string& target, const Handle& link_loc,
               const std::string& link) {
    check_status(H5Lcreate_hard(target_loc.id(), target.c_str(), link_loc.id(), link.c_str(),
                                H5P_DEFAULT, H5P_DEFAULT),
                 "link " + link);
}

Extendible::Extendible(const Handle& loc, const std::string& name, Type type,
                       std::vector<std::uint64_t> shape)
    : type_(type), shape_(std::move(shape)) {
    std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{1};
    std::uint64_t frame = 1;
    for (auto s : shape_) {
        dims.push_back(s);
        maxdims.push_back(s);
        chunk.push_back(s);
        frame *= s;
    }
    // Chunks of about 64 KiB: many small frames per chunk for scalars, one frame for snapshots.
    chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(1024, 8192 / std::max<std::uint64_t>(frame, 1)));
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()),
                 Handle::Kind::Dataspace);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), Handle::Kind::Plist);
    check_status(H5Pset_chunk(dcpl.id(), static_cast<int>(chunk.size()), chunk.data()), "chunk " + name);
    const hid file_type = type == Type::Double ? H5T_IEEE_F64LE
                          : type == Type::Int64 ? H5T_STD_I64LE : H5T_STD_I32LE;
    dset_ = Handle(check(H5Dcreate2(loc.id(), name.c_str(), file_type, space.id(), H5P_DEFAULT,
                                    dcpl.id(), H5P_DEFAULT),
                         "create dataset " + name),
                   Handle::Kind::Dataset);
}

std::vector<std::uint64_t> dims_of(const Handle& loc, const std::string& path) {
    Handle dset(check(H5Dopen2(loc.id(), path.c_str(), H5P_DEFAULT), "open dataset " + path), Handle::Kind::Dataset);
    Handle space(check(H5Dget_space(dset.id()), "read the shape of " + path), Handle::Kind::Dataspace);
    const int rank = H5Sget_simple_extent_ndims(space.id());
    if (rank < 0 || rank > 32) throw IoError(fmt::format("HDF5: cannot read the shape of {}", path));
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0) check_status(H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr), "read the shape of " + path);
    return {dims.begin(), dims.end()};
}

Extendible Extendible::reopen(const Handle& loc, const std::string& name, Type type,
                              std::vector<std::uint64_t> shape, std::uint64_t frames) {
    Extendible e;
    e.type_ = type;
    e.shape_ = std::move(shape);
    const auto have = dims_of(loc, name);
    std::vector<std::uint64_t> want{frames};
    want.insert(want.end(), e.shape_.begin(), e.shape_.end());
    if (have.size() != want.size() || !std::equal(have.begin() + 1, have.end(), want.begin() + 1))
        throw IoError(fmt::format("HDF5: dataset {} has shape [{}], the checkpoint expects [frames, {}]", name,
                                  fmt::join(have, ", "), fmt::join(e.shape_, ", ")));
    if (have[0] < frames)
        throw IoError(fmt::format("HDF5: dataset {} has {} frames, the checkpoint expects {}", name, have[0], frames));
    e.dset_ = Handle(check(H5Dopen2(loc.id(), name.c_str(), H5P_DEFAULT), "open dataset " + name),
                     Handle::Kind::Dataset);
    e.frames_ = frames;
    e.cut_pending_ = have[0] != frames;
    return e;
}

void Extendible::apply_cut() {
    if (!cut_pending_) return;
    std::vector<hsize_t> dims{frames_};
    for (auto s : shape_) dims.push_back(s);
    check_status(H5Dset_extent(dset_.id(), dims.data()), "truncate a dataset to its checkpointed frames");
    cut_pending_ = false;
}

void Extendible::append(const void* data) {
    std::vector<hsize_t> dims{frames_ + 1}, start{frames_}, count{1};
    for (auto s : shape_) {
        dims.push_back(s);
        start.push_back(0);
        count.push_back(s);
    }
    check_status(H5Dset_extent(dset_.id(), dims.data()), "extend dataset");
    Handle fspace(H5Dget_space(dset_.id()), Handle::Kind::Dataspace);
    check_status(H5Sselect_hyperslab(fspace.id(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
                 "select frame");
    Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                  Handle::Kind::Dataspace);
    check_status(H5Dwrite(dset_.id(), native(type_), mspace.id(), fspace.id(), H5P_DEFAULT, data),
                 "write frame");
    ++frames_;
    cut_pending_ = false;
}

std::vector<double> read_doubles(const Handle& loc, const std::string& path,
                                 std::vector<std::uint64_t>* dims) {
    Handle d(check(H5Dopen2(loc.id(), path.c_str(), H5P_DEFAULT), "open dataset " + path),
             Handle::Kind::Dataset);
    Handle space(H5Dget_space(d.id()), Handle::Kind::Dataspace);
    const int rank = H5Sget_simple_extent_ndims(space.id());
    std::vector<hsize_t> dd(static_cast<std::size_t>(std::max(rank, 0)));
    H5Sget_simple_extent_dims(space.id(), dd.data(), nullptr);
    const hsize_t n = std::accumulate(dd.begin(), dd.end(), hsize_t{1}, std::multiplies<>());
    std::vector<double> out(n);
    if (n) check_status(H5Dread(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                        "read " + path);
    if (dims) dims->assign(dd.begin(), dd.end());
    return out;
}

std::vector<std::int64_t> read_ints(const Handle& loc, const std::string& path) {
    Handle d(check(H5Dopen2(loc.id(), path.c_str(), H5P_DEFAULT), "open dataset " + path),
             Handle::Kind::Dataset);
    Handle space(H5Dget_space(d.id()), Handle::Kind::Dataspace);
    const hssize_t n = H5Sget_simple_extent_npoints(space.id());
    std::vector<std::int64_t> out(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
    if (n > 0) check_status(H5Dread(d.id(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                            "read " + path);
    return out;
}

namespace {
// One frame (index along the first dimension) of a dataset, converted to `mem_type`.
template <class T>
std::vector<T> read_frame_as(const Handle& loc, const std::string& path, std::uint64_t frame, hid mem_type) {
    Handle d(check(H5Dopen2(loc.id(), path.c_str(), H5P_DEFAULT), "open dataset " + path), Handle::Kind::Dataset);
    Handle space(check(H5Dget_space(d.id()), "read the shape of " + path), Handle::Kind::Dataspace);
    const int rank = H5Sget_simple_extent_ndims(space.id());
    if (rank < 1 || rank > 32) throw IoError(fmt::format("HDF5: {} is not a series of frames", path));
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
    if (frame >= dims[0]) throw IoError(fmt::format("HDF5: {} has {} frames, not {}", path, dims[0], frame + 1));
    std::vector<hsize_t> start(dims.size(), 0), count(dims);
    start[0] = frame;
    count[0] = 1;
    check_status(H5Sselect_hyperslab(space.id(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
                 "select a frame of " + path);
    const hsize_t n = std::accumulate(count.begin(), count.end(), hsize_t{1}, std::multiplies<>());
    Handle mem(H5Screate_simple(1, &n, nullptr), Handle::Kind::Dataspace);
    std::vector<T> out(n);
    if (n) check_status(H5Dread(d.id(), mem_type, mem.id(), space.id(), H5P_DEFAULT, out.data()), "read " + path);
    return out;
}
} // namespace

std::vector<double> read_frame_doubles(const Handle& loc, const std::string& path, std::uint64_t frame) {
    return read_frame_as<double>(loc, path, frame, H5T_NATIVE_DOUBLE);
}
std::vector<std::int64_t> read_frame_ints(const Handle& loc, const std::string& path, std::uint64_t frame) {
    return read_frame_as<std::int64_t>(loc, path, frame, H5T_NATIVE_INT64);
}

std::string read_string(const Handle& loc, const std::string& path) {
    Handle d(check(H5Dopen2(loc.id(), path.c_str(), H5P_DEFAULT), "open dataset " + path),
             Handle::Kind::Dataset);
    Handle type(H5Dget_type(d.id()), Handle::Kind::Datatype);
    const std::size_t len = H5Tget_size(type.id());
    std::string out(len, '\0');
    check_status(H5Dread(d.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "read " + path);
    while (!out.empty() && out.back() == '\0') out.pop_back();
    return out;
}

} // namespace gg::h5
