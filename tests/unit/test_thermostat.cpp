// The white-noise thermostat (docs/theory.md 10): the kicks' statistics, momentum conservation,
// the energy books, and an elastic driven gas heating at the injected rate, in both engines.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "edmd/engine.hpp"
#include "edmd/forcing.hpp"
#include "initial_conditions.hpp"
#include "softdem/engine.hpp"
#include "softdem/forcing.hpp"
#include "test_support.hpp"

using namespace gg;

TEST(Thermostat, SoftdemKicksConserveMomentumAndInjectTheirVariance) {
    // One kick of N spheres at rest: the mean is removed, so the momentum stays 0 and the energy
    // given is (1/2) sum |d_i - mean|^2, whose expectation is (3/2)(N - 1) sigma^2 = 3 N D (every dt)
    // for sigma^2 = 2 D (every dt)/(1 - 1/N). Over 4000 kicks the mean gain has a relative
    // standard error of sqrt(2/(3 (N - 1) 4000)) = 0.2 %: 1 % is 5 of them.
    const int n = 50;
    softdem::WhiteNoise w;
    w.every = 1;
    w.sigma = 0.3;
    w.rng = Rng(5, 2);
    double gain = 0;
    for (int k = 0; k < 4000; ++k) {
        std::vector<Vec3> v(n);
        w.injected = 0;
        w.apply(v);
        Vec3 p{};
        double e = 0;
        for (const auto& x : v) {
            p += x;
            e += 0.5 * norm2(x);
        }
        ASSERT_LT(norm(p), 1e-13);
        ASSERT_NEAR(w.injected, e, 1e-12);
        gain += e;
    }
    const double expected = 1.5 * (n - 1) * w.sigma * w.sigma;
    EXPECT_NEAR(gain / 4000, expected, 0.01 * expected);
}

namespace {
// An elastic smooth gas driven with noise D (reduced D_r = D (d/v0)/v0^2): E_tr grows as
// 3 N D_r t on average. The kicks' random part, the sum of v.d over the kicks, has variance
// 6 N D_r <T> t for either engine's kicks (T = <v_x^2>, reduced), so the gain is tested to 4 of its
// standard deviations; the books (E - E0 = injected for elastic spheres) are exact up to rounding
// (edmd) or the integration error of the elastic contacts (softdem).
Scene elastic_driven(int n) {
    return test::scene(fmt::format("[particles]\ncount = {}\n[contact]\nfriction = 0\nrestitution = 1\n[thermostat]\n"
                                   "kind = \"white_noise\"\nnoise = 10\nkicks_per_collision = 2\n", n));
}
struct Heating {
    double gain, expected, sigma, momentum, balance;
};
template <class Advance, class Sim> Heating heating(const Scene& sc, Sim& sim, Advance advance, double t_end) {
    const ParticleState s0 = sim.state();
    const double e0 = s0.translational_energy();
    const double d = sc.derived.thermostat_noise * sc.units().time() / (sc.initial.velocity_std * sc.initial.velocity_std);
    double t_mean = 0;
    const int parts = 20;
    for (int k = 1; k <= parts; ++k) {
        advance(t_end * k / parts);
        t_mean += sim.state().translational_energy() / (1.5 * static_cast<double>(s0.size())) / parts;
    }
    const ParticleState s1 = sim.state();
    Vec3 p{};
    for (const auto& v : s1.velocity) p += v;
    const double nn = static_cast<double>(s0.size());
    return {s1.translational_energy() - e0, 3 * nn * d * t_end, std::sqrt(6 * nn * d * t_mean * t_end), norm(p),
            s1.translational_energy() - e0 - sim.injected_energy()};
}
} // namespace

TEST(Thermostat, EdmdElasticGasHeatsAtTheInjectedRate) {
    const Scene sc = elastic_driven(1000);
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    const auto h = heating(sc, *sim, [&](double t) { sim->advance_to(t); }, 300.0);
    std::printf("edmd: gain %.5g, expected %.5g +- %.3g; momentum %.3g; books %.3g\n", h.gain, h.expected, h.sigma,
                h.momentum, h.balance);
    EXPECT_NEAR(h.gain, h.expected, 4 * h.sigma);
    EXPECT_LT(h.momentum, 1e-9);
    EXPECT_LT(std::abs(h.balance), 1e-9 * h.gain);
    EXPECT_EQ(sim->stats().rescalings, 0u) << "a driven gas is never rescaled";
}

TEST(Thermostat, SoftdemElasticGasHeatsAtTheInjectedRate) {
    // Fewer spheres and a shorter run than edmd (time steps are dear): the test is weaker (4
    // sigma = 17 % of the gain), the books as strict as the elastic contacts allow (their
    // integration error at t_c/50 is ~1e-4 of the energy per contact; contact energy excluded,
    // bounded by the kinetic energy of the spheres in contact).
    const Scene sc = elastic_driven(300);
    auto sim = softdem::make_simulation(sc, make_initial_state(sc));
    const double dt = sim->time_step();
    const auto h = heating(sc, *sim, [&](double t) {
        sim->advance_steps(static_cast<std::uint64_t>(std::llround(t / dt)) - sim->stats().steps);
    }, 20.0);
    std::printf("softdem: gain %.5g, expected %.5g +- %.3g; momentum %.3g; books %.3g\n", h.gain, h.expected, h.sigma,
                h.momentum, h.balance);
    EXPECT_NEAR(h.gain, h.expected, 4 * h.sigma);
    EXPECT_LT(h.momentum, 1e-9);
    EXPECT_LT(std::abs(h.balance), 2e-3 * h.gain);
}
