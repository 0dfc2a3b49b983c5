// Theory helpers against the tables of PHYSICS.md (re-derived numbers, 3-4 digits).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analysis/theory.hpp"

namespace th = gg::theory;

TEST(Theory, CarnahanStarlingAndEnskog) {
    // PHYSICS.md 2.2.
    EXPECT_NEAR(th::chi_cs(0.05), 1.13719, 1e-5);
    EXPECT_NEAR(th::chi_cs(0.4), 3.70370, 1e-5);
    EXPECT_NEAR(th::z_cs(0.2), 2.40625, 1e-5);
    EXPECT_NEAR(th::z_cs(0.3), (1 + 0.3 + 0.09 - 0.027) / std::pow(0.7, 3), 1e-12);
    EXPECT_NEAR(th::enskog_rate(0.4, 1, 1, 1), 20.0601, 1e-3);
}

TEST(Theory, HaffTauTable) {
    // PHYSICS.md 1.6, units t0 = sigma sqrt(m/T0).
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
    // PHYSICS.md 6.1 (L_c / sigma); the table is rounded to 3 digits.
    EXPECT_NEAR(th::critical_box_size(0.05, 0.49), 30.5, 0.2);
    EXPECT_NEAR(th::critical_box_size(0.1, 0.85), 23.6, 0.2);
    EXPECT_NEAR(th::critical_box_size(0.4, 0.97), 20.0, 0.2);
    EXPECT_NEAR(th::critical_box_size(0.2, 0.49), 7.0, 0.1);
}

TEST(Theory, RoughAsymptoticRatio) {
    // PHYSICS.md 3.3 table (q = 2/5).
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
