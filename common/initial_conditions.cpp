#include "initial_conditions.hpp"
#include "lees_edwards.hpp"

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
#include "species.hpp"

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

// The sweeps of both: `threshold(i, j, size, size2)` is the squared distance below which the
// pair (i, j) overlaps at the current `size` (size2 = size^2), `min_ratio()` the smallest pair
// distance over its contact distance, `stuck(size)` the error after 5000 growth sweeps.
template <class Threshold, class MinRatio, class Stuck>
void melt_sweeps(std::vector<Vec3>& pos, double side, std::int64_t sweeps, Rng& rng, double cell_width,
                 Threshold threshold, MinRatio min_ratio, Stuck stuck) {
    const PeriodicBox box{side};
    CellList cells(side, pos.size(), cell_width);
    cells.insert_all(pos);
    double size = std::min(1.0, min_ratio());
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
            cells.for_neighbors(trial, i, pos,
                                [&](int j, const Vec3& d) { overlap |= norm2(d) < threshold(i, j, size, size2); });
            if (overlap) continue;
            cells.remove(i);
            pos[i] = trial;
            cells.insert(i, cells.cell_index(trial));
            ++accepted;
        }
        const double rate = static_cast<double>(accepted) / static_cast<double>(pos.size());
        step = std::clamp(step * (rate > 0.4 ? 1.2 : 0.8), 1e-4, std::min(0.5 * side, 1.0));
        if (size < 1.0) {
            size = std::min(1.0, min_ratio());
            if (++growth > 5000) throw stuck(size);
        } else {
            ++done;
        }
    }
}

// Hard-sphere Monte Carlo at diameter `size`, which grows to the smallest pair distance after
// every sweep (capped at 1): sparse lattices of small N start with sites closer than one
// diameter, and the growth removes those overlaps before the requested melting sweeps.
void melt(std::vector<Vec3>& pos, double side, std::int64_t sweeps, Rng& rng) {
    if (pos.size() < 2) return;
    melt_sweeps(
        pos, side, sweeps, rng, 1.0, [](int, int, double, double size2) { return size2; },
        [&] { return min_distance(pos, side); },
        [&](double) {
            return ConfigError(fmt::format("box.solid_fraction: could not place {} spheres without overlap in "
                                           "a box of {:.4g} diameters (no cubic lattice for this count spaces "
                                           "them a diameter apart, and 5000 growth sweeps did not either); "
                                           "lower box.solid_fraction or choose a count such as 4 k^3 or 2 k^3",
                                           pos.size(), side));
        });
}

// Mixtures: the same Monte Carlo with each pair's contact distance sigma_ij = (d_i + d_j)/2 (scaled
// by `size`, which grows to min(1, min_ij r_ij/sigma_ij) after every sweep: after
// remove_overlaps() it is 1 from the start); cells as wide as the largest diameter.
double min_scaled_distance(const std::vector<Vec3>& pos, const std::vector<double>& diam, double side, double dmax) {
    CellList cells(side, pos.size(), dmax);
    cells.insert_all(pos);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pos.size(); ++i)
        cells.for_neighbors(pos[i], static_cast<int>(i), pos, [&](int j, const Vec3& d) {
            const double s = 0.5 * (diam[i] + diam[j]);
            best = std::min(best, norm2(d) / (s * s));
        });
    return std::sqrt(best);
}

void melt_mixture(std::vector<Vec3>& pos, const std::vector<double>& diam, double side, std::int64_t sweeps,
                  Rng& rng) {
    const double dmax = *std::max_element(diam.begin(), diam.end());
    melt_sweeps(
        pos, side, sweeps, rng, dmax,
        [&](int i, int j, double size, double) {
            const double s = size * 0.5 * (diam[static_cast<std::size_t>(i)] + diam[static_cast<std::size_t>(j)]);
            return s * s;
        },
        [&] { return min_scaled_distance(pos, diam, side, dmax); },
        [&](double size) {
            return ConfigError(fmt::format(
                "box.solid_fraction: could not place this mixture of {} spheres without overlap in a box of {:.4g} "
                "reference diameters: 5000 Monte Carlo growth sweeps reached {:.4g} of the contact distances "
                "from a lattice start; lower box.solid_fraction or the size ratio",
                pos.size(), side, size));
        });
}

// Mixtures start from the lattice with every sphere at its full size, overlapping where large
// spheres sit on neighbouring sites, and the overlaps are relaxed away: each sweep moves every
// overlapping pair apart along its line of centres by its overlap at contact distances inflated
// by kInflation, split in inverse proportion to the spheres' volumes (large spheres move less),
// Jacobi-style. Below jamming (random close packing ~0.64 for these mixtures) the overlap energy
// has zero-energy minima, which this descent reaches; the inflation leaves every pair at least
// 1e-4 sigma_ij apart at the true sizes. The Monte Carlo sweeps then melt what the relaxation
// leaves behind.
constexpr double kInflation = 1.0001, kOvershoot = 1.0002;
void remove_overlaps(std::vector<Vec3>& pos, const std::vector<double>& diam, double side) {
    const double dmax = *std::max_element(diam.begin(), diam.end()) * kInflation;
    const PeriodicBox box{side};
    std::vector<Vec3> shift(pos.size());
    // Stuck: the fewest overlaps seen has not fallen for 500 sweeps (a packing at or beyond jamming).
    std::size_t fewest = std::numeric_limits<std::size_t>::max();
    int since_fewest = 0;
    for (int sweep = 0; sweep < 20000; ++sweep) {
        if (stop_requested())
            throw Interrupted(fmt::format("interrupted by signal {} while building the initial state (overlap "
                                          "removal, sweep {}); nothing was written", stop_signal(), sweep));
        CellList cells(side, pos.size(), dmax);
        cells.insert_all(pos);
        std::fill(shift.begin(), shift.end(), Vec3{});
        std::size_t overlaps = 0;
        for (std::size_t i = 0; i < pos.size(); ++i)
            cells.for_neighbors(pos[i], static_cast<int>(i), pos, [&](int j, const Vec3& d) {
                const double s = kInflation * 0.5 * (diam[i] + diam[static_cast<std::size_t>(j)]);
                const double r2 = norm2(d);
                if (r2 >= s * s) return;
                ++overlaps;
                const double r = std::sqrt(r2);
                const Vec3 n = r > 0.0 ? d * (1.0 / r) : Vec3{1.0, 0.0, 0.0};
                const double vi = diam[i] * diam[i] * diam[i], vj = std::pow(diam[static_cast<std::size_t>(j)], 3);
                // Pair (i, j) is visited from both sides: each visit moves i only, to a little
                // beyond the inflated contact (a descent to exactly s would approach it from below).
                shift[i] -= n * ((kOvershoot * s - r) * vj / (vi + vj));
            });
        if (overlaps == 0) return;
        if (overlaps < fewest) {
            fewest = overlaps;
            since_fewest = 0;
        } else if (++since_fewest > 500) {
            break;
        }
        for (std::size_t i = 0; i < pos.size(); ++i) {
            pos[i] += shift[i];
            for (int d = 0; d < 3; ++d) box.wrap(pos[i][d]);
        }
    }
    throw ConfigError(fmt::format(
        "box.solid_fraction: this mixture of {} spheres cannot be placed without overlap at this solid fraction "
        "(the overlap relaxation stopped making progress with {} overlapping pairs: the packing is near jamming); "
        "lower box.solid_fraction",
        pos.size(), fewest / 2));
}

ParticleState make_mixture_state(const Scene& scene) {
    const SpeciesTable table = species_table(scene);
    const auto n = static_cast<std::size_t>(scene.particles.count);
    const double side = scene.derived.box_side / scene.particles.diameter;
    ParticleState st;
    st.box_side = side;
    st.diameter.resize(n);
    st.mass.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        st.diameter[i] = table.diameter[static_cast<std::size_t>(table.of[i])];
        st.mass[i] = table.mass[static_cast<std::size_t>(table.of[i])];
    }
    Rng pos_rng(scene.initial.seed, 0), vel_rng(scene.initial.seed, 1);
    st.position = lattice_positions(n, side, pos_rng);
    remove_overlaps(st.position, st.diameter, side);
    melt_mixture(st.position, st.diameter, side, scene.initial.melt_sweeps, pos_rng);
    st.image.assign(n, {0, 0, 0});
    // Each species at T0 = 1 (reduced): components of std 1/sqrt(m), each species' own momentum
    // removed (so the total is zero), and with initial.exact_energy each species rescaled to
    // (3/2) N_k T0 exactly: the mixture starts in equipartition.
    st.velocity.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double sd = 1.0 / std::sqrt(st.mass[i]);
        st.velocity[i] = {vel_rng.normal() * sd, vel_rng.normal() * sd, vel_rng.normal() * sd};
    }
    std::size_t first = 0;
    for (std::size_t k = 0; k < table.size(); ++k) {
        const auto count = static_cast<std::size_t>(table.count[k]);
        Vec3 mean{};
        for (std::size_t i = first; i < first + count; ++i) mean += st.velocity[i];
        mean *= 1.0 / static_cast<double>(count);
        double sum2 = 0.0;
        for (std::size_t i = first; i < first + count; ++i) {
            st.velocity[i] -= mean;
            sum2 += table.mass[k] * norm2(st.velocity[i]);
        }
        if (scene.initial.exact_energy && count > 1 && sum2 > 0.0) {
            const double f = std::sqrt(3.0 * static_cast<double>(count) / sum2);
            for (std::size_t i = first; i < first + count; ++i) st.velocity[i] *= f;
        }
        first += count;
    }
    // Rough mixtures: every sphere's spin components of std initial.angular_velocity_std (the
    // same angular velocity for all species, as for equal spheres; T_rot,k = I_k w^2 then differs).
    if (scene.has_rotation()) {
        const double w_std = scene.initial.angular_velocity_std / scene.units().angular_velocity();
        st.angular_velocity.assign(n, Vec3{});
        if (w_std > 0.0)
            for (auto& w : st.angular_velocity) w = {vel_rng.normal() * w_std, vel_rng.normal() * w_std, vel_rng.normal() * w_std};
    }
    return st;
}

} // namespace

void validate_placement(const Scene& scene) {
    if (scene.is_mixture()) {
        // Random close packing of binary mixtures lies near 0.64-0.66; beyond kMaxMixtureFraction the
        // relaxation of the lattice start is not tried (below it, it may still fail: its own error).
        if (scene.box.solid_fraction > kMaxMixtureFraction)
            throw ConfigError(fmt::format(
                "box.solid_fraction = {} with [[species]]: mixtures are placed by relaxing the overlaps of a "
                "disordered start, which reaches at most about {} (random close packing of mixtures lies near "
                "0.64); lower box.solid_fraction", scene.box.solid_fraction, kMaxMixtureFraction));
        return;
    }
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
    if (!state.diameter.empty())
        return min_scaled_distance(state.position, state.diameter, state.box_side,
                                   *std::max_element(state.diameter.begin(), state.diameter.end()));
    return min_distance(state.position, state.box_side);
}

ParticleState make_initial_state(const Scene& scene) {
    if (scene.is_mixture()) return make_mixture_state(scene);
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
    if (scene.is_sheared()) {
        // Uniform shear flow (theory.md 12): the drawn velocities are the peculiar ones, on top of
        // the imposed flow u_x = rate (y - L/2) (reduced rate: rate d/v0).
        const LeesEdwards le{side, scene.shear.rate * scene.units().time()};
        for (std::size_t i = 0; i < n; ++i) st.velocity[i].x += le.flow(st.position[i].y);
    }
    return st;
}

} // namespace gg
