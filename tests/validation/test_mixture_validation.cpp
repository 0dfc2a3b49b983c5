// Mixtures in edmd against kinetic theory (docs/theory.md 11). Fixed seeds; each tolerance says
// where it comes from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include <fmt/format.h>

#include "analysis/cooling_theory.hpp"
#include "analysis/mixture.hpp"
#include "edmd/engine.hpp"
#include "initial_conditions.hpp"
#include "species.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {
struct Moments {
    double mean = 0, se = 0;
};
Moments moments(const std::vector<double>& x) {
    Moments m;
    for (double v : x) m.mean += v;
    m.mean /= static_cast<double>(x.size());
    double s2 = 0;
    for (double v : x) s2 += (v - m.mean) * (v - m.mean);
    m.se = std::sqrt(s2 / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()));
    return m;
}
/// Size ratio 2 and mass ratio 8 (one material), n0 small and n1 large spheres.
Scene bidisperse(long n0, long n1, double phi, double e, unsigned seed, const std::string& extra = "") {
    return test::scene(fmt::format("[box]\nsolid_fraction = {}\n[contact]\nrestitution = {}\n[initial]\nseed = {}\n"
                                   "[[species]]\nname = \"small\"\ncount = {}\ndiameter = 1e-3\ndensity = 2500\n"
                                   "[[species]]\nname = \"large\"\ncount = {}\ndiameter = 2e-3\ndensity = 2500\n{}",
                                   phi, e, seed, n0, n1, extra));
}
/// The species in reduced units at the scene's densities.
std::vector<theory::MixtureSpecies> reduced_mixture(const Scene& sc) {
    const SpeciesTable t = species_table(sc);
    const double v = std::pow(sc.derived.box_side / sc.particles.diameter, 3);
    std::vector<theory::MixtureSpecies> mix;
    for (std::size_t k = 0; k < t.size(); ++k) mix.push_back({static_cast<double>(t.count[k]) / v, t.diameter[k], t.mass[k]});
    return mix;
}
/// Each species' temperature T_k = m_k <|v - U|^2>/3 (reduced), U the centre-of-mass velocity.
std::vector<double> species_temperatures(const ParticleState& st, const SpeciesTable& t) {
    Vec3 p{};
    double mass = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
        p += st.velocity[i] * st.mass[i];
        mass += st.mass[i];
    }
    const Vec3 u = p * (1.0 / mass);
    std::vector<double> temp(t.size(), 0.0);
    for (std::size_t i = 0; i < st.size(); ++i) temp[t.of[i]] += st.mass[i] * norm2(st.velocity[i] - u);
    for (std::size_t k = 0; k < t.size(); ++k) temp[k] /= 3.0 * static_cast<double>(t.count[k]);
    return temp;
}
} // namespace

// The elastic binary mixture in equilibrium (size ratio 2, mass ratio 8, equal numbers, phi = 0.2,
// N = 2000): the virial pressure against the BMCSL equation of state, each pair's collision rate
// against Enskog's with the BMCSL contact value (so the contact values g_ij(sigma_ij) themselves,
// theory.md 11.2), and equipartition T_large = T_small. 12 blocks of 100 collisions per particle
// after 40 to forget the lattice. Tolerances: 4 standard errors of the block means plus BMCSL's own
// accuracy at phi = 0.2: 0.5 % for the pressure and 2 % for the contact values (BMCSL's known
// deviations from simulated binary hard spheres grow with density and size ratio and stay within
// these below phi = 0.3 at size ratio 2; theory.md 11.1, recalled).
TEST(MixtureEquilibrium, PressureAndContactValuesFollowBmcslWithEquipartition) {
    const long n0 = 1000, n1 = 1000, n = n0 + n1;
    const auto sc = bidisperse(n0, n1, 0.2, 1.0, 5);
    const SpeciesTable table = species_table(sc);
    const auto mix = reduced_mixture(sc);
    edmd::Options opt;
    opt.rescale_threshold = 0;
    auto sim = edmd::make_simulation(sc, make_initial_state(sc), opt);
    sim->advance_collisions(40 * n / 2);
    std::vector<edmd::CollisionRecord> log;
    sim->record_collisions(&log);
    const double z_th = theory::bmcsl_pressure(mix, 1.0) / ((mix[0].number_density + mix[1].number_density) * 1.0);
    std::vector<double> z, ratio, g[3];
    const double volume = std::pow(sc.derived.box_side / sc.particles.diameter, 3);
    for (int b = 0; b < 12; ++b) {
        log.clear();
        const double v0 = sim->stats().virial_total, t0 = sim->time();
        sim->advance_collisions(100 * n / 2);
        const double dt = sim->time() - t0;
        z.push_back((1.0 + (sim->stats().virial_total - v0) / (3.0 * n * dt)) / z_th); // T = 1 exactly (elastic)
        const auto temp = species_temperatures(sim->state(), table);
        ratio.push_back(temp[1] / temp[0]);
        double counts[3] = {0, 0, 0};
        for (const auto& c : log) counts[table.pair_index(table.of[c.i], table.of[c.j])] += 1.0;
        for (int i = 0; i < 2; ++i)
            for (int j = i; j < 2; ++j) {
                const std::size_t p = table.pair_index(i, j);
                const double expected = theory::pair_collision_rate(mix, i, j, theory::bmcsl_contact(mix, i, j), 1.0, 1.0) *
                                        volume * dt;
                g[p].push_back(counts[p] / expected);
            }
    }
    const auto mz = moments(z), mr = moments(ratio);
    std::printf("elastic mixture: Z/Z_BMCSL = %.5f +- %.5f, T_large/T_small = %.4f +- %.4f\n", mz.mean, mz.se, mr.mean,
                mr.se);
    EXPECT_NEAR(mz.mean, 1.0, 4 * mz.se + 0.005);
    EXPECT_NEAR(mr.mean, 1.0, 4 * mr.se + 1e-3);
    const char* names[] = {"small-small", "small-large", "large-large"};
    for (int p = 0; p < 3; ++p) {
        const auto mg = moments(g[p]);
        std::printf("  g_%s / BMCSL = %.4f +- %.4f\n", names[p], mg.mean, mg.se);
        EXPECT_NEAR(mg.mean, 1.0, 4 * mg.se + 0.02) << names[p];
    }
}

// The homogeneous cooling state of the same mixture at e = 0.8, phi = 0.05 (N = 1000, L/L_c = 0.57 by
// the equal-sphere estimate, so the gas stays homogeneous): the temperature ratio T_large/T_small
// against the Garzo-Dufty root of zeta_small = zeta_large (Maxwellian approximation, BMCSL contact
// values; theory.md 11.3), 1.370 here; and again with e_small-small = 0.9 and e_large-large = 0.7
// ([[species_pairs]]; the unlike pair keeps 0.8). Six seeds, each averaged from 50 to 400 collisions per
// particle (the ratio relaxes from 1 within ~20). Tolerance: 4 standard errors of the seeds' means
// plus 2 %, the size of the Sonine corrections that the Maxwellian approximation leaves out (in
// runs of this scene the ratio sits 1 % below it; at phi = 0.1 in a larger box, near the shear
// instability, 2-4 % above it).
TEST(MixtureCooling, TemperatureRatioFollowsGarzoDufty) {
    for (const char* pairs : {"", "[[species_pairs]]\nspecies = [\"small\", \"small\"]\nrestitution = 0.9\n"
                                  "[[species_pairs]]\nspecies = [\"large\", \"large\"]\nrestitution = 0.7\n"}) {
    std::vector<double> means;
    double theory_ratio = 0;
    for (unsigned seed = 1; seed <= 6; ++seed) {
        const auto sc = bidisperse(500, 500, 0.05, 0.8, seed, pairs);
        theory_ratio = sc.derived.temperature_ratio;
        const SpeciesTable table = species_table(sc);
        auto sim = edmd::make_simulation(sc, make_initial_state(sc));
        sim->advance_collisions(50 * 500);
        double sum = 0;
        int k = 0;
        for (; k < 350; ++k) {
            sim->advance_collisions(500);
            const auto temp = species_temperatures(sim->state(), table);
            sum += temp[1] / temp[0];
        }
        means.push_back(sum / k);
    }
    const auto m = moments(means);
    std::printf("HCS mixture, e = 0.8%s: T_large/T_small = %.4f +- %.4f, Garzo-Dufty %.4f\n",
                *pairs ? " (e_ss = 0.9, e_ll = 0.7)" : "", m.mean, m.se, theory_ratio);
    if (!*pairs) {
        EXPECT_NEAR(theory_ratio, 1.3705, 5e-4); // the theory value quoted above
    }
    EXPECT_NEAR(m.mean / theory_ratio, 1.0, 4 * m.se / theory_ratio + 0.02);
    }
}

// Rough mixtures (docs/theory.md 11.6): the HCS of a rough binary mixture (size ratio 2, mass ratio
// 8, equal numbers, phi = 0.05, e = 0.8), N = 1000, six seeds, each averaged from 50 to 400 collisions
// per particle, against the theory of Walton's rule per pair with Maxwellian translational and
// rotational velocities per species. Two frictions:
//   mu = 10, beta0 = 0.5: sticking but for grazing impacts; T_l/T_s and both species' T_rot/T_tr.
//   mu = 0.5, beta0 = 0.4: half the impacts slide; T_l/T_s and the small species' T_rot/T_tr. Not the
//   large species' mean T_rot: sliding friction spins a sphere down at a rate set by its impacts'
//   normal impulses, not by its spin, and in Haff cooling those impulses add up to a finite total, so
//   a sphere that spins fast against the thermal scale keeps its spin for ever. From ~80 collisions
//   per particle on, a few such large spheres carry their species' mean T_rot (seen in runs of this
//   scene: the median stays near 1.1 T_tr while the mean grows without bound), a tail that the
//   Maxwellian theory leaves out (theory.md 11.6).
// Tolerance: 4 standard errors of the seeds' means plus 4 %, the Maxwellian approximation's own
// error: for smooth mixtures its Sonine corrections are ~2 % here (MixtureCooling above), and for rough
// spheres the neglected correlations of velocity and spin add as much (in these runs the spin ratios
// sit 2-3 % below the theory).
TEST(MixtureCooling, RoughTemperaturesFollowWaltonsRulePerPair) {
    struct Case { double mu, beta0; bool large_spin; };
    for (const Case c : {Case{10.0, 0.5, true}, Case{0.5, 0.4, false}}) {
        std::vector<double> tr, rot0, rot1;
        Scene sc0;
        for (unsigned seed = 1; seed <= 6; ++seed) {
            const auto sc = test::scene(fmt::format(
                "[box]\nsolid_fraction = 0.05\n[contact]\nrestitution = 0.8\nfriction = {}\ntangential_restitution = {}\n"
                "[initial]\nseed = {}\n[[species]]\nname = \"small\"\ncount = 500\ndiameter = 1e-3\ndensity = 2500\n"
                "[[species]]\nname = \"large\"\ncount = 500\ndiameter = 2e-3\ndensity = 2500\n", c.mu, c.beta0, seed));
            sc0 = sc;
            const SpeciesTable table = species_table(sc);
            auto sim = edmd::make_simulation(sc, make_initial_state(sc));
            sim->advance_collisions(50 * 500);
            double s_tr = 0, s0 = 0, s1 = 0;
            int k = 0;
            for (; k < 350; ++k) {
                sim->advance_collisions(500);
                const ParticleState st = sim->state();
                const auto temp = species_temperatures(st, table);
                double r[2] = {0, 0};
                for (std::size_t i = 0; i < st.size(); ++i)
                    r[table.of[i]] += table.inertia(static_cast<std::size_t>(table.of[i])) * norm2(st.angular_velocity[i]);
                for (int s = 0; s < 2; ++s) r[s] /= 3.0 * static_cast<double>(table.count[static_cast<std::size_t>(s)]);
                s_tr += temp[1] / temp[0];
                s0 += r[0] / temp[0];
                s1 += r[1] / temp[1];
            }
            tr.push_back(s_tr / k);
            rot0.push_back(s0 / k);
            rot1.push_back(s1 / k);
        }
        const auto m_tr = moments(tr), m0 = moments(rot0), m1 = moments(rot1);
        const double th_tr = sc0.derived.temperature_ratio, th0 = sc0.derived.rotation_ratio[0],
                     th1 = sc0.derived.rotation_ratio[1];
        std::printf("rough mixture, mu = %g, beta0 = %g: T_l/T_s = %.4f +- %.4f (theory %.4f); T_rot/T_tr small %.4f +- "
                    "%.4f (%.4f), large %.4f +- %.4f (%.4f)\n",
                    c.mu, c.beta0, m_tr.mean, m_tr.se, th_tr, m0.mean, m0.se, th0, m1.mean, m1.se, th1);
        EXPECT_NEAR(m_tr.mean / th_tr, 1.0, 4 * m_tr.se / th_tr + 0.04);
        EXPECT_NEAR(m0.mean / th0, 1.0, 4 * m0.se / th0 + 0.04);
        if (c.large_spin) {
            EXPECT_NEAR(m1.mean / th1, 1.0, 4 * m1.se / th1 + 0.04);
        }
    }
}

// Viscoelastic mixtures (docs/theory.md 11.7): the bidisperse gas (size ratio 2, mass ratio 8,
// 500 + 500 spheres, phi = 0.05) of viscoelastic spheres (e = 0.8 for the reference pair at the
// reference speed; each pair's e(g_n) from its own beta_ij), cooling for 2 s (~80 collisions per
// particle), four seeds, against the theory's integration of each species' temperature with each
// pair's e(g_n) averaged over its impacts (Maxwellian): the kinetic energy at 0.1, 0.5 and 2 s, and
// T_large/T_small averaged over 40 samples from 0.05 to 2 s (after ~15 collisions per particle),
// against the theory's mean over the same times. Tolerances: 4 standard errors of the seeds' means
// plus the Maxwellian approximation's error, 3 % for the energies (for smooth equal viscoelastic
// spheres the same approximation holds E(t) to ~1 %, theory.md 9.3) and 4 % for the ratio (as for
// the constant-e mixtures above, where it is 1-3 %).
TEST(MixtureCooling, ViscoelasticTemperaturesFollowEachPairsRestitution) {
    const std::vector<double> checks{0.1, 0.5, 2.0};
    std::vector<double> times;
    for (int k = 0; k < 40; ++k) times.push_back(0.05 * std::pow(40.0, k / 39.0));
    std::vector<std::vector<double>> energy(checks.size());
    std::vector<double> ratio;
    double ratio_theory = 0;
    std::vector<double> energy_theory;
    for (unsigned seed = 1; seed <= 4; ++seed) {
        const Scene s = test::scene(fmt::format(
            "[box]\nsolid_fraction = 0.05\n[contact]\nmodel = \"viscoelastic\"\nrestitution = 0.8\n[initial]\nseed = {}\n"
            "[[species]]\nname = \"small\"\ncount = 500\ndiameter = 1e-3\ndensity = 2500\n"
            "[[species]]\nname = \"large\"\ncount = 500\ndiameter = 2e-3\ndensity = 2500\n", seed));
        const auto th = analysis::cooling_theory(s);
        if (energy_theory.empty()) {
            for (const auto& [tr, rot] : th.energies(checks)) energy_theory.push_back(tr + rot);
            double sum = 0;
            for (double r : th.species_ratio(times)) sum += r;
            ratio_theory = sum / static_cast<double>(times.size());
        }
        const SpeciesTable table = species_table(s);
        const double unit_t = s.units().time(), unit_e = s.units().energy();
        auto sim = edmd::make_simulation(s, make_initial_state(s));
        double sum = 0;
        std::size_t next = 0;
        for (double t : times) {
            while (next < checks.size() && checks[next] <= t) {
                sim->advance_to(checks[next] / unit_t);
                double e = 0;
                const auto st = sim->state();
                for (std::size_t i = 0; i < st.size(); ++i) e += 0.5 * st.mass[i] * norm2(st.velocity[i]);
                energy[next].push_back(e * unit_e);
                ++next;
            }
            sim->advance_to(t / unit_t);
            const auto temp = species_temperatures(sim->state(), table);
            sum += temp[1] / temp[0];
        }
        ratio.push_back(sum / static_cast<double>(times.size()));
    }
    for (std::size_t c = 0; c < checks.size(); ++c) {
        const auto m = moments(energy[c]);
        std::printf("viscoelastic mixture: E(%g s)/theory = %.4f +- %.4f\n", checks[c], m.mean / energy_theory[c],
                    m.se / energy_theory[c]);
        EXPECT_NEAR(m.mean / energy_theory[c], 1.0, 4 * m.se / energy_theory[c] + 0.03) << checks[c];
    }
    const auto m = moments(ratio);
    std::printf("viscoelastic mixture: T_large/T_small = %.4f +- %.4f, theory %.4f\n", m.mean, m.se, ratio_theory);
    EXPECT_NEAR(m.mean / ratio_theory, 1.0, 4 * m.se / ratio_theory + 0.04);
}
