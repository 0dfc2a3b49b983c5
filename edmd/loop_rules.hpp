#pragma once
// The rules a scene asks for, built from it, and the loop made from a rule: shared by the loop
// table (engine.cpp) and the translation unit of the guarded loops (loops_elastic_below.cpp).
#include <memory>

#include "engine_impl.hpp"
#include "rules/rough_walton.hpp"
#include "rules/smooth.hpp"
#include "rules/elastic_below.hpp"
#include "rules/tc_model.hpp"

namespace gg::edmd::loops {

inline SmoothRule smooth(const Scene& s) { return {s.contact.restitution}; }
inline RoughWaltonRule rough(const Scene& s) {
    return {s.contact.restitution, s.contact.friction, s.contact.tangential_restitution};
}
template <class Rule> TcModel<Rule> tc(Rule r) { return {r}; }
/// The elastic-below-threshold guard around a rule, its threshold in units of velocity_std.
template <class Rule> ElasticBelow<Rule> guarded(const Scene& s, Rule r) {
    return {r, s.edmd.elastic_below / s.initial.velocity_std};
}
template <class Rule> std::unique_ptr<Simulation> make(const Scene& s, ParticleState st, Options o, Rule r) {
    return std::make_unique<Loop<Rule>>(s, std::move(st), r, o);
}
/// The thermostat's pair kicks in reduced units (sigma = m = v0 = 1, time d/v0): each sphere is
/// kicked at the scene's rate K, so a pair kick comes every 2/(N K); each kick component has variance
/// 2 D / K, so that every velocity component diffuses with D (forcing.hpp, docs/theory.md 10).
inline PairKicks pair_kicks(const Scene& s) {
    const Units u = s.units();
    const double v0 = s.initial.velocity_std;
    const double noise = s.derived.thermostat_noise * u.time() / (v0 * v0);
    const double rate = s.derived.thermostat_kick_rate * u.time();
    PairKicks k;
    k.interval = 2.0 / (static_cast<double>(s.particles.count) * rate);
    k.sigma = std::sqrt(2.0 * noise / rate);
    k.rng = Rng(s.initial.seed, 2); // streams 0 and 1 draw the initial state
    k.next = k.interval;
    k.start(static_cast<std::size_t>(s.particles.count));
    return k;
}
/// The loop of a rule driven by the pair kicks (instantiated in loops_driven.cpp and
/// loops_viscoelastic.cpp only).
template <class Rule> std::unique_ptr<Simulation> make_driven(const Scene& s, ParticleState st, Options o, Rule r) {
    return std::make_unique<Loop<Rule, PairKicks>>(s, std::move(st), r, o, pair_kicks(s));
}

// The four loops with the elastic-below-threshold guard, compiled in their own translation unit
// (loops_elastic_below.cpp) so that adding them leaves the inlining of the others as it was.
std::unique_ptr<Simulation> smooth_eb(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_eb(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_eb(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_tc_eb(const Scene&, ParticleState, Options);

// The loops of viscoelastic spheres (rules/viscoelastic.hpp), in loops_viscoelastic.cpp: the
// velocity-dependent restitution wraps the smooth or rough rule, under TC and the guard.
std::unique_ptr<Simulation> smooth_ve(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_ve(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_ve(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_tc_ve(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_ve_eb(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_ve_eb(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_ve_eb(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_tc_ve_eb(const Scene&, ParticleState, Options);

/// The loop of a rule between Lees-Edwards boundaries (instantiated in loops_sheared.cpp only).
template <class Rule> std::unique_ptr<Simulation> make_sheared(const Scene& s, ParticleState st, Options o, Rule r) {
    const LeesEdwards le{st.box_side, s.shear.rate * s.units().time()};
    return std::make_unique<Loop<Rule, NoForcing, EqualSpheres, LeesEdwards>>(s, std::move(st), r, o, NoForcing{}, le);
}
// The sheared loops (Lees-Edwards boundaries, theory.md 12), in loops_sheared.cpp: smooth and rough
// constant-e spheres, with or without TC.
std::unique_ptr<Simulation> smooth_le(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_le(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_le(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_tc_le(const Scene&, ParticleState, Options);

// The loops driven by the white-noise thermostat (forcing.hpp), in loops_driven.cpp: smooth and rough
// spheres with constant e, under TC and the guard; the kicks act on the translations only.
std::unique_ptr<Simulation> smooth_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_eb_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_eb_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_tc_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_eb_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_tc_eb_wn(const Scene&, ParticleState, Options);
// Smooth viscoelastic spheres driven by the thermostat (loops_viscoelastic.cpp).
std::unique_ptr<Simulation> smooth_ve_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_ve_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_ve_eb_wn(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_ve_eb_wn(const Scene&, ParticleState, Options);

// The loops of mixtures (sizes.hpp), in loops_mixture.cpp: smooth and rough (Walton) constant-e
// spheres of unequal size and mass, with or without TC.
std::unique_ptr<Simulation> smooth_mix(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_mix(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_mix(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> rough_tc_mix(const Scene&, ParticleState, Options);
// Smooth viscoelastic mixtures (each pair's e(g_n), rules/viscoelastic_pairs.hpp), with or without TC.
std::unique_ptr<Simulation> smooth_ve_mix(const Scene&, ParticleState, Options);
std::unique_ptr<Simulation> smooth_tc_ve_mix(const Scene&, ParticleState, Options);

} // namespace gg::edmd::loops
