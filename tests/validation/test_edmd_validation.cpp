// edmd against kinetic theory (docs/theory.md sections 1, 2, 4). Fixed seeds; each tolerance says
// where it comes from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <tuple>

#include <fmt/format.h>

#include "analysis/cooling_theory.hpp"
#include "analysis/fits.hpp"
#include "analysis/steady.hpp"
#include "analysis/theory.hpp"
#include "edmd/engine.hpp"
#include "error.hpp"
#include "initial_conditions.hpp"
#include "dsmc_white_noise.hpp"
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
// The means of a run's and its theory's local exponents over the samples k where late(k) holds
// (the last sample has no exponent); and how many there were.
template <class Late>
std::tuple<double, double, int> late_exponents(const std::vector<double>& neff, const std::vector<double>& neff_th,
                                               Late late) {
    double sum = 0, sum_th = 0;
    int count = 0;
    for (std::size_t k = 0; k + 1 < neff.size(); ++k)
        if (late(k)) {
            sum += neff[k];
            sum_th += neff_th[k];
            ++count;
        }
    return {count ? sum / count : 0.0, count ? sum_th / count : 0.0, count};
}
} // namespace

class ElasticGas : public ::testing::TestWithParam<double> {};

// Elastic hard spheres in equilibrium: energy conserved to round-off over 1e6 collisions; the
// collision rate and the virial pressure against Enskog + Carnahan-Starling; the exact relation
// Z - 1 = (omega sigma / 6) sqrt(pi m / T), which holds for any equation of state.
TEST_P(ElasticGas, RateAndPressureAgainstEnskogCarnahanStarling) {
    const double phi = GetParam();
    const long n = 2000;
    const auto sc = test::gas(n, phi, 1.0, 0.0, 11);
    edmd::Options opt;
    opt.rescale_threshold = 0;
    auto sim = edmd::make_simulation(sc, make_initial_state(sc), opt);
    const double e0 = 1.5 * n;
    sim->advance_collisions(40 * n); // melt the lattice memory: 40 collisions per particle
    const int blocks = 12;
    const std::uint64_t per_block = 80000;
    std::vector<double> omega, z, exact;
    for (int b = 0; b < blocks; ++b) {
        const auto c0 = sim->stats().collisions;
        const double v0 = sim->stats().virial_total, t0 = sim->time();
        sim->advance_collisions(per_block);
        const double dt = sim->time() - t0;
        const double w = 2.0 * static_cast<double>(sim->stats().collisions - c0) / (n * dt);
        const double zz = 1.0 + (sim->stats().virial_total - v0) / (3.0 * n * 1.0 * dt); // T = 1
        omega.push_back(w / theory::enskog_rate(phi, 1, 1, 1));
        z.push_back(zz / theory::z_cs(phi));
        exact.push_back((zz - 1.0) / (w / 6.0 * std::sqrt(std::numbers::pi)));
    }
    EXPECT_GE(sim->stats().collisions, 1000000u);
    const auto st = sim->state();
    EXPECT_NEAR(st.translational_energy(), e0, 1e-12 * e0);
    // Tolerance: 4 standard errors of the block means plus the known bias of Carnahan-Starling
    // against simulation, +0.3 % at phi = 0.4 and < 0.1 % below 0.3 (docs/theory.md 2.3).
    const double cs_bias = phi >= 0.35 ? 0.004 : 0.0015;
    const auto mo = moments(omega), mz = moments(z), me = moments(exact);
    std::printf("phi %.2f: omega/omega_E = %.5f +- %.5f, Z/Z_CS = %.5f +- %.5f, exact relation = %.5f +- %.5f\n",
                phi, mo.mean, mo.se, mz.mean, mz.se, me.mean, me.se);
    EXPECT_NEAR(mo.mean, 1.0, 4 * mo.se + cs_bias) << "omega/omega_E, se " << mo.se;
    EXPECT_NEAR(mz.mean, 1.0, 4 * mz.se + cs_bias) << "Z/Z_CS, se " << mz.se;
    EXPECT_NEAR(me.mean, 1.0, 4 * me.se + 1e-4) << "exact relation, se " << me.se;
    EXPECT_LT(me.se, 0.002); // the sample is large enough to make the check sharp
}
INSTANTIATE_TEST_SUITE_P(Densities, ElasticGas, ::testing::Values(0.1, 0.4));

// Homogeneous cooling in a shear-stable box (phi = 0.1, e = 0.85: L/L_c = 0.74, docs/theory.md 6.1)
// through twenty decades of energy: no stall, Haff's law with tau close to Enskog theory, the
// collision count 6/(1 - e^2) ln(1 + t/tau), and the local exponent tending to 2.
TEST(HomogeneousCooling, TwentyDecadesFollowHaff) {
    const long n = 1000;
    const auto sc = test::gas(n, 0.1, 0.85, 0.0, 5);
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    const double tau_theory = theory::haff_tau_sonine(0.1, 0.85, 1, 1, 1);
    std::vector<double> t, e, c;
    for (double x = 1e-2; x < 1e12; x *= 1.3) {
        sim->advance_to(x * tau_theory);
        t.push_back(sim->time());
        e.push_back(sim->state().translational_energy() / (1.5 * n));
        c.push_back(2.0 * static_cast<double>(sim->stats().collisions) / n);
        if (e.back() < 1e-20) break;
    }
    ASSERT_LT(e.back(), 1e-20) << "did not reach 1e-20";
    EXPECT_GT(sim->stats().rescalings, 2u);
    const auto fit = analysis::fit_haff(t, e, 1e300);
    std::printf("tau_fit / tau_Enskog+Sonine = %.4f, final E/E0 = %.3g after %.1f collisions per particle\n",
                fit.tau / tau_theory, e.back(), c.back());
    // Enskog theory neglects velocity correlations, which speed cooling up by a few % at
    // phi = 0.1 (docs/theory.md 1.5); single-run fluctuations of tau are ~1 % for N = 1000.
    EXPECT_NEAR(fit.tau / tau_theory, 1.0, 0.05);
    for (std::size_t k = 0; k < t.size(); ++k) {
        // Energy fluctuations of a 1000-sphere gas, ~ sqrt(2/(3N)) = 2.6 % (4 sigma ~ 10 %).
        EXPECT_NEAR(e[k] / theory::haff_energy_ratio(t[k], fit.tau), 1.0, 0.11) << "t/tau " << t[k] / fit.tau;
        const double c_theory = theory::haff_collisions_per_particle(t[k], fit.tau, 0.85);
        if (c_theory > 20) {
            EXPECT_NEAR(c[k] / c_theory, 1.0, 0.03);
        }
    }
    const auto neff = analysis::local_exponent(t, e);
    double late = 0;
    int count = 0;
    for (std::size_t k = 0; k + 1 < t.size(); ++k)
        if (t[k] > 1e6 * fit.tau) {
            late += neff[k];
            ++count;
        }
    ASSERT_GT(count, 5);
    EXPECT_NEAR(late / count, 2.0, 0.02);
}

// Viscoelastic spheres (docs/theory.md 9) in a shear-stable box (phi = 0.1, e = 0.85 at the
// mean impact speed: L/L_c = 0.74 at the start, and e -> 1 as the gas cools): the energy
// follows the theory (Enskog rate with e(g) averaged over a Maxwellian's collisions) through
// sixteen decades, and the local exponent tends to the theory's, which tends to 5/3.
TEST(ViscoelasticCooling, SixteenDecadesFollowTheTheoryAndApproachFiveThirds) {
    const long n = 1000;
    const auto sc = test::scene("[particles]\ncount = 1000\n[box]\nsolid_fraction = 0.1\n[contact]\nfriction = 0\n"
                                "restitution = 0.85\nmodel = \"viscoelastic\"\n[initial]\nseed = 5\n");
    const auto th = analysis::cooling_theory(sc);
    const double unit_t = sc.units().time();
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    std::vector<double> t, e, t_si, c;
    for (double x = 1e-2; x < 1e16; x *= 1.3) {
        sim->advance_to(x * th.tau / unit_t);
        t.push_back(sim->time());
        t_si.push_back(sim->time() * unit_t);
        c.push_back(2.0 * static_cast<double>(sim->stats().collisions) / n); // each collision counts for two
        e.push_back(sim->state().translational_energy() / (1.5 * n));
        if (e.back() < 1e-16) break;
    }
    ASSERT_LT(e.back(), 1e-16) << "did not reach 1e-16";
    EXPECT_GT(sim->stats().rescalings, 1u);
    const auto pred = th.energies(t_si);
    const double e0 = pred[0].first;
    double worst = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
        const double ratio = e[k] / (pred[k].first / e0 * e[0]);
        worst = std::max(worst, std::abs(ratio - 1));
        // As for Haff's law (HomogeneousCooling above): Enskog theory neglects velocity
        // correlations (a few %, and their effect on the time scale compounds in E(t)), and a
        // 1000-sphere gas fluctuates by sqrt(2/(3N)) = 2.6 % (4 sigma ~ 10 %): 0.15 in all.
        EXPECT_NEAR(ratio, 1.0, 0.15) << "t/tau " << t_si[k] / th.tau;
    }
    std::vector<double> et(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) et[k] = pred[k].first;
    const auto [late, late_th, count] =
        late_exponents(analysis::local_exponent(t, e), analysis::local_exponent(t_si, et),
                       [&](std::size_t k) { return e[k] < 1e-10; });
    ASSERT_GT(count, 5);
    std::printf("viscoelastic: worst |E/E_theory - 1| = %.3f; late n_eff = %.4f, theory %.4f (5/3 = 1.6667)\n",
                worst, late, late_th);
    // The theory's late exponent is 5/3 plus corrections of order q at the thermal speed
    // (here q ~ 0.086 (T/T0)^{1/10} < 0.01 below E/E0 = 1e-10): within 0.03 of 5/3; the
    // measured one tracks it to the fluctuations of ln E between samples (~0.02).
    EXPECT_NEAR(late_th, 5.0 / 3.0, 0.03);
    EXPECT_NEAR(late, late_th, 0.03);
    // Collisions per particle against the theory's (the Enskog rate along its T(t), theory.md 9.3).
    const auto c_th = th.collisions_per_particle(t_si);
    double worst_c = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
        if (c[k] > 10) worst_c = std::max(worst_c, std::abs(c[k] / c_th[k] - 1));
    std::printf("viscoelastic: %.4g collisions per particle (theory %.4g), worst |C/C_theory - 1| = %.4f\n", c.back(),
                c_th.back(), worst_c);
    // C integrates w_E ~ T^{1/2}, so the energy's deviations from the theory (1.9 % here) enter at
    // half their size, and the Enskog rate itself is right to ~1 % at phi = 0.1 (ElasticGas):
    // 0.05 (measured 0.0094).
    EXPECT_LT(worst_c, 0.05);
}

// The theory's collision count for smooth constant-e spheres is Haff's closed form (theory.md 1.4).
TEST(HomogeneousCooling, TheoryCollisionCountIsHaffs) {
    const auto sc = test::scene("[contact]\nfriction = 0\nrestitution = 0.85\n");
    const auto th = analysis::cooling_theory(sc);
    const std::vector<double> t{0.01 * th.tau, th.tau, 1e3 * th.tau, 1e8 * th.tau};
    const auto c = th.collisions_per_particle(t);
    for (std::size_t k = 0; k < t.size(); ++k) {
        const double haff = theory::haff_collisions_per_particle(t[k], th.tau, 0.85);
        EXPECT_NEAR(c[k], haff, 2e-5 * haff) << "t/tau " << t[k] / th.tau;
    }
}

// Rough viscoelastic spheres (docs/theory.md 9.5): Walton's rule (mu = 0.1, beta0 = 0.33) with
// each impact's e(g_n), e = 0.9 at the mean impact speed of the initial gas (L/L_c = 0.86 at the
// start; the box grows more stable as e -> 1). T_tr and T_rot follow the Walton-rule kinetic theory
// with the viscoelastic e through 1e4 Haff times (E_tr falls by ~3e7), and as e -> 1 the cooling
// returns to Haff's t^-2, set by the tangential loss alone (the e = 1 Walton-rule theory): unlike
// smooth viscoelastic spheres (t^-5/3, above), rough ones do not cool ever slower.
TEST(ViscoelasticCooling, RoughSpheresFollowTheWaltonRuleTheory) {
    const auto sc = test::scene("[particles]\ncount = 1000\n[box]\nsolid_fraction = 0.1\n[contact]\nfriction = 0.1\n"
                                "restitution = 0.9\nmodel = \"viscoelastic\"\n[initial]\nseed = 7\n");
    const auto th = analysis::cooling_theory(sc);
    ASSERT_TRUE(th.rough && th.viscoelastic);
    const double unit_t = sc.units().time();
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    std::vector<double> t_si, tr, rot;
    for (double x = 1e-2; x < 1e4; x *= 1.5) {
        sim->advance_to(x * th.tau / unit_t);
        t_si.push_back(sim->time() * unit_t);
        const auto st = sim->state();
        tr.push_back(st.translational_energy());
        rot.push_back(st.rotational_energy());
    }
    const auto pred = th.energies(t_si);
    const double scale = tr[0] / pred[0].first; // reduced against SI energies
    double worst_tr = 0, worst_rot = 0;
    for (std::size_t k = 0; k < t_si.size(); ++k) {
        const double r_tr = tr[k] / (pred[k].first * scale);
        worst_tr = std::max(worst_tr, std::abs(r_tr - 1));
        // As for the smooth case: Enskog theory neglects velocity correlations and the gas
        // fluctuates by sqrt(2/(3N)) = 2.6 % (4 sigma ~ 10 %): 0.15 for T_tr.
        EXPECT_NEAR(r_tr, 1.0, 0.15) << "t/tau " << t_si[k] / th.tau;
        if (t_si[k] > th.tau) { // T_rot starts at 0: compare once it has grown
            const double r_rot = rot[k] / (pred[k].second * scale);
            worst_rot = std::max(worst_rot, std::abs(r_rot - 1));
            EXPECT_NEAR(r_rot, 1.0, 0.15) << "t/tau " << t_si[k] / th.tau;
        }
    }
    std::printf("rough viscoelastic: E_tr fell to %.3g of E0; T_rot/T_tr at the end %.3g (theory %.3g); worst "
                "|E/E_theory - 1| = %.3f (translation), %.3f (rotation)\n",
                tr.back() / tr[0], rot.back() / tr.back(), pred.back().second / pred.back().first, worst_tr, worst_rot);
    EXPECT_LT(tr.back() / tr[0], 1e-5);
    // The local exponent of E_tr over the last decade: theory and run both near 2.
    std::vector<double> et(pred.size());
    for (std::size_t k = 0; k < pred.size(); ++k) et[k] = pred[k].first;
    const auto [late, late_th, count] =
        late_exponents(analysis::local_exponent(t_si, tr), analysis::local_exponent(t_si, et),
                       [&](std::size_t k) { return t_si[k] > 1e3 * th.tau; });
    ASSERT_GT(count, 3);
    std::printf("rough viscoelastic: late n_eff = %.4f, theory %.4f (Haff: 2)\n", late, late_th);
    // The theory's late exponent is 2 less the fading normal loss (order q ~ 0.06 (T/T0)^{1/10},
    // a few % of a at the end): within 0.1 of 2; the run's tracks it to the sample-to-sample
    // fluctuations of ln E (~0.05 over the last decade's 6 samples).
    EXPECT_NEAR(late_th, 2.0, 0.1);
    EXPECT_NEAR(late, late_th, 0.1);
}

namespace {
// A driven edmd run sampled every `duration/samples` s: T_tr (J), a2, T_rot/T_tr and the collision
// rate per particle over each interval (1/s).
struct DrivenSeries {
    std::vector<double> t, temp, a2, ratio, rate;
};
DrivenSeries driven_series(const Scene& sc, double duration, int samples) {
    const double unit_t = sc.units().time(), n = static_cast<double>(sc.particles.count);
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    DrivenSeries d;
    double last_c = 0, last_t = 0;
    for (int k = 1; k <= samples; ++k) {
        const double tk = duration * k / samples;
        sim->advance_to(tk / unit_t);
        const auto st = sim->state();
        double s2 = 0, s4 = 0, w2 = 0;
        for (const auto& v : st.velocity) {
            s2 += norm2(v);
            s4 += norm2(v) * norm2(v);
        }
        for (const auto& w : st.angular_velocity) w2 += norm2(w);
        const double c = 2.0 * static_cast<double>(sim->stats().collisions) / n;
        d.t.push_back(tk);
        d.temp.push_back(s2 / (3 * n) * sc.derived.temperature0); // T = m <v_x^2>, reduced to J
        d.a2.push_back(0.6 * (s4 / n) / ((s2 / n) * (s2 / n)) - 1);
        d.ratio.push_back(ParticleState::kInertia * w2 / s2); // T_rot/T_tr = I<w^2>/(m<v^2>), m = sigma = 1
        d.rate.push_back((c - last_c) / (tk - last_t));
        last_c = c, last_t = tk;
    }
    EXPECT_EQ(sim->stats().rescalings, 0u); // a driven gas is never rescaled
    return d;
}
} // namespace

// The white-noise driven steady state (docs/theory.md 10): edmd's pair kicks, N = 1000, phi = 0.1,
// e = 0.9, 0.3 s (~530 collision times; the temperature relaxes in 1/(3 m D / T) = 4 ms), two
// seeds, sampled every 0.5 ms. Means after the MSER-5 cut, errors from block averaging
// (analysis/steady.hpp). Tolerances: 4 standard errors plus the theory's neglect of velocity
// correlations, which grow with dissipation (theory.md 10.4, runs of this scene at other e: T/T_Enskog
// = 0.99-1.005 at e = 0.95, 1.054 at 0.5, 1.08 at 0.3; a2 above the formula by 0.005 at 0.5, 0.007 at 0.3):
// 2 % for T and the collision rate, 0.005 for a2.
TEST(DrivenSteadyState, TemperatureAndA2FollowEnskogWithTheDrivenSonineCorrection) {
    for (int seed = 1; seed <= 2; ++seed) {
        const auto sc = test::scene(fmt::format("[particles]\ncount = 1000\n[box]\nsolid_fraction = 0.1\n[contact]\n"
                                                "friction = 0\nrestitution = 0.9\n[thermostat]\nkind = \"white_noise\"\n"
                                                "[initial]\nseed = {}\n", seed));
        const auto [t, temp, a2, ratio, rate] = driven_series(sc, 0.3, 600);
        const double from = t[analysis::mser_start(temp)];
        const auto T = analysis::steady_mean(t, temp, from), A2 = analysis::steady_mean(t, a2, from),
                   W = analysis::steady_mean(t, rate, from);
        const double ts = sc.derived.thermostat_temperature, a2_th = theory::sonine_a2_driven(0.9);
        const double w_th = theory::enskog_rate(0.1, sc.particles.diameter, sc.particles.mass, ts) * (1 - a2_th / 16);
        std::printf("seed %d (from %.3g s, %zu samples): T/T_theory = %.4f +- %.4f, a2 = %.4f +- %.4f (theory %.4f), "
                    "rate/theory = %.4f +- %.4f\n", seed, from, T.samples, T.mean / ts, T.error / ts, A2.mean, A2.error,
                    a2_th, W.mean / w_th, W.error / w_th);
        EXPECT_NEAR(T.mean / ts, 1.0, 4 * T.error / ts + 0.02);
        EXPECT_NEAR(A2.mean, a2_th, 4 * A2.error + 0.005);
        EXPECT_NEAR(W.mean / w_th, 1.0, 4 * W.error / w_th + 0.02);
    }
}

// The kicks reproduce Gaussian white noise (docs/theory.md 10.1, issue 33): edmd's driven a2 at e = 0.5,
// at the default 10 kicks per collision time and at 3, against an exact solution of the homogeneous
// Boltzmann equation with Gaussian noise (DSMC, tests/support/dsmc_white_noise.hpp). At solid
// fraction 0.01 velocity correlations are negligible (at 0.1 both edmd and softdem sit 0.006 above
// Enskog's a2), so the gas must match the DSMC's a2 within the runs' error: 4 seeds of 415
// collisions per particle for each K (block error ~0.002 each, 0.001 pooled) and DSMC's 20000
// velocities over 400 mean free times (~0.0004); tolerance 4 combined standard errors plus 0.001 for
// the remaining correlations. Kicking random pairs (a Poisson number of kicks per sphere) gave
// a2 = 0.031 at K = 10 and 0.047 at K = 3 on this scene (bias ~0.06/K).
TEST(DrivenSteadyState, KicksGiveTheA2OfGaussianWhiteNoise) {
    const auto ref = test::dsmc_white_noise(0.5, 20000, 400.0, 3);
    std::printf("Gaussian white noise (DSMC): a2 = %.4f +- %.4f; van Noije-Ernst (first Sonine) %.4f\n", ref.a2.mean,
                ref.a2.error, theory::sonine_a2_driven(0.5));
    for (const int kicks : {10, 3}) {
        double sum = 0, var = 0;
        const int seeds = 4;
        for (int seed = 1; seed <= seeds; ++seed) {
            const auto sc = test::scene(fmt::format(
                "[particles]\ncount = 1000\n[box]\nsolid_fraction = 0.01\n[contact]\nfriction = 0\nrestitution = 0.5\n"
                "[thermostat]\nkind = \"white_noise\"\nkicks_per_collision = {}\n[initial]\nseed = {}\n", kicks, seed));
            const auto [t, temp, a2, ratio, rate] = driven_series(sc, 3.0, 600);
            const auto A2 = analysis::steady_mean(t, a2, t[analysis::mser_start(temp)]);
            sum += A2.mean / seeds;
            var += A2.error * A2.error / (seeds * seeds);
        }
        const double err = std::sqrt(var + ref.a2.error * ref.a2.error);
        std::printf("edmd, %d kicks per collision time: a2 = %.4f +- %.4f\n", kicks, sum, std::sqrt(var));
        EXPECT_NEAR(sum, ref.a2.mean, 4 * err + 0.001) << kicks << " kicks per collision time";
    }
}

// Rough spheres driven on their translations (docs/theory.md 10.6): Walton's rule with the heating
// 2 m D, Maxwellian. T_rot is steady where b(R) = 0: R = 0.119 at e = 0.9, mu = 0.1, beta0 = 0.33
// (the cooling state has no such ratio here: its T_rot/T_tr grows without bound). Tolerances: 4 block errors plus
// the theory's accuracy, 2 % in T_tr as for smooth spheres at e = 0.9 (the Enskog rate, §10.4) and
// 4 % in R: the Maxwellian product misses the correlations of v and w that inelastic rough
// collisions build (Brilliantov et al., PRL 98, 128001 (2007)); edmd gives 0.97 of the theory's R
// at 3, 10 and 30 kicks per collision time, so the gap is the theory's, not the kicks'.
TEST(DrivenSteadyState, RoughSpheresReachTheDrivenWaltonRatio) {
    const auto sc = test::scene("[particles]\ncount = 1000\n[box]\nsolid_fraction = 0.1\n[contact]\nfriction = 0.1\n"
                                "restitution = 0.9\ntangential_restitution = 0.33\n[thermostat]\nkind = \"white_noise\"\n"
                                "[initial]\nseed = 3\n");
    const auto [t, temp, a2, ratio, rate] = driven_series(sc, 0.5, 1000);
    const double from = t[std::max(analysis::mser_start(temp), analysis::mser_start(ratio))];
    const auto T = analysis::steady_mean(t, temp, from), R = analysis::steady_mean(t, ratio, from);
    const double ts = sc.derived.thermostat_temperature, r_th = sc.derived.thermostat_ratio;
    std::printf("rough driven (from %.3g s): T/T_theory = %.4f +- %.4f, T_rot/T_tr = %.4f +- %.4f (theory %.4f)\n", from,
                T.mean / ts, T.error / ts, R.mean, R.error, r_th);
    EXPECT_NEAR(T.mean / ts, 1.0, 4 * T.error / ts + 0.02);
    EXPECT_NEAR(R.mean / r_th, 1.0, 4 * R.error / r_th + 0.04);
}

// Smooth viscoelastic spheres driven by white noise (docs/theory.md 10.7): 2 m D = zeta(T) T with the
// Enskog rate and e(g) averaged over a Maxwellian's collisions (e = 0.8 at 1 m/s: <1 - e^2> = 0.33
// at T_s). Tolerances: 4 block errors plus 2 % (the Enskog theory's accuracy at this dissipation,
// as for smooth constant-e spheres at e = 0.8-0.9, §10.4; the neglected a2 moves T by 0.2 %).
TEST(DrivenSteadyState, ViscoelasticSpheresFollowTheAveragedLoss) {
    const auto sc = test::scene("[particles]\ncount = 1000\n[box]\nsolid_fraction = 0.1\n[contact]\nfriction = 0\n"
                                "restitution = 0.8\nmodel = \"viscoelastic\"\n[thermostat]\nkind = \"white_noise\"\n"
                                "[initial]\nseed = 4\n");
    const auto [t, temp, a2, ratio, rate] = driven_series(sc, 0.3, 600);
    const double from = t[analysis::mser_start(temp)];
    const auto T = analysis::steady_mean(t, temp, from), W = analysis::steady_mean(t, rate, from);
    const double ts = sc.derived.thermostat_temperature;
    const double w_th = theory::enskog_rate(0.1, sc.particles.diameter, sc.particles.mass, ts);
    std::printf("viscoelastic driven (from %.3g s): T/T_theory = %.4f +- %.4f, rate/Enskog = %.4f +- %.4f\n", from,
                T.mean / ts, T.error / ts, W.mean / w_th, W.error / w_th);
    EXPECT_NEAR(T.mean / ts, 1.0, 4 * T.error / ts + 0.02);
    EXPECT_NEAR(W.mean / w_th, 1.0, 4 * W.error / w_th + 0.02);
}

// Inelastic collapse (docs/theory.md 4.3): e = 0.3 at phi = 0.4 collapses without the TC model
// (the engine must stop with a diagnosis, never hang) and runs through with it.
TEST(InelasticCollapse, DetectedWithoutTcAndPreventedWithTc) {
    const auto base = std::string("[particles]\ncount = 1000\n[box]\nsolid_fraction = 0.4\n"
                                  "[contact]\nrestitution = 0.3\nfriction = 0\n[initial]\nseed = 2\n");
    {
        const auto sc = test::scene(base);
        auto sim = edmd::make_simulation(sc, make_initial_state(sc));
        try {
            sim->advance_collisions(20000000);
            FAIL() << "no collapse detected in 2e7 collisions";
        } catch (const PhysicsError& e) {
            EXPECT_NE(std::string(e.what()).find("edmd.tc"), std::string::npos);
        }
    }
    {
        // tc = 1e-4 mean free times at T0 (the mean free time is d / (v0 w_E t0) = 0.05 ms here).
        const auto sc = test::scene(base + "[edmd]\ntc = 5e-9\n");
        auto sim = edmd::make_simulation(sc, make_initial_state(sc));
        EXPECT_NO_THROW(sim->advance_collisions(2000000));
        EXPECT_LT(sim->state().translational_energy(), 1e-3 * 1500);
    }
    {
        // The elastic-below-threshold guard instead (docs/theory.md 4.4): u = 1e-3 velocity_std,
        // whose bias on the cooling rate is below 1e-6 until E has fallen to 1e-3 of E0
        // (x = m u^2 / 4T = 2.5e-4 there, delta ~ x^2/2).
        const auto sc = test::scene(base + "[edmd]\nelastic_below = 1e-3\n");
        auto sim = edmd::make_simulation(sc, make_initial_state(sc));
        EXPECT_NO_THROW(sim->advance_collisions(2000000));
        EXPECT_LT(sim->state().translational_energy(), 1e-3 * 1500);
    }
}
