// Observers on hand-built states with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <map>

#include <fmt/format.h>

#include "analysis/fft.hpp"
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

TEST(Observers, VelocityTailsOfAMaxwellian) {
    // 2e5 Maxwellian speeds in 20 tallies (4 of them before tails_from, which must not count): f(c)
    // against pi^{-3/2} exp(-c^2) bin by bin, chi^2 per populated bin below 1.5 (its expectation is
    // ~1; the temperature each tally measures from its own 10^4 speeds shifts c by ~0.4 %, which
    // adds ~0.1), and integral 4 pi c^2 f dc = the fraction of speeds below the range, 1 - 5e-5.
    const std::size_t n = 10000;
    const auto sc = test::scene("[particles]\ncount = 10000\n[observers]\nvelocity_tails = true\ntail_range = 4\n"
                                "tail_bins = 40\nevery = 1000\ntails_from = 1\ntallies_per_sample = 20\n");
    auto obs = observers::make_velocity_tails(sc);
    ASSERT_TRUE(obs->tallies());
    Rng rng(11);
    std::vector<Vec3> r(n), v(n);
    MemorySink sink;
    const double tau = sc.units().time();
    for (int k = 0; k < 20; ++k) {
        for (auto& x : v) x = {3.0 + 2.0 * rng.normal(), 2.0 * rng.normal(), 2.0 * rng.normal()}; // drift u removed
        SampleContext c;
        c.position = r;
        c.velocity = v;
        c.box_side = 50;
        c.time = (0.81 + 0.05 * k) / tau; // tails_from = 1 s: tallies 0..3 are before it
        c.index = 1;
        if (k < 19) obs->tally(c);
        else {
            c.final_sample = true;
            obs->sample(c, sink);
        }
    }
    EXPECT_EQ(sink.scalars["tail_tallies"].back(), 16.0);
    const auto& f = sink.vectors["tail_distribution"];
    const auto& counts = sink.vectors["tail_counts"];
    const auto& edges = sink.fixeds["tail_edges"];
    ASSERT_EQ(f.size(), 40u);
    double chi2 = 0, integral = 0;
    int populated = 0;
    for (std::size_t b = 0; b < f.size(); ++b) {
        const double lo = edges[b], hi = edges[b + 1];
        integral += f[b] * 4 * M_PI / 3 * (hi * hi * hi - lo * lo * lo);
        // Expected counts: the Maxwellian speed distribution integrated over the bin.
        auto cdf = [](double c) { return std::erf(c) - 2 * c * std::exp(-c * c) / std::sqrt(M_PI); };
        const double expected = 16.0 * n * (cdf(hi) - cdf(lo));
        if (expected < 5) continue;
        chi2 += (counts[b] - expected) * (counts[b] - expected) / expected;
        ++populated;
    }
    EXPECT_GT(populated, 25);
    EXPECT_LT(chi2 / populated, 1.5) << chi2 << " over " << populated << " bins";
    std::printf("tails of a Maxwellian: chi2 = %.1f over %d bins\n", chi2, populated);
    EXPECT_NEAR(integral, 1.0 - 4.9e-5, 1e-3);
}

// ---- correlations: S(k), h(r), C_v(r) and their lengths (theory.md 6.4) ----

TEST(Fft3, MatchesTheDirectSum) {
    // Forward against the O(n^6) definition on 8^3 random values; inverse(forward(x)) = n^3 x.
    const std::size_t n = 8, n3 = n * n * n;
    Rng rng(21);
    std::vector<std::complex<double>> a(n3), b;
    for (auto& x : a) x = {rng.normal(), rng.normal()};
    b = a;
    Fft3(n).forward(b);
    double worst = 0;
    for (std::size_t k = 0; k < n3; k += 37) {
        std::complex<double> s{};
        const double kx = k % n, ky = (k / n) % n, kz = k / (n * n);
        for (std::size_t j = 0; j < n3; ++j) {
            const double ph = -2 * M_PI * (kx * (j % n) + ky * ((j / n) % n) + kz * (j / (n * n))) / n;
            s += a[j] * std::complex<double>(std::cos(ph), std::sin(ph));
        }
        worst = std::max(worst, std::abs(s - b[k]));
    }
    EXPECT_LT(worst, 1e-11);
    Fft3(n).inverse(b);
    for (std::size_t j = 0; j < n3; ++j) EXPECT_NEAR(std::abs(b[j] / double(n3) - a[j]), 0.0, 1e-13);
}

namespace {
MemorySink correlations_of(const std::vector<Vec3>& r, const std::vector<Vec3>& v, double L, int mesh) {
    const auto sc = test::scene(fmt::format("[particles]\ncount = {}\n[observers]\ncorrelations = true\n"
                                            "correlation_mesh = {}\n", r.size(), mesh));
    SampleContext c;
    c.position = r;
    c.velocity = v;
    c.box_side = L;
    MemorySink sink;
    observers::make_correlations(sc)->sample(c, sink);
    return sink;
}
} // namespace

TEST(Observers, CorrelationsOfASimpleCubicLattice) {
    // One sphere in the middle of every mesh cell: rho(x) = 1 everywhere, so S(k) = 0 at every
    // k below the first Bragg peak (the mesh holds none), and every mesh displacement holds
    // exactly M^3 pairs: h = M^3 / (N (N - 1) / M^3) - 1 = 1/(N - 1) at r > 0, -1 at r = 0.
    const int m = 16;
    const double L = 16.0;
    std::vector<Vec3> r, v;
    for (int z = 0; z < m; ++z)
        for (int y = 0; y < m; ++y)
            for (int x = 0; x < m; ++x) r.push_back({x + 0.5, y + 0.5, z + 0.5});
    v.assign(r.size(), Vec3{1, 0, 0});
    auto s = correlations_of(r, v, L, m);
    for (double x : s.vectors["structure_factor"]) EXPECT_LT(std::abs(x), 1e-20);
    const auto& h = s.vectors["density_correlation"];
    EXPECT_DOUBLE_EQ(h[0], -1.0);
    for (std::size_t j = 1; j < h.size(); ++j) EXPECT_NEAR(h[j], 1.0 / (r.size() - 1.0), 1e-12);
    // No two spheres share a cell (h(0) = -1): no clusters, a density length of 0.
    ASSERT_EQ(s.fixeds["correlation_r"].size(), std::size_t(m / 2 + 1));
    EXPECT_EQ(s.scalars["density_correlation_length"][0], 0.0);
    // Uniform flow: every pair has v_i . v_j = <v^2>, so C_v = 1 at every r > 0; there are no
    // same-cell pairs (C_v(0) = 0), and the velocity length is then 0 by definition.
    const auto& cv = s.vectors["velocity_correlation"];
    EXPECT_EQ(cv[0], 0.0);
    for (std::size_t j = 1; j < cv.size(); ++j) EXPECT_NEAR(cv[j], 1.0, 1e-12);
    EXPECT_EQ(s.scalars["velocity_correlation_length"][0], 0.0);
}

TEST(Observers, CorrelationsOfAnIdealGas) {
    // Uniform random positions and Maxwellian velocities: S(k) = 1 (each mode an exponential
    // variable of mean 1, a shell of m modes has standard error 1/sqrt(m)), h(r) = 0 and
    // C_v(r) = 0: a shell with P ordered pairs (each unordered pair counted twice) has standard
    // errors sqrt(2/P) and sqrt(2/(3P)). Every shell is held to 5 standard errors.
    const double L = 32.0;
    const int m = 16;
    Rng rng(5);
    std::vector<Vec3> r(40000), v(40000);
    for (auto& x : r) x = {rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, L)};
    for (auto& x : v) x = {rng.normal(), rng.normal(), rng.normal()};
    auto s = correlations_of(r, v, L, m);
    const auto& sk = s.vectors["structure_factor"];
    ASSERT_EQ(sk.size(), std::size_t(m / 2));
    // Modes per shell, counted as the observer does (|n| rounded; the modes come in +-k pairs
    // of equal |rho_k|^2, so the independent ones are half).
    std::vector<double> modes(m / 2 + 1, 0.0), cells(m / 2 + 1, 0.0);
    for (int z = 0; z < m; ++z)
        for (int y = 0; y < m; ++y)
            for (int x = 0; x < m; ++x) {
                auto f = [&](int i) { return i < m / 2 ? i : i - m; };
                const auto sh = std::lround(std::sqrt(double(f(x) * f(x) + f(y) * f(y) + f(z) * f(z))));
                if (sh > m / 2) continue;
                cells[sh] += 1;
                if (sh > 0) modes[sh] += 0.5;
            }
    for (int j = 1; j <= m / 2; ++j) EXPECT_NEAR(sk[j - 1], 1.0, 5.0 / std::sqrt(modes[j])) << j;
    const double ideal = 40000.0 * 39999.0 / (m * m * m);
    const auto& h = s.vectors["density_correlation"];
    const auto& cv = s.vectors["velocity_correlation"];
    for (int j = 0; j <= m / 2; ++j) {
        const double pairs = cells[j] * ideal;
        EXPECT_NEAR(h[j], 0.0, 5.0 * std::sqrt(2.0 / pairs)) << j;
        EXPECT_NEAR(cv[j], 0.0, 5.0 * std::sqrt(2.0 / (3.0 * pairs))) << j;
    }
}

TEST(Observers, StructureFactorOfAPlantedCluster) {
    // 8000 spheres uniform in a ball of radius R = 6 on a background simple cubic lattice of
    // spacing 2 (commensurate with the mesh, so it adds nothing below the Bragg peaks):
    // S(k) = [Nc + Nc (Nc - 1) F(kR)^2] / N with the ball's form factor
    // F(x) = 3 (sin x - x cos x)/x^3, times the NGP window sinc^2(k_a h/2) per axis. Error:
    // the one random ball, whose coherent sum fluctuates by
    // 2 sqrt(Nc (1 - F^2)/2)/(Nc F) = 1.5 % per mode at the third shell: tolerance 3 %.
    const double L = 64.0, R = 6.0;
    const int m = 64;
    Rng rng(8);
    std::vector<Vec3> r, v;
    while (r.size() < 8000) {
        const Vec3 d{rng.uniform(-R, R), rng.uniform(-R, R), rng.uniform(-R, R)};
        if (norm2(d) < R * R) r.push_back(Vec3{32, 32, 32} + d);
    }
    for (int z = 0; z < 32; ++z)
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) r.push_back({2.0 * x + 0.5, 2.0 * y + 0.5, 2.0 * z + 0.5});
    v.assign(r.size(), Vec3{});
    auto s = correlations_of(r, v, L, m);
    const auto& sk = s.vectors["structure_factor"];
    const double nc = 8000, n = static_cast<double>(r.size());
    // A shell holds the modes with |n| rounding to its number (shell 1 reaches |n| = sqrt 2),
    // so the expectation is averaged over those modes, each with its NGP window.
    auto sinc2 = [](double a) { return a == 0 ? 1.0 : std::pow(std::sin(a) / a, 2); };
    for (int j = 1; j <= 3; ++j) {
        double sum = 0, modes = 0;
        for (int a = -j - 1; a <= j + 1; ++a)
            for (int b = -j - 1; b <= j + 1; ++b)
                for (int c = -j - 1; c <= j + 1; ++c) {
                    const double nn = std::sqrt(double(a * a + b * b + c * c));
                    if (std::lround(nn) != j) continue;
                    const double k = 2 * M_PI / L, x = k * nn * R, F = 3 * (std::sin(x) - x * std::cos(x)) / (x * x * x);
                    const double w = sinc2(k * a / 2) * sinc2(k * b / 2) * sinc2(k * c / 2); // h = 1
                    sum += (nc + nc * (nc - 1) * F * F * w) / n;
                    modes += 1;
                }
        EXPECT_NEAR(sk[j - 1] / (sum / modes), 1.0, 0.03) << j;
    }
    // The first zero of F^2 at kR = 4.493 (shell 7.6): S there is far below its peak.
    EXPECT_LT(sk[7 - 1], 0.05 * sk[0]);
}

TEST(Observers, VelocityCorrelationOfAPlaneShearWave) {
    // v = A sin(2 pi z / L) x-hat with no thermal noise: C_v(r) is cos(k r_z) averaged over the
    // directions of r, sin(kr)/(kr), which falls to 1/2 at kr = 1.8955: xi_v = 0.30168 L. The
    // mesh's shells (width h = L/32) and same-cell averaging (C_v(0) = 1 - (kh)^2/12) bound the
    // error by about half a shell: tolerance h/2.
    const double L = 40.0;
    const int m = 32;
    Rng rng(12);
    std::vector<Vec3> r(60000), v(60000);
    for (std::size_t i = 0; i < r.size(); ++i) {
        r[i] = {rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, L)};
        v[i] = {0.3 * std::sin(2 * M_PI * r[i].z / L), 0, 0};
    }
    auto s = correlations_of(r, v, L, m);
    EXPECT_NEAR(s.scalars["velocity_correlation_length"][0], 0.30168 * L * s.fixeds["correlation_r"][1] / (L / m),
                0.5 * s.fixeds["correlation_r"][1]);
    EXPECT_NEAR(s.vectors["velocity_correlation"][0], 1.0, 0.01);
    // A density wave n(z) = n0 (1 + a cos(4 pi z / L)): h(r) = (a^2/2) sin(kr)/(kr) with its
    // first zero at kr = pi, r = L/4 (tolerance h/2 again).
    std::vector<Vec3> q;
    while (q.size() < 60000) {
        const double z = rng.uniform(0, L);
        if (rng.uniform(0, 2) < 1 + 0.8 * std::cos(4 * M_PI * z / L)) q.push_back({rng.uniform(0, L), rng.uniform(0, L), z});
    }
    auto d = correlations_of(q, std::vector<Vec3>(q.size()), L, m);
    EXPECT_NEAR(d.scalars["density_correlation_length"][0] / (d.fixeds["correlation_r"][1] / (L / m)), L / 4,
                0.5 * L / m);
}
