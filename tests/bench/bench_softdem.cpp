// softdem speed: particle-steps per CPU second on the seed paper's scene (N = 1000, e = 0.85,
// mu = 0.1, dt = 4e-7 s) at solid fraction 0.05-0.4, and at N = 32000 and 256000 for phi = 0.2;
// frictional and frictionless (docs/benchmarks.md). Not a test: run build/tests/bench_softdem.
#include <benchmark/benchmark.h>

#include "cpu_time.hpp"

#include "initial_conditions.hpp"
#include "softdem/engine.hpp"
#include "softdem/engine_impl.hpp"
#include "test_support.hpp"

namespace {

using gg::test::cpu_seconds;

void run_case(benchmark::State& state, long n, double phi, double mu, double skin) {
    auto sc = gg::test::scene("[particles]\ncount = " + std::to_string(n) + "\n[box]\nsolid_fraction = " +
                              std::to_string(phi) + "\n[contact]\nrestitution = 0.85\nfriction = " +
                              std::to_string(mu) + "\n[softdem]\ndt = 4e-7\n[initial]\nmelt_sweeps = 20\n");
    const auto init = gg::make_initial_state(sc);
    // About 2e8 particle-steps per case (at least 200 steps).
    const auto steps = static_cast<std::uint64_t>(std::max(200.0, 2e8 / static_cast<double>(n)));
    double work = 0, cpu = 0;
    for (auto _ : state) {
        state.PauseTiming();
        gg::softdem::Options o;
        o.skin = skin; // 0: the scene's (adaptive)
        auto sim = gg::softdem::make_simulation(sc, init, o);
        sim->advance_steps(100);
        state.ResumeTiming();
        const double c0 = cpu_seconds();
        sim->advance_steps(steps);
        cpu += cpu_seconds() - c0;
        work += static_cast<double>(steps) * static_cast<double>(n);
        state.counters["contacts_per_particle"] = 2.0 * static_cast<double>(sim->stats().contacts) / n;
        state.counters["steps_per_rebuild"] =
            static_cast<double>(sim->stats().steps) / static_cast<double>(sim->stats().rebuilds);
        state.counters["final_skin"] = sim->stats().skin;
    }
    state.counters["particle_steps_per_cpu_s"] = work / cpu;
}

void BM_Softdem(benchmark::State& state) {
    run_case(state, state.range(0), static_cast<double>(state.range(1)) / 100.0,
             static_cast<double>(state.range(2)) / 100.0, 0.0);
}

/// The adaptive skin (skin% = 0) against fixed ones, mu = 0.1.
void BM_SoftdemSkin(benchmark::State& state) {
    run_case(state, state.range(0), static_cast<double>(state.range(1)) / 100.0, 0.1,
             static_cast<double>(state.range(2)) / 100.0);
}

void cases(benchmark::internal::Benchmark* b) {
    for (long phi : {5L, 10L, 20L, 40L})
        for (long mu : {10L, 0L}) b->Args({1000, phi, mu});
    for (long n : {32000L, 256000L})
        for (long mu : {10L, 0L}) b->Args({n, 20, mu});
}

} // namespace

/// The cost of rotation: a frictionless scene run by the frictionless loop and by the frictional
/// one (mu = 0, so the same trajectory; the latter carries spins, torques and spring history).
void BM_SoftdemLoopCost(benchmark::State& state) {
    const long n = state.range(0);
    const bool frictional = state.range(1) != 0;
    auto sc = gg::test::scene("[particles]\ncount = " + std::to_string(n) +
                              "\n[box]\nsolid_fraction = 0.2\n[contact]\nrestitution = 0.85\nfriction = 0\n"
                              "[softdem]\ndt = 4e-7\n[initial]\nmelt_sweeps = 20\n");
    auto init = gg::make_initial_state(sc);
    init.angular_velocity.assign(init.size(), gg::Vec3{});
    const gg::Units u = sc.units();
    const double k1 = sc.derived.loading_stiffness / u.stiffness(), e = sc.contact.restitution;
    gg::softdem::ContactModel model;
    model.normal = {k1, k1 / (e * e), 1.0 - e * e};
    model.tangential = {sc.derived.tangential_stiffness / u.stiffness(), 0.0};
    const double dt = 4e-7 / u.time(), skin = -gg::softdem::max_skin(sc);
    const auto steps = static_cast<std::uint64_t>(std::max(200.0, 2e8 / static_cast<double>(n)));
    double work = 0, cpu = 0;
    for (auto _ : state) {
        std::unique_ptr<gg::softdem::Simulation> sim;
        if (frictional)
            sim = std::make_unique<gg::softdem::Loop<true>>(sc, init, model, dt, skin, 0.05, 1.0, 1.0);
        else
            sim = std::make_unique<gg::softdem::Loop<false>>(sc, init, model, dt, skin, 0.05, 1.0, 1.0);
        sim->advance_steps(100);
        const double c0 = cpu_seconds();
        sim->advance_steps(steps);
        cpu += cpu_seconds() - c0;
        work += static_cast<double>(steps) * static_cast<double>(n);
        state.counters["contacts_per_particle"] = 2.0 * static_cast<double>(sim->stats().contacts) / n;
    }
    state.counters["particle_steps_per_cpu_s"] = work / cpu;
}

void skins(benchmark::internal::Benchmark* b) {
    for (long n : {1000L, 32000L})
        for (long skin : {0L, 2L, 5L, 10L, 20L}) b->Args({n, n == 1000 ? 40 : 20, skin});
}

BENCHMARK(BM_SoftdemLoopCost)->ArgsProduct({{1000, 32000}, {0, 1}})->ArgNames({"N", "frictional_loop"})->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SoftdemSkin)->Apply(skins)->ArgNames({"N", "phi%", "skin%"})->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Softdem)->Apply(cases)->ArgNames({"N", "phi%", "mu%"})->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
