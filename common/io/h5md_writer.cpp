#include "io/h5md_writer.hpp"

#include <fcntl.h>
#include <pwd.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fmt/format.h>

#include "error.hpp"
#include "version.hpp"

namespace gg {

namespace {
// output.author, else $GG_AUTHOR, else the login name (H5MD asks for the person who made the file).
std::string author_name(const Scene& scene) {
    if (!scene.output.author.empty()) return scene.output.author;
    if (const char* a = std::getenv("GG_AUTHOR"); a && *a) return a;
    if (const passwd* pw = getpwuid(geteuid()); pw && pw->pw_name && *pw->pw_name) {
        const std::string_view full = pw->pw_gecos ? std::string_view(pw->pw_gecos) : std::string_view();
        const std::string_view real = full.substr(0, full.find(',')); // the GECOS field's first part
        return real.empty() ? std::string(pw->pw_name) : fmt::format("{} ({})", real, pw->pw_name);
    }
    if (const char* u = std::getenv("USER"); u && *u) return u;
    return "unknown (set output.author or GG_AUTHOR)";
}
} // namespace

H5mdWriter::H5mdWriter(const std::string& path, const Scene& scene, std::string_view engine, std::string_view run_id)
    : path_(path), units_(scene.units()), n_(static_cast<std::size_t>(scene.particles.count)),
      rotation_(scene.has_rotation()), box_side_(scene.derived.box_side), mdanalysis_(scene.output.mdanalysis) {
    file_ = h5::create_file(path);
    {
        auto h5md = h5::create_group(file_, "h5md");
        const std::int32_t version[2] = {1, 1};
        h5::attr_ints(h5md, "version", version);
        auto author = h5::create_group(h5md, "author");
        h5::attr_string(author, "name", author_name(scene));
        auto creator = h5::create_group(h5md, "creator");
        h5::attr_string(creator, "name", fmt::format("granular-gas {}", engine));
        h5::attr_string(creator, "version", fmt::format("{} ({})", kVersion, kGitRevision));
        auto modules = h5::create_group(h5md, "modules");
        auto units = h5::create_group(modules, "units");
        h5::attr_ints(units, "version", version);
        h5::attr_vlstring(units, "system", "SI");
    }
    particles_ = h5::create_group(file_, "particles");
    observables_ = h5::create_group(file_, "observables");
    parameters_ = h5::create_group(file_, "parameters");
    h5::write_string(parameters_, "scene_verbatim", scene.source_text);
    h5::write_string(parameters_, "scene_resolved", scene.resolved_toml());
    h5::write_string(parameters_, "derived", scene.derived_report());
    std::string overrides;
    for (const auto& [k, v] : scene.overrides) overrides += k + "=" + v + "\n";
    h5::write_string(parameters_, "overrides", overrides);
    h5::attr_int(parameters_, "seed", static_cast<std::int64_t>(scene.initial.seed));
    h5::attr_string(parameters_, "engine", engine);
    h5::attr_string(parameters_, "version", kVersion);
    h5::attr_string(parameters_, "git_revision", kGitRevision);
    if (!run_id.empty()) h5::write_string(parameters_, "run_id", run_id);

    auto all = h5::create_group(particles_, "all");
    auto box = h5::create_group(all, "box");
    h5::attr_int(box, "dimension", 3);
    h5::attr_strings(box, "boundary", {"periodic", "periodic", "periodic"});
    std::vector<double> radius(n_, 0.5 * scene.particles.diameter), mass(n_, scene.particles.mass);
    std::vector<std::int64_t> id(n_);
    for (std::size_t i = 0; i < n_; ++i) id[i] = static_cast<std::int64_t>(i);
    if (scene.is_mixture()) {
        // Each sphere's species (H5MD's time-independent `species`), radius and mass; the names in
        // /parameters/species_names, one per line in species order.
        std::vector<std::int64_t> species;
        std::vector<std::string> names;
        std::size_t i = 0;
        for (std::size_t k = 0; k < scene.species.size(); ++k) {
            const Species& sp = scene.species[k];
            names.push_back(sp.name);
            for (std::int64_t c = 0; c < sp.count; ++c, ++i) {
                radius[i] = 0.5 * sp.diameter;
                mass[i] = sp.mass;
                species.push_back(static_cast<std::int64_t>(k));
            }
        }
        h5::write_ints(all, "species", species);
        std::string joined;
        for (const auto& nm : names) joined += nm + "\n";
        h5::write_string(parameters_, "species_names", joined);
    }
    h5::write_doubles(all, "radius", radius, {n_});
    h5::dataset_attr_vlstring(all, "radius", "unit", "m");
    h5::write_doubles(all, "mass", mass, {n_});
    h5::dataset_attr_vlstring(all, "mass", "unit", "kg");
    h5::write_ints(all, "id", id);
    flush();
}

H5mdWriter::Series& H5mdWriter::series(std::string_view name, std::vector<std::uint64_t> shape,
                                       std::string_view unit) {
    auto it = series_.find(name);
    if (it != series_.end()) return it->second;
    Series s;
    s.group = h5::create_group(observables_, std::string(name));
    s.step = h5::Extendible(s.group, "step", h5::Extendible::Type::Int64, {});
    s.time = h5::Extendible(s.group, "time", h5::Extendible::Type::Double, {});
    s.value = h5::Extendible(s.group, "value", h5::Extendible::Type::Double, std::move(shape));
    h5::attr_vlstring(s.time.handle(), "unit", "s");
    if (!unit.empty()) h5::attr_vlstring(s.value.handle(), "unit", unit);
    return series_.emplace(std::string(name), std::move(s)).first->second;
}

void H5mdWriter::scalar(std::string_view name, std::int64_t step, double time, double value,
                        std::string_view unit) {
    auto& s = series(name, {}, unit);
    s.step.append(&step);
    s.time.append(&time);
    s.value.append(&value);
}

void H5mdWriter::vector(std::string_view name, std::int64_t step, double time,
                        std::span<const double> value, std::string_view unit) {
    auto& s = series(name, {value.size()}, unit);
    s.step.append(&step);
    s.time.append(&time);
    s.value.append(value.data());
}

void H5mdWriter::fixed(std::string_view name, std::span<const double> value, std::string_view unit) {
    const std::string n(name);
    // Time-independent data (bin edges, the r grid) go to /parameters: readers that take every
    // member of /observables for a time series (MDAnalysis) would stop at a plain dataset there.
    if (h5::exists(parameters_, n)) return; // written before an interruption; identical data
    h5::write_doubles(parameters_, n, value, {value.size()});
    if (!unit.empty()) h5::dataset_attr_vlstring(parameters_, n, "unit", unit);
}

void H5mdWriter::flush() {
    // A resumed file is cut back to the checkpoint here, at its first write, not when it is opened.
    for (auto& [name, s] : series_)
        for (auto* e : {&s.step, &s.time, &s.value}) e->apply_cut();
    if (snaps_.ready)
        for (auto* e : {&snaps_.pos_step, &snaps_.pos_time, &snaps_.pos_value, &snaps_.img_value, &snaps_.vel_value,
                        &snaps_.box_value})
            e->apply_cut();
    if (snaps_.ready && mdanalysis_)
        for (auto* e : {&snaps_.md_pos_value, &snaps_.md_box_value}) e->apply_cut();
    if (snaps_.ready && rotation_) snaps_.ang_value.apply_cut();
    h5::flush(file_);
    ensure_room();
}

H5mdWriter::~H5mdWriter() {
    const bool reserved = file_.valid() && reserved_end_ > 0;
    series_.clear();
    snaps_ = Snapshots{};
    parameters_.close();
    observables_.close();
    particles_.close();
    file_.close();
    if (!reserved) return;
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && static_cast<std::uint64_t>(st.st_size) < reserved_end_)
        (void)::fallocate(fd, FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE, st.st_size,
                          static_cast<off_t>(reserved_end_ - static_cast<std::uint64_t>(st.st_size)));
    ::close(fd);
}

// A write that fails half way through an HDF5 flush can leave the file unreadable (metadata is
// updated in place). So the space for the next flushes is claimed right after each successful
// one, while the file is consistent and nothing is pending: fallocate() with KEEP_SIZE reserves
// blocks past the end (the file's size is unchanged; later writes use them, so a full disk or
// quota is found here, not in the middle of a flush), and the file-size limit (ulimit -f, as
// batch systems set it) is compared with the size the file will need. Either failing throws
// IoError: the run stops with the file as it is now, readable up to its last sample.
void H5mdWriter::ensure_room() {
    const int fd = h5::file_descriptor(file_);
    struct stat st {};
    if (fd < 0 || ::fstat(fd, &st) != 0) return;
    const auto size = static_cast<std::uint64_t>(st.st_size);
    if (last_size_ > 0 && size > last_size_) max_growth_ = std::max(max_growth_, size - last_size_);
    last_size_ = size;
    const std::uint64_t snapshot = static_cast<std::uint64_t>(n_) * ((rotation_ ? 84 : 60) + (mdanalysis_ ? 24 : 0)) + 4096;
    const std::uint64_t need = std::max<std::uint64_t>({std::uint64_t{1} << 20, 4 * max_growth_, 3 * snapshot});
    struct rlimit lim {};
    if (::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY &&
        size + need > static_cast<std::uint64_t>(lim.rlim_cur))
        throw IoError(fmt::format("output '{}' would outgrow the file-size limit (ulimit -f) of {} bytes: it has {} "
                                  "bytes and needs room for {} more",
                                  path_, static_cast<std::uint64_t>(lim.rlim_cur), size, need));
    if (size + need / 2 <= reserved_end_) return; // still enough claimed: no system call
    const int rc = ::fallocate(fd, FALLOC_FL_KEEP_SIZE, static_cast<off_t>(size), static_cast<off_t>(need));
    if (rc == 0) {
        reserved_end_ = size + need;
        return;
    }
    if (errno == ENOSPC || errno == EDQUOT)
        throw IoError(fmt::format("the disk of output '{}' is full (or its quota reached): no room for the next {} "
                                  "bytes",
                                  path_, need));
    // File systems without fallocate (some network ones): ask for the free space instead.
    struct statvfs vfs {};
    if (::fstatvfs(fd, &vfs) == 0 && static_cast<std::uint64_t>(vfs.f_bavail) * vfs.f_frsize < need)
        throw IoError(fmt::format("the disk of output '{}' is full: {} bytes free, the next samples need {}", path_,
                                  static_cast<std::uint64_t>(vfs.f_bavail) * vfs.f_frsize, need));
    reserved_end_ = 0;
}

void H5mdWriter::replace_fixed(std::string_view name, std::span<const double> value, std::string_view unit) {
    if (h5::exists(parameters_, std::string(name))) h5::remove_link(parameters_, std::string(name));
    fixed(name, value, unit);
}

void H5mdWriter::replace_aligned(std::string_view name, std::span<const double> value, std::string_view unit,
                                 std::string_view like, std::string_view theory) {
    const std::string n(name);
    if (h5::exists(observables_, n)) h5::remove_link(observables_, n);
    const auto it = series_.find(like);
    if (it == series_.end()) return; // no samples
    if (it->second.value.frames() != value.size())
        throw IoError(fmt::format("HDF5: {} has {} values for the {} samples of {}", name, value.size(),
                                  it->second.value.frames(), like));
    auto g = h5::create_group(observables_, n);
    h5::hard_link(it->second.group, "step", g, "step");
    h5::hard_link(it->second.group, "time", g, "time");
    h5::write_doubles(g, "value", value, {value.size()});
    if (!unit.empty()) h5::dataset_attr_vlstring(g, "value", "unit", unit);
    if (!theory.empty()) h5::attr_vlstring(g, "theory", theory);
}

void H5mdWriter::parameter(const std::string& name, std::string_view value) {
    if (h5::exists(parameters_, name)) h5::remove_link(parameters_, name);
    h5::write_string(parameters_, name, value);
    flush();
}

void H5mdWriter::snapshot(std::int64_t step, double time, std::span<const Vec3> position,
                          std::span<const std::array<std::int32_t, 3>> image,
                          std::span<const Vec3> velocity, std::span<const Vec3> angular_velocity) {
    auto& s = snaps_;
    if (!s.ready) {
        auto all = h5::open_group(particles_, "all");
        auto box = h5::open_group(all, "box");
        s.position = h5::create_group(all, "position");
        s.pos_step = h5::Extendible(s.position, "step", h5::Extendible::Type::Int64, {});
        s.pos_time = h5::Extendible(s.position, "time", h5::Extendible::Type::Double, {});
        s.pos_value = h5::Extendible(s.position, "value", h5::Extendible::Type::Double, {n_, 3});
        h5::attr_vlstring(s.pos_value.handle(), "unit", "m");
        h5::attr_vlstring(s.pos_time.handle(), "unit", "s");
        auto link_time = [&](h5::Handle& g) {
            h5::hard_link(s.position, "step", g, "step");
            h5::hard_link(s.position, "time", g, "time");
        };
        s.edges = h5::create_group(box, "edges");
        link_time(s.edges);
        s.box_value = h5::Extendible(s.edges, "value", h5::Extendible::Type::Double, {3});
        h5::attr_vlstring(s.box_value.handle(), "unit", "m");
        s.image = h5::create_group(all, "image");
        link_time(s.image);
        s.img_value = h5::Extendible(s.image, "value", h5::Extendible::Type::Int32, {n_, 3});
        s.velocity = h5::create_group(all, "velocity");
        link_time(s.velocity);
        s.vel_value = h5::Extendible(s.velocity, "value", h5::Extendible::Type::Double, {n_, 3});
        h5::attr_vlstring(s.vel_value.handle(), "unit", "m s-1");
        if (rotation_) {
            s.angular = h5::create_group(all, "angular_velocity");
            link_time(s.angular);
            s.ang_value = h5::Extendible(s.angular, "value", h5::Extendible::Type::Double, {n_, 3});
            h5::attr_vlstring(s.ang_value.handle(), "unit", "s-1");
        }
        if (mdanalysis_) {
            // MDAnalysis 2.4 reads the first group of /particles (this name sorts before "all"),
            // knows lengths only in Angstrom, nm, pm or fm, and takes the box as a matrix.
            s.md = h5::create_group(particles_, "MDAnalysis");
            s.md_box = h5::create_group(s.md, "box");
            h5::attr_int(s.md_box, "dimension", 3);
            h5::attr_strings(s.md_box, "boundary", {"periodic", "periodic", "periodic"});
            s.md_edges = h5::create_group(s.md_box, "edges");
            link_time(s.md_edges);
            s.md_box_value = h5::Extendible(s.md_edges, "value", h5::Extendible::Type::Double, {3, 3});
            h5::attr_vlstring(s.md_box_value.handle(), "unit", "nm");
            s.md_position = h5::create_group(s.md, "position");
            link_time(s.md_position);
            s.md_pos_value = h5::Extendible(s.md_position, "value", h5::Extendible::Type::Double, {n_, 3});
            h5::attr_vlstring(s.md_pos_value.handle(), "unit", "nm");
            h5::hard_link(all, "velocity", s.md, "velocity");
        }
        s.ready = true;
    }
    s.pos_step.append(&step);
    s.pos_time.append(&time);
    auto write3 = [&](h5::Extendible& d, std::span<const Vec3> v, double scale) {
        buffer_.resize(3 * n_);
        for (std::size_t i = 0; i < n_; ++i)
            for (int k = 0; k < 3; ++k) buffer_[3 * i + k] = v[i][k] * scale;
        d.append(buffer_.data());
    };
    write3(s.pos_value, position, units_.length);
    const double edges[3] = {box_side_, box_side_, box_side_};
    s.box_value.append(edges);
    if (mdanalysis_) {
        constexpr double kNm = 1e9;
        write3(s.md_pos_value, position, units_.length * kNm);
        const double l = box_side_ * kNm;
        const double matrix[9] = {l, 0, 0, 0, l, 0, 0, 0, l};
        s.md_box_value.append(matrix);
    }
    write3(s.vel_value, velocity, units_.velocity);
    if (rotation_) {
        if (angular_velocity.size() == n_) write3(s.ang_value, angular_velocity, units_.angular_velocity());
        else {
            buffer_.assign(3 * n_, 0.0);
            s.ang_value.append(buffer_.data());
        }
    }
    s.img_value.append(image.data());
    flush();
}

} // namespace gg

namespace gg {

H5mdWriter::H5mdWriter(const std::string& path, const Scene& scene, const CheckpointReader& ck)
    : path_(path), units_(scene.units()), n_(static_cast<std::size_t>(scene.particles.count)),
      rotation_(scene.has_rotation()), box_side_(scene.derived.box_side), mdanalysis_(scene.output.mdanalysis) {
    file_ = h5::open_file_readwrite(path);
    particles_ = h5::open_group(file_, "particles");
    observables_ = h5::open_group(file_, "observables");
    parameters_ = h5::open_group(file_, "parameters");
    const std::string names = ck.get_string("h5md.series");
    const auto frames = ck.get_vector<std::uint64_t>("h5md.frames");
    std::size_t k = 0, start = 0;
    for (std::size_t pos = names.find('\n'); pos != std::string::npos; pos = names.find('\n', start)) {
        const std::string name = names.substr(start, pos - start);
        start = pos + 1;
        if (k >= frames.size()) throw ConfigError("checkpoint: frame table does not match its series list");
        const std::uint64_t f = frames[k++];
        Series s;
        s.group = h5::open_group(observables_, name);
        const auto shape = ck.get_vector<std::uint64_t>("h5md.shape." + name);
        s.step = h5::Extendible::reopen(s.group, "step", h5::Extendible::Type::Int64, {}, f);
        s.time = h5::Extendible::reopen(s.group, "time", h5::Extendible::Type::Double, {}, f);
        s.value = h5::Extendible::reopen(s.group, "value", h5::Extendible::Type::Double, shape, f);
        series_.emplace(name, std::move(s));
    }
    const auto snaps = ck.get<std::uint64_t>("h5md.snapshots");
    if (snaps > 0) open_snapshots(snaps);
}

void H5mdWriter::open_snapshots(std::uint64_t frames) {
    auto& s = snaps_;
    auto all = h5::open_group(particles_, "all");
    auto box = h5::open_group(all, "box");
    using T = h5::Extendible::Type;
    s.position = h5::open_group(all, "position");
    s.pos_step = h5::Extendible::reopen(s.position, "step", T::Int64, {}, frames);
    s.pos_time = h5::Extendible::reopen(s.position, "time", T::Double, {}, frames);
    s.pos_value = h5::Extendible::reopen(s.position, "value", T::Double, {n_, 3}, frames);
    s.edges = h5::open_group(box, "edges");
    s.box_value = h5::Extendible::reopen(s.edges, "value", T::Double, {3}, frames);
    s.image = h5::open_group(all, "image");
    s.img_value = h5::Extendible::reopen(s.image, "value", T::Int32, {n_, 3}, frames);
    s.velocity = h5::open_group(all, "velocity");
    s.vel_value = h5::Extendible::reopen(s.velocity, "value", T::Double, {n_, 3}, frames);
    if (mdanalysis_ && h5::exists(particles_, "MDAnalysis")) {
        s.md = h5::open_group(particles_, "MDAnalysis");
        s.md_box = h5::open_group(s.md, "box");
        s.md_edges = h5::open_group(s.md_box, "edges");
        s.md_box_value = h5::Extendible::reopen(s.md_edges, "value", T::Double, {3, 3}, frames);
        s.md_position = h5::open_group(s.md, "position");
        s.md_pos_value = h5::Extendible::reopen(s.md_position, "value", T::Double, {n_, 3}, frames);
    } else {
        mdanalysis_ = false; // a file begun without the group stays without it
    }
    if (rotation_) {
        s.angular = h5::open_group(all, "angular_velocity");
        s.ang_value = h5::Extendible::reopen(s.angular, "value", T::Double, {n_, 3}, frames);
    }
    s.ready = true;
}

void H5mdWriter::check_resumable(const std::string& path, const CheckpointReader& ck) {
    auto refuse = [&](const std::string& why) {
        throw ConfigError(fmt::format("resume: output '{}' {}; it is not the output of checkpoint '{}' (give the "
                                      "run's own output with --output, or start a new run)",
                                      path, why, ck.path()));
    };
    h5::Handle file;
    try {
        file = h5::open_file_readonly(path);
    } catch (const IoError&) {
        refuse("cannot be opened as an HDF5 file (missing, unreadable or not HDF5)");
    }
    try {
        if (ck.has("run_id")) {
            const std::string want = ck.get_string("run_id");
            if (!h5::exists(file, "parameters/run_id")) refuse("has no /parameters/run_id");
            const std::string have = h5::read_string(file, "parameters/run_id");
            if (have != want) refuse(fmt::format("belongs to run {}, the checkpoint to run {}", have, want));
        }
        const std::string names = ck.get_string("h5md.series");
        const auto frames = ck.get_vector<std::uint64_t>("h5md.frames");
        std::size_t k = 0, start = 0;
        for (std::size_t pos = names.find('\n'); pos != std::string::npos; pos = names.find('\n', start), ++k) {
            const std::string name = names.substr(start, pos - start);
            start = pos + 1;
            if (k >= frames.size()) ck.require(false, "the frame table does not match its series list");
            for (const char* part : {"step", "time", "value"}) {
                const std::string p = "observables/" + name + "/" + part;
                if (name.empty() || !h5::exists(file, p)) refuse(fmt::format("has no series /{}", p));
                const auto dims = h5::dims_of(file, p);
                if (dims.empty() || dims[0] < frames[k])
                    refuse(fmt::format("has {} frames in /{}, the checkpoint {}", dims.empty() ? 0 : dims[0], p,
                                       frames[k]));
            }
        }
        if (k != frames.size()) ck.require(false, "the frame table does not match its series list");
        const auto snaps = ck.get<std::uint64_t>("h5md.snapshots");
        if (snaps > 0) {
            const std::string p = "particles/all/position/value";
            if (!h5::exists(file, p)) refuse("has no particle snapshots");
            const auto dims = h5::dims_of(file, p);
            if (dims.empty() || dims[0] < snaps)
                refuse(fmt::format("has {} snapshots, the checkpoint {}", dims.empty() ? 0 : dims[0], snaps));
        }
    } catch (const IoError& e) {
        refuse(fmt::format("cannot be read ({})", e.what()));
    }
}

void H5mdWriter::abandon() {
    for (auto& [name, s] : series_) {
        for (auto* e : {&s.step, &s.time, &s.value}) e->release();
        s.group.release();
    }
    auto& z = snaps_;
    for (auto* e : {&z.pos_step, &z.pos_time, &z.pos_value, &z.img_value, &z.vel_value, &z.ang_value, &z.box_value,
                    &z.md_pos_value, &z.md_box_value})
        e->release();
    for (auto* h : {&z.position, &z.image, &z.velocity, &z.angular, &z.edges, &z.md_edges, &z.md_position, &z.md_box,
                    &z.md, &parameters_, &observables_, &particles_, &file_})
        h->release();
}

void H5mdWriter::save(CheckpointWriter& w) const {
    std::string names;
    std::vector<std::uint64_t> frames;
    for (const auto& [name, s] : series_) {
        names += name + "\n";
        frames.push_back(s.value.frames());
        w.put_vector("h5md.shape." + name, s.value.shape());
    }
    w.put_string("h5md.series", names);
    w.put_vector("h5md.frames", frames);
    w.put("h5md.snapshots", static_cast<std::uint64_t>(snaps_.ready ? snaps_.pos_value.frames() : 0));
}

} // namespace gg
