#include "io/h5md_writer.hpp"

#include <fmt/format.h>

#include "error.hpp"
#include "version.hpp"

namespace gg {

H5mdWriter::H5mdWriter(const std::string& path, const Scene& scene, std::string_view engine)
    : path_(path), units_(scene.units()), n_(static_cast<std::size_t>(scene.particles.count)),
      rotation_(scene.has_rotation()), box_side_(scene.derived.box_side) {
    file_ = h5::create_file(path);
    {
        auto h5md = h5::create_group(file_, "h5md");
        const std::int32_t version[2] = {1, 1};
        h5::attr_ints(h5md, "version", version);
        auto author = h5::create_group(h5md, "author");
        h5::attr_string(author, "name", "granular-gas user");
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

    auto all = h5::create_group(particles_, "all");
    auto box = h5::create_group(all, "box");
    h5::attr_int(box, "dimension", 3);
    h5::attr_strings(box, "boundary", {"periodic", "periodic", "periodic"});
    std::vector<double> radius(n_, 0.5 * scene.particles.diameter), mass(n_, scene.particles.mass);
    std::vector<std::int64_t> id(n_);
    for (std::size_t i = 0; i < n_; ++i) id[i] = static_cast<std::int64_t>(i);
    h5::write_doubles(all, "radius", radius, {n_});
    h5::write_doubles(all, "mass", mass, {n_});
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
    if (h5::exists(observables_, n)) return; // written before an interruption; identical data
    h5::write_doubles(observables_, n, value, {value.size()});
    if (!unit.empty()) h5::dataset_attr_vlstring(observables_, n, "unit", unit);
}

void H5mdWriter::flush() { h5::flush(file_); }

void H5mdWriter::replace_fixed(std::string_view name, std::span<const double> value, std::string_view unit) {
    if (h5::exists(observables_, std::string(name))) h5::remove_link(observables_, std::string(name));
    fixed(name, value, unit);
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
      rotation_(scene.has_rotation()), box_side_(scene.derived.box_side) {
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
    flush();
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
    if (rotation_) {
        s.angular = h5::open_group(all, "angular_velocity");
        s.ang_value = h5::Extendible::reopen(s.angular, "value", T::Double, {n_, 3}, frames);
    }
    s.ready = true;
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
