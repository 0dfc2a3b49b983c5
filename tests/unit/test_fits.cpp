// Fits recover tau and n from synthetic Haff curves (docs/theory.md 7).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "analysis/fits.hpp"
#include "analysis/steady.hpp"
#include "analysis/theory.hpp"
#include "rng.hpp"

namespace an = gg::analysis;

namespace {
std::vector<double> log_times(double lo, double hi, int n) {
    std::vector<double> t(n);
    for (int k = 0; k < n; ++k) t[k] = lo * std::pow(hi / lo, k / double(n - 1));
    return t;
}
} // namespace

TEST(Fits, PowerLawExact) {
    const auto t = log_times(1, 1e4, 50);
    std::vector<double> e(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) e[k] = 3.0 * std::pow(t[k], -1.7);
    const auto f = an::fit_power_law(t, e, 0, 1e9);
    EXPECT_NEAR(f.exponent, 1.7, 1e-12);
    EXPECT_NEAR(f.prefactor, 3.0, 1e-10);
    EXPECT_EQ(f.points, 50u);
}

TEST(Fits, PaperWindowsOnPureHaff) {
    // docs/theory.md 7 table: LSQ on log-spaced points, window 0.1-10 tau gives n = 1.00,
    // 1-100 tau gives 1.75, 10-1000 tau gives 1.97.
    const double tau = 2.0;
    const auto t = log_times(1e-3, 1e4, 2000);
    std::vector<double> e(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) e[k] = gg::theory::haff_energy_ratio(t[k], tau);
    EXPECT_NEAR(an::fit_power_law(t, e, 0.1 * tau, 10 * tau).exponent, 1.00, 0.01);
    EXPECT_NEAR(an::fit_power_law(t, e, 1 * tau, 100 * tau).exponent, 1.75, 0.01);
    EXPECT_NEAR(an::fit_power_law(t, e, 10 * tau, 1000 * tau).exponent, 1.97, 0.01);
}

TEST(Fits, LocalExponentOfHaff) {
    const double tau = 0.5;
    const auto t = log_times(1e-3, 1e3, 4000);
    std::vector<double> e(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) e[k] = gg::theory::haff_energy_ratio(t[k], tau);
    const auto n = an::local_exponent(t, e);
    for (std::size_t k = 1; k + 1 < t.size(); k += 97) EXPECT_NEAR(n[k], 2 * t[k] / (t[k] + tau), 2e-4);
}

TEST(Fits, HaffTauFromNoisyCurve) {
    // 1 % multiplicative noise on 300 log-spaced points over 1e-2..1e2 tau: the fitted tau
    // has a standard error well below 0.5 %; we allow 1 %.
    const double tau = 3.7;
    const auto t = log_times(1e-2 * tau, 1e2 * tau, 300);
    gg::Rng rng(11);
    std::vector<double> r(t.size());
    for (std::size_t k = 0; k < t.size(); ++k)
        r[k] = gg::theory::haff_energy_ratio(t[k], tau) * std::exp(0.01 * rng.normal());
    const auto f = an::fit_haff(t, r, 1e9);
    ASSERT_TRUE(f.ok());
    EXPECT_NEAR(f.tau / tau, 1.0, 0.01);
    EXPECT_NEAR(f.rms_log_residual, 0.01, 0.002);
}

#include "sample_schedule.hpp"

TEST(SampleSchedule, StrictlyIncreasingEvenForVeryShortRuns) {
    // A first sample beyond the horizon must not collapse the spacing (that hung a run).
    for (double first : {1e-6, 0.5, 1.0, 5.0}) {
        const gg::SampleSchedule s(true, first, 1.0, 50);
        double last = -1;
        for (std::size_t k = 0; k < 60; ++k) {
            EXPECT_GT(s.time(k), last) << "first " << first << " k " << k;
            last = s.time(k);
        }
        EXPECT_DOUBLE_EQ(s.time(49), 1.0);
    }
}

// ---- steady-state averages (analysis/steady.hpp) ----
TEST(Steady, BlockAveragingRecoversTheErrorOfCorrelatedSamples) {
    // AR(1) samples x_k = rho x_{k-1} + sqrt(1 - rho^2) g_k (unit variance, correlation rho^k): the
    // standard error of the mean of n of them is sqrt((1 + rho)/(1 - rho) / n) for n >> 1/(1 - rho).
    // Over 200 independent series the blocked error must match the spread of the means to within
    // the scatter of a standard deviation estimated from 200 values (5 %) plus the blocking's own
    // bias for blocks of n/64 = 16 correlation times (< 10 %): 15 %; the naive error is 4.4x too small.
    const double rho = 0.9;
    const int n = 8192, runs = 200;
    gg::Rng rng(11);
    std::vector<double> t(n);
    for (int k = 0; k < n; ++k) t[k] = k;
    double sum_err = 0, sum_m = 0, sum_m2 = 0;
    for (int r = 0; r < runs; ++r) {
        std::vector<double> x(n);
        double v = rng.normal();
        for (int k = 0; k < n; ++k) {
            v = rho * v + std::sqrt(1 - rho * rho) * rng.normal();
            x[k] = v;
        }
        const auto m = gg::analysis::steady_mean(t, x, 0.0);
        ASSERT_EQ(m.samples, static_cast<std::size_t>(n));
        sum_err += m.error;
        sum_m += m.mean;
        sum_m2 += m.mean * m.mean;
    }
    const double spread = std::sqrt(sum_m2 / runs - (sum_m / runs) * (sum_m / runs));
    const double exact = std::sqrt((1 + rho) / (1 - rho) / n);
    EXPECT_NEAR(spread, exact, 0.15 * exact);
    EXPECT_NEAR(sum_err / runs, exact, 0.15 * exact);
}

TEST(Steady, MserFindsTheEndOfATransient) {
    // A decaying transient 5 exp(-k/50) on unit noise, 2000 samples: after MSER-5's cut the
    // transient's bias on the remaining mean must be below the mean's standard error
    // (1/sqrt(n - d)), without throwing away most of the run; measured with numpy over five seeds:
    // cuts at 105-130, bias 0.45-0.73 of the standard error.
    gg::Rng rng(3);
    std::vector<double> y(2000);
    for (std::size_t k = 0; k < y.size(); ++k) y[k] = 5 * std::exp(-static_cast<double>(k) / 50) + rng.normal();
    const auto d = gg::analysis::mser_start(y);
    double bias = 0;
    for (std::size_t k = d; k < y.size(); ++k) bias += 5 * std::exp(-static_cast<double>(k) / 50);
    bias /= static_cast<double>(y.size() - d);
    std::printf("MSER-5 cut at %zu: bias %.4f, standard error %.4f\n", d, bias, 1 / std::sqrt(double(y.size() - d)));
    EXPECT_LT(bias, 1 / std::sqrt(static_cast<double>(y.size() - d)));
    EXPECT_LT(d, 500u);
    // No transient: no cut to speak of.
    for (auto& v : y) v = rng.normal();
    EXPECT_LT(gg::analysis::mser_start(y), 200u);
}
