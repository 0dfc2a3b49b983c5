#include "io/export.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <string>

#include "error.hpp"
#include "io/files.hpp"
#include "io/h5.hpp"

namespace gg {

namespace {

// The export is written whole or not at all (issue 34: a failed export left a partial file and,
// with --overwrite, destroyed the one it replaced): into PATH.part beside the target, renamed over
// it only when every frame is written and flushed; a failure removes the part file.
struct File {
    std::FILE* f = nullptr;
    bool own = false;
    std::string part, target; // own: the temporary file and the path it becomes
    bool committed = false;
    ~File() {
        if (own && f) std::fclose(f);
        if (own && !committed && !part.empty()) std::remove(part.c_str());
    }
    void commit() {
        if (!own) return;
        const bool ok = std::fflush(f) == 0 && std::fclose(f) == 0;
        f = nullptr;
        if (!ok) throw IoError(fmt::format("export: cannot write '{}' (disk full?)", target));
        if (std::rename(part.c_str(), target.c_str()) != 0)
            throw IoError(fmt::format("export: cannot put '{}' in place of '{}'", part, target));
        committed = true;
    }
};


} // namespace

std::size_t export_trajectory(const ExportOptions& o) {
    h5::Handle file;
    try {
        file = h5::open_file_readonly(o.input);
    } catch (const IoError&) {
        throw ConfigError(fmt::format("export: cannot open '{}' as an HDF5 file", o.input));
    }
    const std::string all = "particles/all";
    if (!h5::exists(file, all + "/position/value"))
        throw ConfigError(fmt::format("export: '{}' has no particle snapshots (/particles/all/position; "
                                      "output.snapshots = 0?)",
                                      o.input));
    const auto dims = h5::dims_of(file, all + "/position/value");
    if (dims.size() != 3 || dims[2] != 3 || dims[0] == 0)
        throw ConfigError(fmt::format("export: '{}': /particles/all/position/value is not [frame >= 1][N][3]", o.input));
    const std::uint64_t frames = dims[0], n = dims[1];
    std::vector<std::uint64_t> pick;
    if (o.frames.empty()) {
        for (std::uint64_t k = 0; k < frames; ++k) pick.push_back(k);
    } else {
        for (auto k : o.frames) {
            const std::int64_t f = k < 0 ? static_cast<std::int64_t>(frames) + k : k;
            if (f < 0 || f >= static_cast<std::int64_t>(frames))
                throw ConfigError(fmt::format("export: --frames {} is out of range: '{}' has snapshots 0..{} (or "
                                              "-1..-{} from the end)",
                                              k, o.input, frames - 1, frames));
            pick.push_back(static_cast<std::uint64_t>(f));
        }
    }
    const auto radius = h5::read_doubles(file, all + "/radius");
    const auto mass = h5::read_doubles(file, all + "/mass");
    const auto id = h5::read_ints(file, all + "/id");
    if (radius.size() != n || mass.size() != n || id.size() != n)
        throw ConfigError(fmt::format("export: '{}': radius, mass and id do not have N = {} entries", o.input, n));
    const bool spin = h5::exists(file, all + "/angular_velocity/value");
    // Mixtures: each sphere's species, as the xyz species name and the LAMMPS type (1-based);
    // equal spheres are "X" and type 1.
    std::vector<std::int64_t> species(n, 0);
    std::vector<std::string> names{"X"};
    if (h5::exists(file, all + "/species")) {
        species = h5::read_ints(file, all + "/species");
        names.clear();
        const std::string joined = h5::read_string(file, "parameters/species_names");
        for (std::size_t a = 0, b; (b = joined.find('\n', a)) != std::string::npos; a = b + 1) names.push_back(joined.substr(a, b - a));
        if (species.size() != n)
            throw ConfigError(fmt::format("export: '{}': species does not have N = {} entries", o.input, n));
        for (auto sp : species)
            if (sp < 0 || static_cast<std::size_t>(sp) >= names.size())
                throw ConfigError(fmt::format("export: '{}': species index {} without a name in "
                                              "/parameters/species_names", o.input, sp));
    }

    if (o.output != "-" && is_regular_file(o.output) && !o.overwrite)
        throw ConfigError(fmt::format("export: '{}' exists; give --overwrite to replace it, or another --output",
                                      o.output));
    File out;
    if (o.output == "-") {
        out.f = stdout;
    } else {
        out.part = o.output + ".part";
        out.target = o.output;
        out.f = std::fopen(out.part.c_str(), "w");
        out.own = true;
        if (!out.f) throw ConfigError(fmt::format("export: cannot write '{}' (its temporary file {})", o.output, out.part));
    }
    for (const auto k : pick) {
        const auto time = h5::read_frame_doubles(file, all + "/position/time", k)[0];
        const auto step = h5::read_frame_ints(file, all + "/position/step", k)[0];
        const auto box = h5::read_frame_doubles(file, all + "/box/edges/value", k);
        const auto r = h5::read_frame_doubles(file, all + "/position/value", k);
        const auto img = h5::read_frame_ints(file, all + "/image/value", k);
        const auto v = h5::read_frame_doubles(file, all + "/velocity/value", k);
        const auto w = spin ? h5::read_frame_doubles(file, all + "/angular_velocity/value", k) : std::vector<double>{};
        if (box.size() != 3 || r.size() != 3 * n || img.size() != 3 * n || v.size() != 3 * n ||
            (spin && w.size() != 3 * n))
            throw ConfigError(fmt::format("export: '{}': snapshot {} has inconsistent shapes", o.input, k));
        std::string text;
        if (o.format == ExportFormat::ExtendedXyz) {
            text += fmt::format("{}\n", n);
            text += fmt::format("Lattice=\"{:.17g} 0 0 0 {:.17g} 0 0 0 {:.17g}\" Origin=\"0 0 0\" pbc=\"T T T\" "
                                "Properties=species:S:1:pos:R:3:radius:R:1:mass:R:1:velo:R:3{}:id:I:1:image:I:3 "
                                "Time={:.17g} Step={} units=\"SI: m, kg, s, m/s, rad/s\"\n",
                                box[0], box[1], box[2], spin ? ":omega:R:3" : "", time, step);
            for (std::uint64_t i = 0; i < n; ++i) {
                text += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}",
                                    names[static_cast<std::size_t>(species[i])], r[3 * i],
                                    r[3 * i + 1], r[3 * i + 2], radius[i], mass[i], v[3 * i], v[3 * i + 1], v[3 * i + 2]);
                if (spin) text += fmt::format(" {:.17g} {:.17g} {:.17g}", w[3 * i], w[3 * i + 1], w[3 * i + 2]);
                text += fmt::format(" {} {} {} {}\n", id[i], img[3 * i], img[3 * i + 1], img[3 * i + 2]);
            }
        } else {
            text += fmt::format("ITEM: TIMESTEP\n{}\nITEM: TIME\n{:.17g}\nITEM: NUMBER OF ATOMS\n{}\n"
                                "ITEM: BOX BOUNDS pp pp pp\n0 {:.17g}\n0 {:.17g}\n0 {:.17g}\n"
                                "ITEM: ATOMS id type x y z ix iy iz vx vy vz radius mass{}\n",
                                step, time, n, box[0], box[1], box[2], spin ? " omegax omegay omegaz" : "");
            for (std::uint64_t i = 0; i < n; ++i) {
                text += fmt::format("{} {} {:.17g} {:.17g} {:.17g} {} {} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}",
                                    id[i] + 1, species[i] + 1, r[3 * i], r[3 * i + 1], r[3 * i + 2], img[3 * i], img[3 * i + 1],
                                    img[3 * i + 2], v[3 * i], v[3 * i + 1], v[3 * i + 2], radius[i], mass[i]);
                if (spin) text += fmt::format(" {:.17g} {:.17g} {:.17g}", w[3 * i], w[3 * i + 1], w[3 * i + 2]);
                text += "\n";
            }
        }
        if (std::fwrite(text.data(), 1, text.size(), out.f) != text.size())
            throw IoError(fmt::format("export: cannot write '{}' (disk full?)", o.output));
    }
    if (std::fflush(out.f) != 0) throw IoError(fmt::format("export: cannot write '{}' (disk full?)", o.output));
    out.commit();
    return pick.size();
}

} // namespace gg
