// Theory helpers against the tables of docs/theory.md (re-derived numbers, 3-4 digits).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "analysis/theory.hpp"
#include "analysis/viscoelastic.hpp"

namespace th = gg::theory;

TEST(Theory, CarnahanStarlingAndEnskog) {
    // docs/theory.md 2.2.
    EXPECT_NEAR(th::chi_cs(0.05), 1.13719, 1e-5);
    EXPECT_NEAR(th::chi_cs(0.4), 3.70370, 1e-5);
    EXPECT_NEAR(th::z_cs(0.2), 2.40625, 1e-5);
    EXPECT_NEAR(th::z_cs(0.3), (1 + 0.3 + 0.09 - 0.027) / std::pow(0.7, 3), 1e-12);
    EXPECT_NEAR(th::enskog_rate(0.4, 1, 1, 1), 20.0601, 1e-3);
}

TEST(Theory, HaffTauTable) {
    // docs/theory.md 1.6, units t0 = sigma sqrt(m/T0).
    const double nu[] = {0.05, 0.1, 0.2, 0.4}, e[] = {0.49, 0.85, 0.97};
    const double tau[4][3] = {{10.26, 28.08, 131.9}, {4.475, 12.25, 57.53}, {1.659, 4.542, 21.33}, {0.3936, 1.078, 5.061}};
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 3; ++b) EXPECT_NEAR(th::haff_tau(nu[a], e[b], 1, 1, 1) / tau[a][b], 1.0, 1e-3);
    EXPECT_TRUE(std::isinf(th::haff_tau(0.1, 1.0, 1, 1, 1)));
    // Collisions within tau: 6/(1 - e^2).
    EXPECT_NEAR(th::haff_collisions_per_particle(std::numbers::e - 1, 1.0, 0.85), 21.6216, 1e-3);
}

TEST(Theory, SonineA2Table) {
    EXPECT_NEAR(th::sonine_a2(0.49), 0.0556, 1e-4);
    EXPECT_NEAR(th::sonine_a2(0.85), -0.0153, 1e-4);
    EXPECT_NEAR(th::sonine_a2(0.97), -0.0065, 1e-4);
    EXPECT_NEAR(th::sonine_a2(1.0 / std::sqrt(2.0)), 0.0, 1e-12);
}

TEST(Theory, CriticalBoxSizeTable) {
    // docs/theory.md 6.1 (L_c / sigma); the table is rounded to 3 digits.
    EXPECT_NEAR(th::critical_box_size(0.05, 0.49), 30.5, 0.2);
    EXPECT_NEAR(th::critical_box_size(0.1, 0.85), 23.6, 0.2);
    EXPECT_NEAR(th::critical_box_size(0.4, 0.97), 20.0, 0.2);
    EXPECT_NEAR(th::critical_box_size(0.2, 0.49), 7.0, 0.1);
}

TEST(Theory, RoughAsymptoticRatio) {
    // docs/theory.md 3.3 table (q = 2/5).
    EXPECT_NEAR(th::rough_cooling(0.1, 0.97, 0.0).ratio, 0.444, 2e-3);
    EXPECT_NEAR(th::rough_cooling(0.1, 0.85, 1.0).ratio, 1.184, 2e-3);
    EXPECT_NEAR(th::rough_cooling(0.1, 0.49, 0.5).ratio, 1.586, 2e-3);
    // The ODEs relax to R* and then keep it.
    const auto tt = th::rough_temperatures(0.1, 0.85, 0.0, 1.0, 1.0, {50.0, 100.0});
    EXPECT_NEAR(tt[1].second / tt[1].first, 0.696, 5e-3);
    // Smooth limit beta = -1: pure Haff with tau = 2/zeta0.
    const auto smooth = th::rough_temperatures(0.1, 0.85, -1.0, 1.0, 0.0, {10.0});
    EXPECT_NEAR(smooth[0].first, th::haff_energy_ratio(10.0, th::haff_tau(0.1, 0.85, 1, 1, 1)), 1e-6);
}

// The Walton-rule kinetic theory (theory.hpp, docs/theory.md) against its closed-form limits.
// Tolerances: the collision averages are Halton-sequence quadratures over 2^16 impacts; against
// the closed forms they are measured within 0.05 % (R* within 0.15 %, where b and R a nearly
// cancel); 0.5 % (1 % for R*, 0.002 absolute near 0) leaves room for the table's interpolation.
TEST(Theory, WaltonCoolingSmoothLimit) {
    // mu = 0: smooth spheres, a = 1 - e^2 exactly for the drawn |g_n| distribution (<g_n^2> = 4),
    // b = 0, and tau = Haff's.
    const th::WaltonCooling w(0.85, 0.0, 0.33);
    for (double r : {0.0, 0.5, 2.0}) {
        EXPECT_NEAR(w.a(r), 1 - 0.85 * 0.85, 0.005 * (1 - 0.85 * 0.85)) << r;
        EXPECT_NEAR(w.b(r), 0.0, 1e-12) << r;
    }
    EXPECT_NEAR(w.haff_tau(0.1, 1.0, 1.0, 1.0, 0.0), th::haff_tau(0.1, 0.85, 1.0, 1.0, 1.0),
                0.005 * th::haff_tau(0.1, 0.85, 1.0, 1.0, 1.0));
}

TEST(Theory, WaltonCoolingConstantBetaMatchesHuthmannZippelius) {
    // mu -> infinity: every impact sticks, beta = beta0, and a = 4 (A - B R), b = 4 (B - C R).
    for (double beta0 : {-0.5, 0.0, 0.33, 1.0}) {
        const th::WaltonCooling w(0.85, 1e9, beta0);
        const auto hz = th::rough_cooling(0.1, 0.85, beta0);
        for (double r : {0.0, 0.5, 1.0, 2.0}) {
            const double a = 4 * (hz.A - hz.B * r), b = 4 * (hz.B - hz.C * r);
            EXPECT_NEAR(w.a(r), a, 0.005 * std::abs(a) + 0.002) << beta0 << " " << r;
            EXPECT_NEAR(w.b(r), b, 0.005 * std::abs(b) + 0.002) << beta0 << " " << r;
        }
        EXPECT_NEAR(w.asymptotic_ratio(), hz.ratio, 0.01 * hz.ratio) << beta0;
    }
}

TEST(Theory, WaltonCoolingCoulombSliding) {
    // Small friction (the seed paper's mu = 0.1): most impacts slide (beta < beta0), so rough
    // spheres cool faster than smooth ones and slower than always-sticking ones with the same
    // beta0. With spin alone (R -> infinity) every impact slides with |J_t| = mu |J_n|, and
    // a -> (1 - e^2) - mu^2 (1 + e)^2; the sliding dissipation of spin grows only like sqrt(R),
    // so T_rot/T_tr grows without bound (rotation freezes while translation cools on).
    const double e = 0.85, mu = 0.1;
    const th::WaltonCooling w(e, mu, 0.33), stick(e, 1e9, 0.33);
    EXPECT_GT(w.a(0.0), 1.05 * (1 - e * e));
    EXPECT_LT(w.a(0.0), stick.a(0.0));
    EXPECT_NEAR(w.a(999.0), (1 - e * e) - mu * mu * (1 + e) * (1 + e), 0.02);
    EXPECT_TRUE(std::isinf(w.asymptotic_ratio()));
    const auto T = w.temperatures(0.1, 1.0, 1.0, 1.0, 0.0, {100.0, 1000.0});
    EXPECT_GT(T[1].second / T[1].first, T[0].second / T[0].first);
    // Large friction approaches the always-sticking limit, which has a finite R*.
    const th::WaltonCooling rough(e, 5.0, 0.33);
    EXPECT_NEAR(rough.asymptotic_ratio(), stick.asymptotic_ratio(), 0.05 * stick.asymptotic_ratio());
}

// The theory follows R = T_rot/T_tr to the limit (issue 33: it stopped at R = 999, so a frozen-spin
// gas cooled at a(999) for ever). Exactly, a -> (1 - e^2) - mu^2 (1 + e)^2 as R -> infinity, from
// above like 1/sqrt(R) (the tangential impulse's correlation with the translational slip); the
// tables' Halton quadrature of 2^16 impacts reproduces the limit to 1e-4 (7e-5 here, 3e-4 of a; its
// error at R = 0 is of that order too). The default scene's late Haff time follows: 6/(w_E a) with
// the limit's a, to the quadrature's 3e-4 (5e-4 allowed), where the table's old end was 2.3 % off.
TEST(Theory, WaltonCoolingFollowsTheRatioToInfinity) {
    const double e = 0.85, mu = 0.1;
    const th::WaltonCooling w(e, mu, 0.33);
    const double limit = (1 - e * e) - mu * mu * (1 + e) * (1 + e);
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_NEAR(w.a(inf), limit, 1e-4);
    double last = w.a(999.0);
    for (double r = 2000.0; r < 1e15; r *= 10) { // monotonic approach, no kink at the table's old end
        const double a = w.a(r);
        EXPECT_LT(a, last) << r;
        EXPECT_GT(a, w.a(inf)) << r;
        last = a;
    }
    EXPECT_NEAR(w.a(1e12), w.a(inf), 1e-5);
    // tau at T0 for the default scene (phi 0.1, 1 mm, 1.308e-6 kg, T0 = m (1 m/s)^2): 0.013977 s,
    // where the table's end gave 0.0136555 s.
    const double m = 1.308e-6, t0 = m, sigma = 1e-3;
    const double tau = 6.0 / (th::enskog_rate(0.1, sigma, m, t0) * limit);
    EXPECT_NEAR(tau, 0.013977, 1e-6);
    EXPECT_NEAR(w.haff_tau(0.1, sigma, m, t0, inf), tau, 5e-4 * tau);
}

// ---- Walton's rule with the viscoelastic e(g_n) (docs/theory.md 9.5) ----
namespace {
// <1 - e(q)^2> over the collisions of a Maxwellian gas at T/m = 1, q = lambda g^{1/5}: among
// colliding pairs y = g^2/4 has the weight y exp(-y) (docs/theory.md 9.3); midpoint rule in u = y^{1/2}.
double normal_loss(double lambda) {
    const auto& e_of = gg::analysis::ViscoelasticRestitution::get();
    const int n = 4000;
    const double du = 8.0 / n;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        const double u = (i + 0.5) * du, y = u * u, e = e_of(lambda * std::pow(2.0 * u, 0.2));
        sum += (1 - e * e) * y * std::exp(-y) * 2 * u * du;
    }
    return sum;
}
} // namespace

// Tolerances: 2^14 impacts per point (WaltonCooling has 2^16; both Halton) and linear
// interpolation in ln lambda at 16 points per decade: 0.5 % + 0.002, as above.
TEST(Theory, ViscoelasticWaltonCoolingLimits) {
    // Reduced units: m = 1, T0 = 1, beta_ve = lambda at T0 (e = 0.85 at the mean impact speed
    // needs beta_ve ~ 0.08, the default scene's).
    const double beta_ve = 0.08;
    const double temps[] = {1.0, 0.3, 1e-6};
    // mu = 0: smooth viscoelastic spheres, a = <1 - e^2> (the smooth theory's loss), b = 0.
    const th::ViscoelasticWaltonCooling smooth(beta_ve, 1.0, 1.0, 0.0, 0.33);
    for (double t : temps) {
        const double loss = normal_loss(beta_ve * std::pow(t, 0.1));
        for (double r : {0.0, 1.0}) {
            EXPECT_NEAR(smooth.a(r, t), loss, 0.005 * loss) << "T " << t << " R " << r;
            EXPECT_NEAR(smooth.b(r, t), 0.0, 1e-12);
        }
    }
    // mu -> infinity (beta = beta0 at every impact): the normal and tangential impulses change
    // orthogonal parts of g, so a is the normal loss plus the tangential one of e = 1 spheres, and b
    // does not depend on e.
    const th::ViscoelasticWaltonCooling stick(beta_ve, 1.0, 1.0, 1e9, 0.33);
    const th::WaltonCooling elastic_stick(1.0, 1e9, 0.33);
    for (double t : temps)
        for (double r : {0.0, 0.5, 2.0}) {
            const double a = normal_loss(beta_ve * std::pow(t, 0.1)) + elastic_stick.a(r), b = elastic_stick.b(r);
            EXPECT_NEAR(stick.a(r, t), a, 0.005 * std::abs(a) + 0.002) << "T " << t << " R " << r;
            EXPECT_NEAR(stick.b(r, t), b, 0.005 * std::abs(b) + 0.002) << "T " << t << " R " << r;
        }
    // Coulomb friction with e -> 1 (a vanishing dissipation time): Walton's theory of e = 1.
    const th::ViscoelasticWaltonCooling soft(1e-9, 1.0, 1.0, 0.1, 0.33);
    const th::WaltonCooling elastic(1.0, 0.1, 0.33);
    for (double r : {0.0, 0.5, 2.0}) {
        EXPECT_NEAR(soft.a(r, 1.0), elastic.a(r), 0.005 * std::abs(elastic.a(r)) + 0.002) << r;
        EXPECT_NEAR(soft.b(r, 1.0), elastic.b(r), 0.005 * std::abs(elastic.b(r)) + 0.002) << r;
    }
    // With Coulomb friction the normal restitution enters the sliding test, and a viscoelastic gas
    // loses more than an elastic one at the same R while it is hot.
    const th::ViscoelasticWaltonCooling coulomb(beta_ve, 1.0, 1.0, 0.1, 0.33);
    EXPECT_GT(coulomb.a(0.5, 1.0), elastic.a(0.5) + 0.5 * normal_loss(beta_ve));
    EXPECT_GT(coulomb.a(0.5, 1.0), coulomb.a(0.5, 1e-6)); // e -> 1 as the gas cools
}

// ---- the white-noise driven gas (docs/theory.md 10) ----
TEST(Theory, DrivenSteadyState) {
    // van Noije & Ernst 1998, 3D white noise: a2(e) (values of the formula; a2 > 0 below e = 1/sqrt(2)).
    EXPECT_NEAR(th::sonine_a2_driven(1.0), 0.0, 1e-15);
    EXPECT_NEAR(th::sonine_a2_driven(0.5), 16 * 0.5 * 0.5 / (241 - 88.5 + 30 * 0.25 * 0.5), 1e-15);
    EXPECT_NEAR(th::sonine_a2_driven(0.8), 16 * 0.2 * (1 - 1.28) / (241 - 141.6 + 30 * 0.64 * 0.2), 1e-15);
    EXPECT_LT(th::sonine_a2_driven(0.8), 0.0);
    EXPECT_NEAR(th::sonine_a2_driven(std::sqrt(0.5)), 0.0, 1e-15);
    // Balance: 2 m D = zeta(T) T with zeta = (w_E/3)(1 - e^2)(1 + 3 a2/16).
    const double nu = 0.1, e = 0.8, m = 2.0, sigma = 0.5, T = 3.0;
    const double d = th::driven_noise(nu, e, sigma, m, T);
    const double zeta = th::enskog_rate(nu, sigma, m, T) / 3 * (1 - e * e) * (1 + 3 * th::sonine_a2_driven(e) / 16);
    EXPECT_NEAR(2 * m * d, zeta * T, 1e-12 * zeta * T);
    EXPECT_NEAR(th::driven_temperature(nu, e, sigma, m, d), T, 1e-12 * T);
    EXPECT_TRUE(std::isinf(th::driven_temperature(nu, 1.0, sigma, m, d)));
    // T(t) relaxes to T_s from either side; at e = 1 it grows as T0 + 2 m D t.
    const auto up = th::driven_temperatures(nu, e, sigma, m, d, 0.1 * T, {0.0, 1e3});
    const auto down = th::driven_temperatures(nu, e, sigma, m, d, 10 * T, {1e3});
    EXPECT_NEAR(up[0], 0.1 * T, 1e-15);
    EXPECT_NEAR(up[1], T, 1e-6 * T);
    EXPECT_NEAR(down[0], T, 1e-6 * T);
    const auto elastic = th::driven_temperatures(nu, 1.0, sigma, m, d, T, {2.0});
    EXPECT_NEAR(elastic[0], T + 2 * m * d * 2.0, 1e-9 * T);
}

// ---- the high-speed tails (docs/theory.md 10.5) ----
TEST(Theory, TailCoefficientsFollowFromTheEnskogRates) {
    // The derivation's two balances, written with the toolkit's own Enskog rates instead of the
    // reduced mu2: a sphere at speed c v_T (v_T = sqrt(2T/m)) far above thermal collides at
    // n pi sigma^2 chi c v_T. Cooling: the scaled variable drifts at zeta/2 c, so
    // A = 2 n pi sigma^2 chi v_T / zeta with zeta = 2/tau (Haff with the Sonine a2). Driven: the
    // diffusion D/v_T^2 in c balances the loss, A = (2/3) sqrt(n pi sigma^2 chi v_T^3 / D).
    const double nu = 0.2, sigma = 0.7, m = 1.9, T = 0.6;
    const double n = 6 * nu / (M_PI * sigma * sigma * sigma), vt = std::sqrt(2 * T / m);
    const double loss = n * M_PI * sigma * sigma * th::chi_cs(nu) * vt; // per unit c
    for (const double e : {0.1, 0.3, 0.6, 0.9, 0.99}) {
        const double zeta = 2.0 / th::haff_tau_sonine(nu, e, sigma, m, T);
        EXPECT_NEAR(th::tail_coefficient_cooling(e), 2 * loss / zeta, 1e-12 * (2 * loss / zeta)) << e;
        const double d = th::driven_noise(nu, e, sigma, m, T);
        const double a = 2.0 / 3.0 * std::sqrt(loss * vt * vt / d);
        EXPECT_NEAR(th::tail_coefficient_driven(e), a, 1e-12 * a) << e;
    }
    // e = 0.3 (studies/tails): A = 4.042 cooling, 1.908 driven; no tail in an elastic gas.
    EXPECT_NEAR(th::tail_coefficient_cooling(0.3), 4.042, 5e-4);
    EXPECT_NEAR(th::tail_coefficient_driven(0.3), 1.908, 5e-4);
    EXPECT_TRUE(std::isinf(th::tail_coefficient_cooling(1.0)));
    EXPECT_TRUE(std::isinf(th::tail_coefficient_driven(1.0)));
}

// ---- smooth viscoelastic spheres driven by white noise (docs/theory.md 10.7) ----
TEST(Theory, ViscoelasticDrivenSteadyState) {
    // 2 m D = zeta(T) T, zeta = (w_E/3) <1 - e^2>(kappa), kappa = beta (2T/m)^{1/10}. The two helpers
    // invert each other, and for nearly elastic spheres the loss is first order in q:
    // <1 - e^2> = 2 c1 Gamma(21/10) 2^{1/10} kappa (theory.md 9.2), to O(kappa) (1e-4 at kappa = 1e-5).
    using gg::analysis::viscoelastic_driven_noise;
    using gg::analysis::viscoelastic_driven_temperature;
    const double nu = 0.1, sigma = 1e-3, m = 1.3e-6;
    for (const double beta : {1e-6, 1e-3, 0.05}) {
        const double t = 2e-6, d = viscoelastic_driven_noise(nu, sigma, m, beta, t);
        EXPECT_NEAR(viscoelastic_driven_temperature(nu, sigma, m, beta, d), t, 1e-12 * t) << beta;
        EXPECT_GT(viscoelastic_driven_noise(nu, sigma, m, beta, 2 * t), 2.8 * d) << "zeta T grows faster than T^{3/2}";
    }
    const double t = 2e-6, beta = 1e-5 / std::pow(2 * t / m, 0.1); // kappa = 1e-5
    const double loss = 2 * gg::analysis::ViscoelasticRestitution::kC1 * std::tgamma(2.1) * std::pow(2.0, 0.1) * 1e-5;
    const double d = th::enskog_rate(nu, sigma, m, t) / 3 * loss * t / (2 * m);
    EXPECT_NEAR(viscoelastic_driven_noise(nu, sigma, m, beta, t) / d, 1.0, 1e-3);
}

// No theory integration can hang a run (issue 34): a sample time of 1e300 s (a crafted checkpoint, a
// run.duration of 1e120 s) would need ~1e300 RK4 steps, and steps below ulp(t) no longer move t.
// The series stops at StepBudget::kMaxSteps (analysis/step_budget.hpp) and is NaN from there: the
// theory is not computed there. Before, both calls below spun for ever.
TEST(Theory, IntegrationsAreBoundedAndSayWhereTheyStopped) {
    const auto T = th::driven_temperatures(0.1, 0.9, 1.0, 1.0, 1.0, 1.0, {1.0, 1e300});
    EXPECT_TRUE(std::isfinite(T[0]));
    EXPECT_TRUE(std::isnan(T[1]));
    const th::WaltonCooling w(0.5, 10.0, -1.0);
    const auto R = w.temperatures(0.1, 1.0, 1.0, 1.0, 0.0, {10.0, 1e300, 1e301});
    EXPECT_TRUE(std::isfinite(R[0].first) && std::isfinite(R[0].second));
    EXPECT_TRUE(std::isnan(R[1].first) && std::isnan(R[2].second));
}
