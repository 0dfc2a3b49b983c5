// Observers on hand-built states with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "observers/observers.hpp"
#include "rng.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {

struct MemorySink : ObservableSink {
    std::map<std::string, std::vector<double>, std::less<>> scalars;
    std::map<std::string, std::vector<double>, std::less<>> vectors, fixeds;
    void scalar(std::string_view n, std::int64_t, double, double v, std::string_view) override {
        scalars[std::string(n)].push_back(v);
    }
    void vector(std::string_view n, std::int64_t, double, std::span<const double> v, std::string_view) override {
        vectors[std::string(n)].assign(v.begin(), v.end());
    }
    void fixed(std::string_view n, std::span<const double> v, std::string_view) override {
        fixeds[std::string(n)].assign(v.begin(), v.end());
    }
};

} // namespace

TEST(Observers, MaxwellianHasZeroA2) {
    const auto sc = test::scene("[particles]\ncount = 100000\n");
    Rng rng(3);
    std::vector<Vec3> v(100000), r(100000);
    for (auto& x : v) x = {rng.normal(), rng.normal(), rng.normal()};
    SampleContext c;
    c.velocity = v;
    c.position = r;
    c.box_side = 50;
    MemorySink sink;
    observers::make_energy(sc)->sample(c, sink);
    // Standard error of a2 for N samples of a 3D Maxwellian: sqrt(8/(3N))... ~ 0.005 at 1e5;
    // 4 sigma = 0.02.
    EXPECT_NEAR(sink.scalars["sonine_a2"][0], 0.0, 0.02);
    EXPECT_NEAR(sink.scalars["temperature_translational"][0] / sc.units().energy(), 1.0, 0.01);
}

TEST(Observers, PairCorrelationOfSimpleCubicLattice) {
    // Simple cubic lattice with spacing 1.55 in a box of 12.4: first shell of 6 neighbours at 1.55.
    const auto sc = test::scene("[particles]\ncount = 512\n[observers]\npair_range = 2.0\npair_bins = 20\n");
    std::vector<Vec3> r, v(512);
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) r.push_back({x * 1.55 + 0.1, y * 1.55 + 0.1, z * 1.55 + 0.1});
    SampleContext c;
    c.position = r;
    c.velocity = v;
    c.box_side = 12.4;
    MemorySink sink;
    observers::make_pair_correlation(sc)->sample(c, sink);
    const auto& g = sink.vectors["pair_distribution"];
    ASSERT_EQ(g.size(), 20u);
    // Bin [1.5, 1.6) holds all 6 neighbours: g = 6 / (n * shell volume).
    const double n = 512 / std::pow(12.4, 3), shell = 4.0 / 3.0 * M_PI * (std::pow(1.6, 3) - std::pow(1.5, 3));
    EXPECT_NEAR(g[15], 6.0 / (n * shell), 1e-9);
    for (int b = 0; b < 15; ++b) EXPECT_EQ(g[b], 0.0);
}

TEST(Observers, PairCorrelationOfLargeStatesFromReferenceSpheres) {
    // 100000 uniformly random points (an ideal gas: g(r) = 1). Above 2e4 spheres only every
    // k-th sphere counts its neighbours (here 20000 references). A bin of width 0.05 at r ~ 2.5
    // holds ~20000 * n * 4 pi r^2 dr = 20000 * 0.195 * 3.9 = 1.5e4 pairs: 0.8 % error; the mean
    // over bins 20..49 (r 1-2.5) has 0.3 %, tested to 1 %; every bin to 5 of its own standard
    // errors. (Normalising by all N instead of the references would give 0.2.)
    const auto sc = test::scene("[particles]\ncount = 100000\n[observers]\npair_range = 2.5\npair_bins = 50\n");
    const double L = 80.0;
    Rng rng(11);
    std::vector<Vec3> r(100000), v(100000);
    for (auto& x : r) x = {rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, L)};
    SampleContext c;
    c.position = r;
    c.velocity = v;
    c.box_side = L;
    MemorySink sink;
    observers::make_pair_correlation(sc)->sample(c, sink);
    const auto& g = sink.vectors["pair_distribution"];
    ASSERT_EQ(g.size(), 50u);
    const double n = 100000 / (L * L * L);
    double mean = 0;
    for (int b = 20; b < 50; ++b) {
        const double r0 = 0.05 * b, r1 = r0 + 0.05;
        const double expected = 20000 * n * 4.0 / 3.0 * M_PI * (r1 * r1 * r1 - r0 * r0 * r0);
        EXPECT_NEAR(g[b], 1.0, 5.0 / std::sqrt(expected)) << b;
        mean += g[b] / 30;
    }
    EXPECT_NEAR(mean, 1.0, 0.01);
}

TEST(Observers, PressureVirialOfTwoParticles) {
    // Two particles at rest and a virial of 3 over an interval of 2: p = (W/dt)/(3V).
    const auto sc = test::scene("[particles]\ncount = 2\n");
    std::vector<Vec3> r{{1, 1, 1}, {3, 1, 1}}, v(2);
    SampleContext c;
    c.position = r;
    c.velocity = v;
    c.box_side = 4;
    c.interval = 2;
    c.counters.virial = 3;
    MemorySink sink;
    observers::make_pressure(sc)->sample(c, sink);
    EXPECT_NEAR(sink.scalars["pressure"][0], 1.5 / (3 * 64) * sc.units().pressure(), 1e-12);
}

TEST(Observers, StructureOfUncorrelatedGas) {
    // Uniform random positions and velocities: S(k_min) ~ 1 and velocity modes ~ 1 (each an
    // average of 3 or 6 exponential variables with mean 1; 5 sigma bounds below).
    const auto sc = test::scene("[particles]\ncount = 20000\n");
    Rng rng(9);
    std::vector<Vec3> r(20000), v(20000);
    for (auto& x : r) x = {rng.uniform(0, 30), rng.uniform(0, 30), rng.uniform(0, 30)};
    for (auto& x : v) x = {rng.normal(), rng.normal(), rng.normal()};
    SampleContext c;
    c.position = r;
    c.velocity = v;
    c.box_side = 30;
    MemorySink sink;
    observers::make_structure(sc)->sample(c, sink);
    EXPECT_NEAR(sink.scalars["density_fluctuation"][0], 1.0, 0.1);
    EXPECT_LT(sink.scalars["structure_factor_kmin"][0], 4.0);
    EXPECT_LT(sink.scalars["transverse_velocity_mode"][0], 3.0);
}

TEST(Observers, VelocityDistributionIsNormalised) {
    const auto sc = test::scene("[particles]\ncount = 5000\n");
    Rng rng(4);
    std::vector<Vec3> r(5000), v(5000);
    for (auto& x : v) x = {rng.normal(), rng.normal(), rng.normal()};
    SampleContext c;
    c.position = r;
    c.velocity = v;
    c.box_side = 30;
    MemorySink sink;
    observers::make_velocity_distribution(sc)->sample(c, sink);
    const auto& f = sink.vectors["velocity_component_distribution"];
    const auto& edges = sink.fixeds["velocity_component_edges"];
    double integral = 0;
    for (std::size_t b = 0; b < f.size(); ++b) integral += f[b] * (edges[b + 1] - edges[b]);
    EXPECT_NEAR(integral, 1.0, 1e-3);
}
