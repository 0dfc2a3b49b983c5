// Rough mixtures (docs/theory.md 11.6): the theory against its smooth (Garzo-Dufty) and one-species
// (WaltonCooling, Huthmann-Zippelius) limits and against a Monte Carlo collision integral of
// edmd's own rule; the rule's conservation laws; per-pair friction in the scene; both engines'
// loops of rough unequal spheres: conservation, restarts, and the rotational observers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <fmt/format.h>

#include "analysis/mixture.hpp"
#include "analysis/mixture_cooling.hpp"
#include "analysis/theory.hpp"
#include "edmd/engine.hpp"
#include "error.hpp"
#include "initial_conditions.hpp"
#include "io/checkpoint.hpp"
#include "reference_edmd.hpp"
#include "rng.hpp"
#include "rules/rough_walton.hpp"
#include "rules/smooth.hpp"
#include "rules/viscoelastic_pairs.hpp"
#include "analysis/viscoelastic.hpp"
#include "softdem/engine.hpp"
#include "species.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {

using Temps = theory::MixtureCooling::Temperatures;

/// A rough binary mixture: n0 spheres of 1 mm and n1 of `ratio` mm, one material.
std::string rough_binary(long n0, long n1, double ratio, double phi, double e, double mu, double beta0,
                         const std::string& extra = "") {
    return fmt::format("[box]\nsolid_fraction = {}\n[contact]\nrestitution = {}\nfriction = {}\ntangential_restitution = {}\n{}\n"
                       "[[species]]\nname = \"a\"\ncount = {}\ndiameter = 1e-3\ndensity = 2500\n"
                       "[[species]]\nname = \"b\"\ncount = {}\ndiameter = {}\ndensity = 2500\n",
                       phi, e, mu, beta0, extra, n0, n1, ratio * 1e-3);
}

double kinetic(const ParticleState& st) {
    double e = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i) {
        e += 0.5 * st.mass[i] * norm2(st.velocity[i]);
        if (st.angular_velocity.size() == st.size()) // smooth spheres carry none
            e += 0.5 * 0.1 * st.mass[i] * st.diameter[i] * st.diameter[i] * norm2(st.angular_velocity[i]);
    }
    return e;
}

/// softdem: the largest |E_kin + stored + dissipated - E0|/E0 over `duration` time units, checked
/// every 10 steps.
double worst_energy_error(softdem::Simulation& sim, double e0, double duration) {
    double worst = 0;
    const auto steps = static_cast<std::uint64_t>(duration / sim.time_step());
    for (std::uint64_t k = 0; k < steps; k += 10) {
        sim.advance_steps(10);
        const double e = kinetic(sim.state()) + sim.stats().contact_energy + sim.stats().dissipated;
        worst = std::max(worst, std::abs(e - e0) / e0);
    }
    return worst;
}

} // namespace

// ----------------------------------------------------------------------------------- theory
TEST(RoughMixtureTheory, SmoothPairsGiveGarzoDufty) {
    // mu = 0 everywhere: beta = -1, no tangential impulse; the translational rates are Garzo-Dufty's
    // (the same algebra, theory.md 11.6), to round-off.
    const std::vector<theory::MixtureSpecies> s{{0.05, 1.0, 1.0}, {0.01, 2.0, 8.0}};
    const std::vector<double> e{0.9, 0.7, 0.8};
    const theory::MixtureCooling th(s, e, {0.0, 0.0, 0.0}, 0.4);
    const Temps t{{1.0, 1.7}, {0.3, 0.9}};
    const auto r = th.rates(t);
    for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(-r.tr[i] / t.tr[i], theory::mixture_cooling_rate(s, i, t.tr, e),
                    1e-12 * theory::mixture_cooling_rate(s, i, t.tr, e));
        EXPECT_EQ(r.rot[i], 0.0);
    }
}

TEST(RoughMixtureTheory, OneSpeciesGivesWaltonCoolingAndHuthmannZippelius) {
    // One species: the pair's mean energy changes per collision are WaltonCooling's a and b (whose
    // Halton quadrature has ~0.1 % error: tolerance 0.5 %, plus 1e-4 T for values near 0); with
    // mu -> infinity beta = beta0 at every impact and the asymptotic ratio is Huthmann-Zippelius'
    // closed form (exact here up to the table's interpolation, 1e-6).
    const std::vector<theory::MixtureSpecies> one{{0.1, 1.0, 1.0}};
    struct Case { double e, mu, beta0; } cases[] = {{0.9, 0.2, 0.4}, {0.7, 0.05, 1.0}, {0.85, 1.0, -0.3}, {0.6, 0.5, 0.0}};
    for (const auto& c : cases) {
        const theory::MixtureCooling th(one, {c.e}, {c.mu}, c.beta0);
        const theory::WaltonCooling w(c.e, c.mu, c.beta0);
        for (double ratio : {0.0, 0.3, 1.0, 4.0}) {
            const auto [tr, rot] = th.energy_changes(0, 0, Temps{{1.0}, {ratio}});
            EXPECT_NEAR(-2.0 * tr, w.a(ratio), 5e-3 * std::abs(w.a(ratio)) + 1e-4) << c.mu << " R " << ratio;
            EXPECT_NEAR(2.0 * rot, w.b(ratio), 5e-3 * std::abs(w.b(ratio)) + 1e-4) << c.mu << " R " << ratio;
        }
        const auto hcs = th.hcs(1.0);
        if (std::isfinite(w.asymptotic_ratio())) {
            ASSERT_TRUE(hcs.converged);
            EXPECT_NEAR(hcs.ratio.rot[0], w.asymptotic_ratio(), 5e-3 * w.asymptotic_ratio() + 1e-4) << c.mu;
        } else {
            EXPECT_TRUE(std::isinf(hcs.ratio.rot[0])) << c.mu;
        }
    }
    for (double beta0 : {-0.5, 0.0, 0.6, 1.0}) {
        const theory::MixtureCooling th(one, {0.8}, {1e9}, beta0);
        const auto hz = theory::rough_cooling(0.1, 0.8, beta0);
        EXPECT_NEAR(th.hcs(1.0).ratio.rot[0], hz.ratio, 1e-6 * hz.ratio + 1e-9) << beta0;
    }
}

TEST(RoughMixtureTheory, EnergyChangesMatchAMonteCarloIntegralOfTheEdmdRule) {
    // The mean changes of species i's translational and rotational energy per collision with a j
    // sphere, from their definition: Maxwellian velocities and spins at four temperatures, impacts
    // weighted by the normal approach speed, edmd's rule of unequal spheres (PairMasses::rough)
    // applied to each. 1e6 draws: the standard error of each mean is a few 0.1 %; tolerance 5 of
    // them (plus 1e-9 for the values that vanish).
    Rng rng(77, 0);
    struct Case { double mi, mj, ai, aj, e, mu, beta0; Temps t; };
    const Case cases[] = {
        {1.0, 8.0, 0.5, 1.0, 0.8, 0.3, 0.5, {{1.0, 1.4}, {0.2, 0.6}}},   // Coulomb sliding and sticking
        {1.0, 8.0, 0.5, 1.0, 0.8, 10.0, 0.5, {{1.0, 1.4}, {0.2, 0.6}}},  // nearly always sticking
        {3.0, 1.0, 0.7, 0.5, 0.6, 0.05, 1.0, {{2.0, 1.0}, {1.5, 0.1}}},  // mostly sliding
    };
    for (const auto& c : cases) {
        const std::vector<theory::MixtureSpecies> s{{1e-9, 2.0 * c.ai, c.mi}, {1e-9, 2.0 * c.aj, c.mj}};
        const theory::MixtureCooling th(s, {c.e, c.e, c.e}, {c.mu, c.mu, c.mu}, c.beta0);
        const auto [tr_th, rot_th] = th.energy_changes(0, 1, c.t);
        edmd::RoughWaltonRule rule{c.e, c.mu, c.beta0};
        const edmd::PairMasses pm = edmd::PairMasses::rough(c.mi, c.mj, c.ai, c.aj, c.e, c.mu, 0.4);
        const double ii = 0.4 * c.mi * c.ai * c.ai, ij = 0.4 * c.mj * c.aj * c.aj;
        const int draws = 1000000;
        double w_sum = 0, tr_sum = 0, tr2 = 0, rot_sum = 0, rot2 = 0;
        auto gauss = [&](double var) {
            const double sd = std::sqrt(var);
            return Vec3{rng.normal() * sd, rng.normal() * sd, rng.normal() * sd};
        };
        for (int k = 0; k < draws; ++k) {
            Vec3 vi = gauss(c.t.tr[0] / c.mi), vj = gauss(c.t.tr[1] / c.mj);
            Vec3 wi = gauss(c.t.rot[0] / ii), wj = gauss(c.t.rot[1] / ij);
            Vec3 n = gauss(1.0);
            n *= 1.0 / norm(n);
            const double w = -dot(vi - vj, n); // approaching: g.n < 0 with n from j to i
            if (w <= 0.0) continue;
            const double tr0 = 0.5 * c.mi * norm2(vi), rot0 = 0.5 * ii * norm2(wi);
            rule.collide(vi, vj, &wi, &wj, n, pm);
            const double dtr = 0.5 * c.mi * norm2(vi) - tr0, drot = 0.5 * ii * norm2(wi) - rot0;
            w_sum += w;
            tr_sum += w * dtr;
            tr2 += w * w * dtr * dtr;
            rot_sum += w * drot;
            rot2 += w * w * drot * drot;
        }
        const double mean_w = w_sum / draws;
        const double tr_mc = tr_sum / w_sum, rot_mc = rot_sum / w_sum;
        const double tr_se = std::sqrt(tr2 / draws - (tr_sum / draws) * (tr_sum / draws)) / std::sqrt(draws) / mean_w;
        const double rot_se = std::sqrt(rot2 / draws - (rot_sum / draws) * (rot_sum / draws)) / std::sqrt(draws) / mean_w;
        EXPECT_NEAR(tr_th, tr_mc, 5.0 * tr_se + 1e-9) << "mu " << c.mu << " se " << tr_se;
        EXPECT_NEAR(rot_th, rot_mc, 5.0 * rot_se + 1e-9) << "mu " << c.mu << " se " << rot_se;
    }
}

TEST(RoughMixtureTheory, HcsEqualisesAllCoolingRates) {
    // Size ratio 2, mass ratio 8, e = 0.8, mu = 10, beta0 = 0.5: in the HCS all four temperatures
    // decay at one rate (to the solver's 1e-12), and the heavier species is hotter.
    const std::vector<theory::MixtureSpecies> s{{0.05, 1.0, 1.0}, {0.05 / 8, 2.0, 8.0}};
    const theory::MixtureCooling th(s, {0.8, 0.8, 0.8}, {10.0, 10.0, 10.0}, 0.5);
    const auto hcs = th.hcs(1.0);
    ASSERT_TRUE(hcs.converged);
    const auto r = th.rates(hcs.ratio);
    const double z = -r.tr[0] / hcs.ratio.tr[0];
    EXPECT_NEAR(z, hcs.cooling_rate, 1e-9 * z);
    for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(-r.tr[i] / hcs.ratio.tr[i], z, 1e-9 * z);
        EXPECT_NEAR(-r.rot[i] / hcs.ratio.rot[i], z, 1e-9 * z);
    }
    EXPECT_GT(hcs.ratio.tr[1], 1.0);
}

// ------------------------------------------------------------------------------------- rule
TEST(RoughMixtureRule, ConservesMomentumAndAngularMomentumAndMatchesEqualSpheres) {
    // Any impact: linear momentum and the angular momentum about the contact point (orbital plus
    // spins) are conserved to round-off; with e = 1, beta0 = 1 and sticking the energy too; with
    // equal masses and radii the rule equals the equal-sphere rule.
    Rng rng(5, 0);
    auto rnd = [&] { return Vec3{rng.normal(), rng.normal(), rng.normal()}; };
    const double mi = 1.0, mj = 5.0, ai = 0.5, aj = 0.9;
    for (int k = 0; k < 1000; ++k) {
        Vec3 n = rnd();
        n *= 1.0 / norm(n);
        Vec3 vi = rnd(), vj = rnd(), wi = rnd(), wj = rnd();
        if (dot(vi - vj, n) > 0.0) std::swap(vi, vj);
        const edmd::PairMasses pm = edmd::PairMasses::rough(mi, mj, ai, aj, 0.7, 0.3, 0.4);
        const edmd::RoughWaltonRule rule{0.7, 0.3, 0.4};
        const Vec3 ri = n * (ai + aj), rj{}; // j at the origin
        auto momentum = [&] { return vi * mi + vj * mj; };
        auto angular = [&] {
            return cross(ri, vi) * mi + cross(rj, vj) * mj + wi * (0.4 * mi * ai * ai) + wj * (0.4 * mj * aj * aj);
        };
        const Vec3 p0 = momentum(), l0 = angular();
        const auto o = rule.collide(vi, vj, &wi, &wj, n, pm);
        EXPECT_LT(norm(momentum() - p0), 1e-13 * (1.0 + norm(p0)));
        EXPECT_LT(norm(angular() - l0), 1e-13 * (1.0 + norm(l0)));
        EXPECT_GE(o.energy_loss, -1e-13);
    }
    for (int k = 0; k < 200; ++k) {
        Vec3 n = rnd();
        n *= 1.0 / norm(n);
        Vec3 vi = rnd(), vj = rnd(), wi = rnd(), wj = rnd();
        Vec3 vi2 = vi, vj2 = vj, wi2 = wi, wj2 = wj;
        const edmd::RoughWaltonRule rule{0.8, 0.25, 0.3};
        rule.collide(vi, vj, &wi, &wj, n);
        rule.collide(vi2, vj2, &wi2, &wj2, n, edmd::PairMasses::rough(1.0, 1.0, 0.5, 0.5, 0.8, 0.25, 0.4));
        EXPECT_LT(norm(vi - vi2) + norm(vj - vj2) + norm(wi - wi2) + norm(wj - wj2), 1e-13);
        // Elastic and perfectly rough (sticking): no loss.
        const edmd::RoughWaltonRule elastic{1.0, 1e9, 1.0};
        const auto o = elastic.collide(vi, vj, &wi, &wj, n, edmd::PairMasses::rough(2.0, 0.5, 0.6, 0.3, 1.0, 1e9, 0.4));
        EXPECT_NEAR(o.energy_loss, 0.0, 1e-12);
    }
}

// ------------------------------------------------------------------------------------ scene
TEST(RoughMixtureScene, PairFrictionDefaultsToTheScalarAndIsChecked) {
    const Scene smooth = test::scene(rough_binary(100, 50, 2.0, 0.1, 0.8, 0.0, 0.4));
    EXPECT_FALSE(smooth.rough());
    EXPECT_EQ(smooth.pair_friction, (std::vector<double>{0.0, 0.0, 0.0}));
    const std::string base = rough_binary(100, 50, 2.0, 0.1, 0.8, 0.2, 0.4);
    const Scene s = test::scene(base + "[[species_pairs]]\nspecies = [\"a\", \"b\"]\nfriction = 0.5\n"
                                       "[[species_pairs]]\nspecies = [\"b\", \"b\"]\nrestitution = 0.6\n");
    EXPECT_TRUE(s.rough());
    EXPECT_EQ(s.pair_friction, (std::vector<double>{0.2, 0.5, 0.2}));
    EXPECT_EQ(s.pair_restitution, (std::vector<double>{0.8, 0.8, 0.6}));
    EXPECT_EQ(species_table(s).friction, s.pair_friction);
    EXPECT_EQ(test::scene(s.resolved_toml()).pair_friction, s.pair_friction); // the resolved scene keeps them
    // One rough pair makes the mixture rough.
    const Scene one = test::scene(rough_binary(100, 50, 2.0, 0.1, 0.8, 0.0, 0.4) +
                                  "[[species_pairs]]\nspecies = [\"b\", \"a\"]\nfriction = 0.3\n");
    EXPECT_TRUE(one.rough());
    EXPECT_EQ(one.pair_friction, (std::vector<double>{0.0, 0.3, 0.0}));
    for (const auto& [pair, msg] : {std::pair{"friction = -0.1", "species_pairs[0].friction = -0.1 is outside [0, 10]"},
                                    std::pair{"friction = 11", "species_pairs[0].friction = 11.0 is outside [0, 10]"},
                                    std::pair{"friction = \"x\"", "species_pairs[0].friction must be a number"},
                                    std::pair{"", "species_pairs[0] gives neither restitution"}}) {
        try {
            test::scene(base + "[[species_pairs]]\nspecies = [\"a\", \"b\"]\n" + pair + "\n");
            ADD_FAILURE() << "no error for " << pair;
        } catch (const ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find(msg), std::string::npos) << e.what();
        }
    }
}

TEST(RoughMixtureScene, InitialSpinsHaveTheGivenStd) {
    const Scene sc = test::scene(rough_binary(3000, 1000, 2.0, 0.1, 0.8, 0.2, 0.4, "[initial]\nangular_velocity_std = 30\n"));
    const ParticleState st = make_initial_state(sc);
    ASSERT_EQ(st.angular_velocity.size(), st.size());
    const double w = 30.0 / sc.units().angular_velocity();
    double sum2 = 0.0;
    for (const auto& x : st.angular_velocity) sum2 += norm2(x);
    // 12000 components: the sample variance's relative standard error is sqrt(2/12000) = 1.3 %.
    EXPECT_NEAR(sum2 / (3.0 * st.size()) / (w * w), 1.0, 0.05);
}

// ------------------------------------------------------------------------------------- edmd
TEST(RoughMixtureEdmd, CollisionsMatchTheAllPairsReference) {
    // 40 spheres of 1 and 20 of 2 diameters (mass ratio 8) at phi 0.2, e = 0.8, mu = 0.3, starting
    // with spins: the same pairs collide at the same times as in the reference with each pair's
    // contact distance, reduced mass and each sphere's inertia (the spins feed back into the
    // velocities, so a wrong inertia or lever arm changes the later collisions).
    const Scene sc = test::scene(rough_binary(40, 20, 2.0, 0.2, 0.8, 0.3, 0.4, "[initial]\nangular_velocity_std = 500\n"));
    const ParticleState init = make_initial_state(sc);
    test::ReferenceEdmd<edmd::RoughWaltonRule> ref(init, edmd::RoughWaltonRule{0.8, 0.3, 0.4});
    edmd::Options opt;
    opt.rescale_threshold = 0;
    auto sim = edmd::make_simulation(sc, init, opt);
    std::vector<edmd::CollisionRecord> log;
    sim->record_collisions(&log);
    sim->advance_collisions(300);
    test::expect_same_collisions(log, ref, 300);
    const ParticleState a = sim->state();
    for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_LT(norm(a.angular_velocity[i] - ref.state().angular_velocity[i]), 1e-8 * (1.0 + norm(a.angular_velocity[i])));
}

TEST(RoughMixtureEdmd, MomentumIsConservedAndTheEnergyBalances) {
    // Size ratio 2, e = 0.8, mu = 0.2: the total momentum stays zero, the kinetic energy
    // (translational and rotational, each sphere's own mass and inertia) plus what the engine
    // counts as dissipated stays the initial energy (to 1e-9), and no spheres overlap.
    for (const char* extra : {"", "[edmd]\ntc = 1e-5\n"}) {
        const Scene sc = test::scene(rough_binary(600, 200, 2.0, 0.2, 0.8, 0.2, 0.4, extra));
        auto sim = edmd::make_simulation(sc, make_initial_state(sc));
        const double e0 = kinetic(sim->state());
        sim->advance_collisions(100000);
        const ParticleState st = sim->state();
        Vec3 p{};
        for (std::size_t i = 0; i < st.size(); ++i) p += st.velocity[i] * st.mass[i];
        const double e_unit = sc.units().energy();
        EXPECT_LT(norm(p), 1e-9);
        double rot = 0.0;
        for (std::size_t i = 0; i < st.size(); ++i)
            rot += 0.05 * st.mass[i] * st.diameter[i] * st.diameter[i] * norm2(st.angular_velocity[i]);
        EXPECT_GT(rot, 0.05 * kinetic(st)); // the friction spun the spheres up
        EXPECT_NEAR(kinetic(st) + sim->stats().dissipated, e0, 1e-9 * e0) << extra << " unit " << e_unit;
        EXPECT_GE(minimum_pair_distance(st), 1.0 - 1e-9);
    }
}

TEST(RoughMixtureEdmd, SplitRunsEqualContinuous) {
    // Restarts carry the spins with the renumbering (20000 spheres renumber; e = 0.8 rescales).
    const Scene sc = test::scene(rough_binary(16000, 4000, 2.0, 0.2, 0.8, 0.2, 0.4, "[initial]\nmelt_sweeps = 5\n"));
    const ParticleState init = make_initial_state(sc);
    edmd::Options o;
    o.rescale_threshold = 1e-2;
    auto continuous = edmd::make_simulation(sc, init, o);
    continuous->advance_collisions(600000);
    auto split = test::run_through_checkpoints([&] { return edmd::make_simulation(sc, init, o); },
                                               [](auto& s) { s.advance_collisions(200000); }, 3, "rough_mix.ckpt");
    EXPECT_GT(continuous->stats().rescalings, 0u);
    EXPECT_EQ(continuous->stats().dissipated, split->stats().dissipated);
    test::expect_same_state(continuous->state(), split->state());
}

// ---------------------------------------------------------------------------------- softdem
TEST(RoughMixtureSoftdem, MomentumIsConservedAndTheEnergyBalances) {
    // Size ratio 2, e = 0.8, mu = 0.3: the total momentum is conserved exactly (pairwise forces);
    // E_kin (with each I_k) + stored + dissipated stays E0 up to velocity Verlet's O(dt^2) error,
    // below 1e-3 at 50 steps per shortest contact over one time unit; the spheres spin up.
    const Scene sc = test::scene(rough_binary(200, 100, 2.0, 0.2, 0.8, 0.3, 0.4));
    auto sim = softdem::make_simulation(sc, make_initial_state(sc));
    const double e0 = kinetic(sim->state());
    const double worst = worst_energy_error(*sim, e0, 1.0);
    const ParticleState st = sim->state();
    Vec3 p{};
    double rot = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i) {
        p += st.velocity[i] * st.mass[i];
        rot += 0.05 * st.mass[i] * st.diameter[i] * st.diameter[i] * norm2(st.angular_velocity[i]);
    }
    std::printf("softdem rough mixture: %llu contacts, worst energy error %.3g, rotational %.3g of E0\n",
                static_cast<unsigned long long>(sim->stats().contacts), worst, rot / e0);
    EXPECT_GT(sim->stats().contacts, 100u);
    EXPECT_LT(norm(p), 1e-11);
    EXPECT_LT(worst, 1e-3);
    EXPECT_GT(rot, 0.005 * e0);
}

TEST(RoughMixtureSoftdem, SplitRunsEqualContinuous) {
    const Scene sc = test::scene(rough_binary(300, 100, 2.0, 0.2, 0.7, 0.3, 0.4));
    const ParticleState init = make_initial_state(sc);
    auto continuous = softdem::make_simulation(sc, init);
    continuous->advance_steps(6000);
    auto split = test::run_through_checkpoints([&] { return softdem::make_simulation(sc, init); },
                                               [](auto& s) { s.advance_steps(2000); }, 3, "rough_mix_softdem.ckpt");
    EXPECT_EQ(continuous->stats().dissipated, split->stats().dissipated);
    test::expect_same_state(continuous->state(), split->state());
}

// ------------------------------------------------------------------------ viscoelastic mixtures
namespace {
std::string viscoelastic_binary(long n0, long n1, double ratio, const std::string& extra = "") {
    return fmt::format("[box]\nsolid_fraction = 0.05\n[contact]\nmodel = \"viscoelastic\"\nrestitution = 0.8\n{}\n"
                       "[[species]]\nname = \"a\"\ncount = {}\ndiameter = 1e-3\ndensity = 2500\n"
                       "[[species]]\nname = \"b\"\ncount = {}\ndiameter = {}\ndensity = 2500\n",
                       extra, n0, n1, ratio * 1e-3);
}
} // namespace

TEST(ViscoelasticMixtureTheory, OneSpeciesGivesTheEqualSphereLoss) {
    // One species: dT/dt = -(w_E/3) <1 - e^2> T with the loss averaged over the colliding pairs'
    // normal speeds (analysis::viscoelastic_collision_loss, docs/theory.md 9.3): the same average
    // by another quadrature and table (theirs in y = g^2/(2 s^2), here in x = g/s), to 1e-4.
    const double nu = 0.1, n = nu * 6.0 / std::numbers::pi;
    for (double beta : {0.01, 0.1, 0.3}) {
        const auto th = theory::MixtureCooling::viscoelastic({{n, 1.0, 1.0}}, {beta});
        for (double t : {1.0, 1e-3, 1e-8}) {
            const double rate = -th.rates({{t}, {0.0}}).tr[0] / t;
            const double kappa = beta * std::pow(2.0 * t, 0.1); // beta s^{1/5}, s^2 = 2T/m
            const double expected = theory::enskog_rate(nu, 1.0, 1.0, t) * analysis::viscoelastic_collision_loss(kappa) / 3.0;
            EXPECT_NEAR(rate / expected, 1.0, 1e-4) << beta << " " << t;
        }
    }
}

TEST(ViscoelasticMixtureScene, EachPairHasItsOwnBetaAndBadInputIsRefused) {
    const Scene sc = test::scene(viscoelastic_binary(300, 100, 2.0));
    ASSERT_EQ(sc.derived.pair_viscoelastic_beta.size(), 3u);
    // The reference pair's beta is the equal spheres' (the material's A from the reference pair).
    EXPECT_NEAR(sc.derived.pair_viscoelastic_beta[0] / sc.derived.viscoelastic_beta, 1.0, 1e-12);
    // beta = A (rho/m*)^{2/5} with rho ~ sqrt(R*) and m* the reduced mass: for size ratio 2 and
    // mass ratio 8, (R*, m*) = (1/4, 1/2), (1/3, 8/9), (1/2, 4) in units of d_0 and m_0.
    const double b0 = sc.derived.pair_viscoelastic_beta[0];
    auto expect_ratio = [&](std::size_t p, double r_star, double m_star) {
        const double expected = std::pow(std::sqrt(r_star / 0.25) / (m_star / 0.5), 0.4);
        EXPECT_NEAR(sc.derived.pair_viscoelastic_beta[p] / b0, expected, 1e-12) << p;
    };
    expect_ratio(1, 1.0 / 3.0, 8.0 / 9.0);
    expect_ratio(2, 0.5, 4.0);
    EXPECT_TRUE(std::isnan(sc.derived.temperature_ratio)); // no HCS
    EXPECT_NE(sc.derived_report().find("pair 'a'-'b': viscoelastic (beta_ij = "), std::string::npos);
    for (const auto& [toml, msg] :
         {std::pair{viscoelastic_binary(300, 100, 2.0) + "[[species_pairs]]\nspecies = [\"a\", \"b\"]\nrestitution = 0.7\n",
                    std::string("species_pairs[0].restitution with contact.model = \"viscoelastic\"")},
          std::pair{viscoelastic_binary(300, 100, 2.0, "friction = 0.2\n"), std::string("contact.model = \"viscoelastic\" with friction")}}) {
        try {
            test::scene(toml);
            ADD_FAILURE() << "no error for " << msg;
        } catch (const ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find(msg), std::string::npos) << e.what();
        }
    }
    // softdem: each pair's Hertz contact; the step resolves the shortest (the small pair's at 6 velocity_std).
    EXPECT_NO_THROW(softdem::validate(sc));
    EXPECT_NE(softdem::describe(sc).find("viscoelastic hertz per pair of species"), std::string::npos);
    const auto& tc = sc.derived.pair_contact_duration;
    EXPECT_EQ(sc.derived.contact_duration, *std::min_element(tc.begin(), tc.end()));
    EXPECT_NEAR(tc[0], 3.2181 * std::pow(sc.derived.viscoelastic_rho_over_mass, -0.4) * std::pow(6.0 * sc.initial.velocity_std, -0.2),
                1e-12 * tc[0]);
}

TEST(ViscoelasticMixtureSoftdem, MomentumIsConservedAndTheEnergyBalances) {
    // 200 + 100 spheres (size ratio 2, mass ratio 8), each pair's viscoelastic Hertz contact: momentum
    // exactly (pairwise forces), E_kin + stored + dissipated = E0 up to velocity Verlet's error
    // (below 1e-3 at 50 steps per shortest contact over three time units at phi = 0.05, ~120 contacts).
    const Scene sc = test::scene(viscoelastic_binary(200, 100, 2.0));
    auto sim = softdem::make_simulation(sc, make_initial_state(sc));
    const double e0 = kinetic(sim->state());
    const double worst = worst_energy_error(*sim, e0, 3.0);
    const ParticleState st = sim->state();
    Vec3 p{};
    for (std::size_t i = 0; i < st.size(); ++i) p += st.velocity[i] * st.mass[i];
    std::printf("softdem viscoelastic mixture: %llu contacts, worst energy error %.3g, dissipated %.3g of E0\n",
                static_cast<unsigned long long>(sim->stats().contacts), worst, sim->stats().dissipated / e0);
    EXPECT_GT(sim->stats().contacts, 100u);
    EXPECT_LT(norm(p), 1e-11);
    EXPECT_LT(worst, 1e-3);
    EXPECT_GT(sim->stats().dissipated, 0.01 * e0);
}

TEST(ViscoelasticMixtureEdmd, EachCollisionHasItsPairsRestitutionAndTheEnergyBalances) {
    // The rule: a head-on collision of a pair with pair index p leaves -g_n'/g_n = e(beta_p g_n^{1/5})
    // (to round-off), whatever the masses. The loop (300 + 100 spheres, size ratio 2, with and
    // without TC): momentum stays zero and the kinetic energy plus the dissipated stays E0.
    const auto& e_of = analysis::ViscoelasticRestitution::get();
    edmd::ViscoelasticPairs<edmd::SmoothRule> rule{edmd::SmoothRule{1.0}, {0.05, 0.2, 0.4}, {}};
    rule.rescale(1.0);
    for (std::size_t p = 0; p < 3; ++p)
        for (double g : {0.1, 1.0, 3.0}) {
            Vec3 vi{g, 0.0, 0.0}, vj{};
            const Vec3 n{-1.0, 0.0, 0.0}; // from j to i: i sits at -x of j and moves towards it
            edmd::PairMasses pm = edmd::PairMasses::of(1.0, 8.0, 1.0);
            pm.pair = p;
            rule.collide(vi, vj, nullptr, nullptr, n, pm);
            EXPECT_NEAR(-(vi[0] - vj[0]) / g, e_of(rule.beta[p] * std::pow(g, 0.2)), 1e-13) << p << " " << g;
        }
    for (const char* extra : {"", "[edmd]\ntc = 1e-6\n"}) {
        const Scene sc = test::scene(viscoelastic_binary(300, 100, 2.0, "") + extra);
        auto sim = edmd::make_simulation(sc, make_initial_state(sc));
        EXPECT_NE(std::string(edmd::loop_name(sc)).find("viscoelastic"), std::string::npos);
        const double e0 = kinetic(sim->state());
        sim->advance_collisions(40000);
        const ParticleState st = sim->state();
        Vec3 p{};
        for (std::size_t i = 0; i < st.size(); ++i) p += st.velocity[i] * st.mass[i];
        EXPECT_LT(norm(p), 1e-9);
        EXPECT_NEAR(kinetic(st) + sim->stats().dissipated, e0, 1e-9 * e0);
        EXPECT_GT(sim->stats().dissipated, 0.1 * e0);
    }
}

TEST(ViscoelasticMixtureSoftdem, HeadOnCollisionsHaveEachPairsRestitution) {
    // One sphere of each species in a large box (2 of each, so that every pair of species meets in
    // one of two head-on collisions along x, far apart): each pair's realised restitution against the
    // viscoelastic e(beta_ij g^{1/5}) of edmd and the theory, at the scene's step (t_c/50 of the
    // shortest pair at 6 velocity_std). Tolerance 2e-3: the step's error at 50 steps per contact
    // (theory.md 9.4: ~1e-4 at the shortest contact; the longer contacts have more steps), plus the
    // table's interpolation.
    const Scene sc = test::scene("[box]\nsolid_fraction = 0.001\n[contact]\nmodel = \"viscoelastic\"\nrestitution = 0.8\n"
                                 "[[species]]\nname = \"a\"\ncount = 2\ndiameter = 1e-3\ndensity = 2500\n"
                                 "[[species]]\nname = \"b\"\ncount = 2\ndiameter = 2e-3\ndensity = 2500\n");
    const auto& e_of = analysis::ViscoelasticRestitution::get();
    const double v0 = sc.initial.velocity_std, g = 1.5; // relative speed in units of v0
    struct Pair { int i, j; std::size_t p; };
    for (const Pair pr : {Pair{0, 1, 0}, Pair{0, 2, 1}, Pair{2, 3, 2}}) {
        ParticleState st = make_initial_state(sc);
        const double L = st.box_side;
        for (std::size_t k = 0; k < st.size(); ++k) { // parked far from each other, at rest
            st.position[k] = {0.5 * L, (0.15 + 0.2 * static_cast<double>(k)) * L, 0.5 * L};
            st.velocity[k] = {};
        }
        const double sij = 0.5 * (st.diameter[static_cast<std::size_t>(pr.i)] + st.diameter[static_cast<std::size_t>(pr.j)]);
        st.position[static_cast<std::size_t>(pr.j)] = st.position[static_cast<std::size_t>(pr.i)] + Vec3{sij + 0.05, 0.0, 0.0};
        const double mi = st.mass[static_cast<std::size_t>(pr.i)], mj = st.mass[static_cast<std::size_t>(pr.j)];
        st.velocity[static_cast<std::size_t>(pr.i)] = {g * mj / (mi + mj), 0.0, 0.0}; // zero momentum
        st.velocity[static_cast<std::size_t>(pr.j)] = {-g * mi / (mi + mj), 0.0, 0.0};
        auto sim = softdem::make_simulation(sc, st);
        sim->advance_steps(static_cast<std::uint64_t>(0.2 / sim->time_step()));
        const ParticleState out = sim->state();
        const double after = out.velocity[static_cast<std::size_t>(pr.j)][0] - out.velocity[static_cast<std::size_t>(pr.i)][0];
        const double expected = e_of(sc.derived.pair_viscoelastic_beta[pr.p] * std::pow(g * v0, 0.2));
        EXPECT_EQ(sim->stats().contacts, 1u) << pr.p;
        EXPECT_NEAR(after / g, expected, 2e-3) << "pair " << pr.p;
        // edmd's loop on the same state: the same pair's e, to round-off.
        auto hard = edmd::make_simulation(sc, st);
        hard->advance_collisions(1);
        const ParticleState h = hard->state();
        EXPECT_NEAR((h.velocity[static_cast<std::size_t>(pr.j)][0] - h.velocity[static_cast<std::size_t>(pr.i)][0]) / g,
                    expected, 1e-12) << "edmd pair " << pr.p;
    }
}
