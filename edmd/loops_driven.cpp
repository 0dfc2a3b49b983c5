// The loops of the white-noise thermostat (forcing.hpp: pair kicks), listed in the loop table of
// engine.cpp; their own translation unit, so that the free-cooling loops compile as before.
#include "loop_rules.hpp"
#include "rules/elastic_below.hpp"

namespace gg::edmd::loops {

namespace {
/// The thermostat's pair kicks in reduced units (sigma = m = v0 = 1, time d/v0): each sphere is
/// kicked at the scene's rate K, so a pair kick comes every 2/(N K); each kick component has variance
/// 2 D / K, so that every velocity component diffuses with D (forcing.hpp, docs/theory.md 10).
PairKicks kicks(const Scene& s) {
    const Units u = s.units();
    const double v0 = s.initial.velocity_std;
    const double noise = s.derived.thermostat_noise * u.time() / (v0 * v0);
    const double rate = s.derived.thermostat_kick_rate * u.time();
    PairKicks k;
    k.interval = 2.0 / (static_cast<double>(s.particles.count) * rate);
    k.sigma = std::sqrt(2.0 * noise / rate);
    k.rng = Rng(s.initial.seed, 2); // streams 0 and 1 draw the initial state
    k.next = k.interval;
    return k;
}
template <class Rule> std::unique_ptr<Simulation> driven(const Scene& s, ParticleState st, Options o, Rule r) {
    return std::make_unique<Loop<Rule, PairKicks>>(s, std::move(st), r, o, kicks(s));
}
} // namespace

std::unique_ptr<Simulation> smooth_wn(const Scene& s, ParticleState st, Options o) {
    return driven(s, std::move(st), o, smooth(s));
}
std::unique_ptr<Simulation> smooth_tc_wn(const Scene& s, ParticleState st, Options o) {
    return driven(s, std::move(st), o, tc(smooth(s)));
}
std::unique_ptr<Simulation> smooth_eb_wn(const Scene& s, ParticleState st, Options o) {
    return driven(s, std::move(st), o, guarded(s, smooth(s)));
}
std::unique_ptr<Simulation> smooth_tc_eb_wn(const Scene& s, ParticleState st, Options o) {
    return driven(s, std::move(st), o, guarded(s, tc(smooth(s))));
}

std::unique_ptr<Simulation> rough_wn(const Scene& s, ParticleState st, Options o) {
    return driven(s, std::move(st), o, rough(s));
}
std::unique_ptr<Simulation> rough_tc_wn(const Scene& s, ParticleState st, Options o) {
    return driven(s, std::move(st), o, tc(rough(s)));
}
std::unique_ptr<Simulation> rough_eb_wn(const Scene& s, ParticleState st, Options o) {
    return driven(s, std::move(st), o, guarded(s, rough(s)));
}
std::unique_ptr<Simulation> rough_tc_eb_wn(const Scene& s, ParticleState st, Options o) {
    return driven(s, std::move(st), o, guarded(s, tc(rough(s))));
}

} // namespace gg::edmd::loops
