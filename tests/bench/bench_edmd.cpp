// edmd speed: collisions per CPU second for elastic and e = 0.85 gases at solid fraction 0.05,
// 0.1, 0.2, 0.4 and N = 1372, 32000, 256000 (docs/benchmarks.md). Not a test: run
//   build/tests/bench_edmd [--benchmark_filter=...]
// Each case melts its initial state, runs 5 collisions per particle untimed, then times
// 10 collisions per particle (at least 1e6 collisions).
#include <benchmark/benchmark.h>

#include "cpu_time.hpp"

#include "edmd/engine.hpp"
#include "initial_conditions.hpp"
#include "test_support.hpp"

namespace {

using gg::test::cpu_seconds;

void BM_Edmd(benchmark::State& state) {
    const long n = state.range(0);
    const double phi = static_cast<double>(state.range(1)) / 100.0;
    const double e = static_cast<double>(state.range(2)) / 100.0;
    auto sc = gg::test::gas(n, phi, e, 0.0, 1);
    sc.initial.melt_sweeps = 20;
    const auto init = gg::make_initial_state(sc);
    const auto per_run = static_cast<std::uint64_t>(std::max(10.0 * n, 1e6));
    double collisions = 0, cpu = 0;
    for (auto _ : state) {
        state.PauseTiming();
        auto sim = gg::edmd::make_simulation(sc, init);
        sim->advance_collisions(static_cast<std::uint64_t>(5 * n));
        state.ResumeTiming();
        const double c0 = cpu_seconds();
        sim->advance_collisions(per_run);
        cpu += cpu_seconds() - c0;
        collisions += static_cast<double>(per_run);
        state.counters["events_per_collision"] =
            static_cast<double>(sim->stats().events) / static_cast<double>(sim->stats().collisions);
    }
    state.counters["collisions_per_cpu_s"] = collisions / cpu;
}

void cases(benchmark::internal::Benchmark* b) {
    for (long n : {1372L, 32000L, 256000L})
        for (long phi : {5L, 10L, 20L, 40L})
            for (long e : {100L, 85L}) b->Args({n, phi, e});
}

} // namespace

BENCHMARK(BM_Edmd)->Apply(cases)->ArgNames({"N", "phi%", "e%"})->Iterations(1)->Unit(benchmark::kMillisecond);

// What rotation costs: the smooth loop against the rough (Walton) loop with mu = 0, which
// computes the same trajectory (no tangential impulse) but carries and updates spins.
#include "edmd/engine_impl.hpp"
#include "edmd/rules/rough_walton.hpp"
#include "edmd/rules/smooth.hpp"

namespace {
void BM_RuleCost(benchmark::State& state) {
    const bool rough = state.range(0) != 0;
    auto sc = gg::test::gas(1372, 0.2, 0.85, 0.0, 1);
    sc.initial.melt_sweeps = 20;
    auto init = gg::make_initial_state(sc);
    init.angular_velocity.assign(init.size(), gg::Vec3{});
    gg::edmd::Options opt;
    double collisions = 0, cpu = 0;
    for (auto _ : state) {
        std::unique_ptr<gg::edmd::Simulation> sim;
        if (rough)
            sim = std::make_unique<gg::edmd::Loop<gg::edmd::RoughWaltonRule>>(sc, init, gg::edmd::RoughWaltonRule{0.85, 0.0, -1.0}, opt);
        else
            sim = std::make_unique<gg::edmd::Loop<gg::edmd::SmoothRule>>(sc, init, gg::edmd::SmoothRule{0.85}, opt);
        const double c0 = cpu_seconds();
        sim->advance_collisions(2000000);
        cpu += cpu_seconds() - c0;
        collisions += 2e6;
    }
    state.counters["collisions_per_cpu_s"] = collisions / cpu;
}
} // namespace
BENCHMARK(BM_RuleCost)->Arg(0)->Arg(1)->ArgNames({"rough_mu0"})->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
