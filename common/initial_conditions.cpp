#include "initial_conditions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "box.hpp"
#include "cell_list.hpp"
#include "error.hpp"
#include "rng.hpp"
#include "signals.hpp"

namespace gg {
namespace {

// Sites of a cubic lattice with the fewest cells per side that holds n spheres: FCC, unless its
// sites are closer than one diameter (with n not a "magic" number a coarse FCC wastes sites and
// packs them closer), then whichever of FCC, BCC and simple cubic spaces them widest
// (e.g. N = 1000 at solid fraction 0.6: FCC 0.965 d, BCC 1.034 d).
struct Lattice {
    std::vector<std::array<double, 3>> basis;
    double nn; // nearest-neighbour distance in units of the cell edge
};
struct LatticeChoice {
    const Lattice* lattice;
    int cells;
    double nn; // nearest-neighbour distance in diameters
};

LatticeChoice choose_lattice(std::size_t n, double side) {
    static const Lattice lattices[] = {
        {{{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}}, std::sqrt(0.5)},
        {{{0, 0, 0}, {0.5, 0.5, 0.5}}, std::sqrt(0.75)},
        {{{0, 0, 0}}, 1.0},
    };
    LatticeChoice best{nullptr, 1, -1.0};
    for (const auto& lat : lattices) {
        int cells = 1;
        while (lat.basis.size() * static_cast<std::size_t>(cells) * cells * cells < n) ++cells;
        const double nn = lat.nn * side / cells;
        if (best.lattice && best.lattice == &lattices[0] && best.nn >= 1.0) break; // FCC fits: keep it
        if (nn > best.nn + 1e-12) best = {&lat, cells, nn};
    }
    return best;
}

std::vector<Vec3> lattice_positions(std::size_t n, double side, Rng& rng) {
    const LatticeChoice choice = choose_lattice(n, side);
    const Lattice* best = choice.lattice;
    const int best_cells = choice.cells;
    const double a = side / best_cells;
    std::vector<Vec3> sites;
    for (int z = 0; z < best_cells; ++z)
        for (int y = 0; y < best_cells; ++y)
            for (int x = 0; x < best_cells; ++x)
                for (const auto& b : best->basis)
                    sites.push_back({(x + b[0] + 0.25) * a, (y + b[1] + 0.25) * a, (z + b[2] + 0.25) * a});
    // Fisher-Yates with our own generator: a random subset of the sites, in random order.
    for (std::size_t i = sites.size() - 1; i > 0; --i) std::swap(sites[i], sites[rng.below(i + 1)]);
    sites.resize(n);
    return sites;
}

double min_distance(const std::vector<Vec3>& pos, double side) {
    CellList cells(side, pos.size(), 1.0);
    cells.insert_all(pos);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pos.size(); ++i)
        cells.for_neighbors(pos[i], static_cast<int>(i), pos,
                            [&](int, const Vec3& d) { best = std::min(best, norm2(d)); });
    return std::sqrt(best);
}

// Hard-sphere Monte Carlo at diameter `size`, which grows to the smallest pair distance after
// every sweep (capped at 1): sparse lattices of small N start with sites closer than one
// diameter, and the growth removes those overlaps before the requested melting sweeps.
void melt(std::vector<Vec3>& pos, double side, std::int64_t sweeps, Rng& rng) {
    if (pos.size() < 2) return;
    const PeriodicBox box{side};
    CellList cells(side, pos.size(), 1.0);
    cells.insert_all(pos);
    double size = std::min(1.0, min_distance(pos, side));
    double step = 0.1;
    std::int64_t done = 0, growth = 0;
    while (done < sweeps || size < 1.0) {
        // A sweep at N = 1e7 takes seconds: SIGINT/SIGTERM are honoured between sweeps.
        if (stop_requested())
            throw Interrupted(fmt::format("interrupted by signal {} while building the initial state "
                                          "(Monte Carlo sweep {} of {}); nothing was written",
                                          stop_signal(), done, sweeps));
        std::size_t accepted = 0;
        const double size2 = size * size;
        for (std::size_t k = 0; k < pos.size(); ++k) {
            const int i = static_cast<int>(rng.below(pos.size()));
            Vec3 trial = pos[i] + Vec3{rng.uniform(-step, step), rng.uniform(-step, step),
                                       rng.uniform(-step, step)};
            for (int d = 0; d < 3; ++d) box.wrap(trial[d]);
            bool overlap = false;
            cells.for_neighbors(trial, i, pos, [&](int, const Vec3& d) { overlap |= norm2(d) < size2; });
            if (overlap) continue;
            cells.remove(i);
            pos[i] = trial;
            cells.insert(i, cells.cell_index(trial));
            ++accepted;
        }
        const double rate = static_cast<double>(accepted) / static_cast<double>(pos.size());
        step = std::clamp(step * (rate > 0.4 ? 1.2 : 0.8), 1e-4, std::min(0.5 * side, 1.0));
        if (size < 1.0) {
            size = std::min(1.0, min_distance(pos, side));
            if (++growth > 5000)
                throw ConfigError(fmt::format("box.solid_fraction: could not place {} spheres without overlap in "
                                              "a box of {:.4g} diameters (no cubic lattice for this count spaces "
                                              "them a diameter apart, and 5000 growth sweeps did not either); "
                                              "lower box.solid_fraction or choose a count such as 4 k^3 or 2 k^3",
                                              pos.size(), side));
        } else {
            ++done;
        }
    }
}

} // namespace

void validate_placement(const Scene& scene) {
    const auto n = static_cast<std::size_t>(scene.particles.count);
    const double side = scene.derived.box_side / scene.particles.diameter;
    const double nn = choose_lattice(n, side).nn;
    const double phi = scene.box.solid_fraction;
    if (nn >= 1.0 || phi <= kMaxGrowthFraction) return;
    throw ConfigError(fmt::format(
        "box.solid_fraction = {}: {} spheres cannot be placed in this box without overlap (no cubic lattice for "
        "this count spaces them a diameter apart: the best has {:.4g} diameters, and growing a disordered "
        "packing to one diameter fails above solid fraction {}); lower box.solid_fraction, or choose a count "
        "that fills a lattice such as 4 k^3 (FCC, up to 0.74) or 2 k^3 (BCC, up to 0.68)",
        phi, n, nn, kMaxGrowthFraction));
}

double minimum_pair_distance(const ParticleState& state) {
    return min_distance(state.position, state.box_side);
}

ParticleState make_initial_state(const Scene& scene) {
    const auto n = static_cast<std::size_t>(scene.particles.count);
    const double side = scene.derived.box_side / scene.particles.diameter;
    ParticleState st;
    st.box_side = side;
    Rng pos_rng(scene.initial.seed, 0), vel_rng(scene.initial.seed, 1);
    st.position = lattice_positions(n, side, pos_rng);
    melt(st.position, side, scene.initial.melt_sweeps, pos_rng);
    st.image.assign(n, {0, 0, 0});

    auto gaussian = [&](std::vector<Vec3>& v, double std_dev) {
        v.resize(n);
        Vec3 mean{};
        for (auto& x : v) {
            x = {vel_rng.normal() * std_dev, vel_rng.normal() * std_dev, vel_rng.normal() * std_dev};
            mean += x;
        }
        return mean * (1.0 / static_cast<double>(n));
    };
    // Reduced velocity unit is velocity_std itself, so the target std is 1.
    const Vec3 mean = gaussian(st.velocity, 1.0);
    double sum2 = 0.0;
    for (auto& v : st.velocity) {
        v -= mean;
        sum2 += norm2(v);
    }
    if (scene.initial.exact_energy) {
        const double f = std::sqrt(3.0 * static_cast<double>(n) / sum2);
        for (auto& v : st.velocity) v *= f;
    }
    if (scene.has_rotation()) {
        const double w_std = scene.initial.angular_velocity_std / scene.units().angular_velocity();
        if (w_std > 0.0) gaussian(st.angular_velocity, w_std);
        else st.angular_velocity.assign(n, Vec3{});
    }
    return st;
}

} // namespace gg
