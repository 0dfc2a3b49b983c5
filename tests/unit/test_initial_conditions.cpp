// Initial states: no overlap at any solid fraction up to 0.5, zero momentum, velocity_std.
#include <gtest/gtest.h>

#include <cmath>

#include "initial_conditions.hpp"
#include "rng.hpp"
#include "test_support.hpp"

class InitialState : public ::testing::TestWithParam<double> {};

TEST_P(InitialState, NoOverlapZeroMomentumRightSpread) {
    const double phi = GetParam();
    const auto s = gg::test::scene("[particles]\ncount = 2000\n[box]\nsolid_fraction = " + std::to_string(phi) +
                                   "\n[initial]\nexact_energy = false\nseed = 3\n");
    const auto st = gg::make_initial_state(s);
    ASSERT_EQ(st.size(), 2000u);
    EXPECT_GE(gg::minimum_pair_distance(st), 1.0);
    gg::Vec3 p{};
    double sum2 = 0;
    for (const auto& v : st.velocity) {
        p += v;
        sum2 += gg::norm2(v);
    }
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[k], 0.0, 1e-10);
    // Sample variance of 3N = 6000 unit Gaussians (mean removed): relative std error
    // sqrt(2/6000) = 1.8 %; 4 sigma = 7.3 %.
    EXPECT_NEAR(sum2 / 6000.0, 1.0, 0.073);
    for (const auto& r : st.position)
        for (int k = 0; k < 3; ++k) {
            EXPECT_GE(r[k], 0.0);
            EXPECT_LT(r[k], st.box_side);
        }
}
INSTANTIATE_TEST_SUITE_P(SolidFractions, InitialState, ::testing::Values(0.05, 0.2, 0.4, 0.5));

TEST(InitialStateExact, ExactEnergyAndDeterminism) {
    const auto s = gg::test::scene("[particles]\ncount = 100\n[contact]\nfriction = 0.2\n");
    const auto a = gg::make_initial_state(s), b = gg::make_initial_state(s);
    EXPECT_NEAR(a.translational_energy(), 1.5 * 100, 1e-10);
    EXPECT_EQ(a.position.size(), b.position.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a.position[i].x, b.position[i].x);
        EXPECT_EQ(a.velocity[i].z, b.velocity[i].z);
    }
    EXPECT_TRUE(a.has_rotation()); // friction > 0 needs angular velocities
}

TEST(Rng, KnownStreamAndNormalMoments) {
    gg::Rng a(42), b(42), c(43);
    EXPECT_EQ(a.next_u64(), b.next_u64());
    EXPECT_NE(a.next_u64(), c.next_u64());
    gg::Rng r(1);
    double m = 0, m2 = 0;
    const int n = 200000;
    for (int k = 0; k < n; ++k) {
        const double x = r.normal();
        m += x;
        m2 += x * x;
    }
    // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
    EXPECT_NEAR(m / n, 0.0, 0.01);
    EXPECT_NEAR(m2 / n, 1.0, 0.013);
}

TEST(InitialStateDense, CoarseLatticesFallBackToBcc) {
    // N = 1000 on the FCC lattice that holds it (7^3 cells, 1372 sites) puts sites 0.965 d apart at
    // solid fraction 0.6; the BCC lattice (8^3 cells, 1024 sites) spaces them 1.034 d apart.
    for (double phi : {0.6, 0.65}) {
        const auto s = gg::test::scene("[particles]\ncount = 1000\n[box]\nsolid_fraction = " + std::to_string(phi) +
                                       "\n[initial]\nmelt_sweeps = 10\n");
        const auto st = gg::make_initial_state(s);
        EXPECT_GE(gg::minimum_pair_distance(st), 1.0) << phi;
    }
}
