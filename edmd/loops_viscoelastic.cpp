// The loops of viscoelastic spheres (rules/viscoelastic.hpp), listed in the loop table of
// engine.cpp; their own translation unit, so that the constant-e loops compile as before.
#include <cmath>

#include "loop_rules.hpp"
#include "rules/elastic_below.hpp"
#include "rules/viscoelastic.hpp"

namespace gg::edmd::loops {

namespace {
template <class Rule> Viscoelastic<Rule> ve(const Scene& s, Rule r) {
    // q = beta g^{1/5} with g in m/s = beta (v0 g_reduced)^{1/5}.
    const double b = s.derived.viscoelastic_beta * std::pow(s.initial.velocity_std, 0.2);
    return {r, b, b};
}
} // namespace

std::unique_ptr<Simulation> smooth_ve(const Scene& s, ParticleState st, Options o) {
    return make(s, std::move(st), o, ve(s, smooth(s)));
}
std::unique_ptr<Simulation> smooth_tc_ve(const Scene& s, ParticleState st, Options o) {
    return make(s, std::move(st), o, tc(ve(s, smooth(s))));
}
std::unique_ptr<Simulation> rough_ve(const Scene& s, ParticleState st, Options o) {
    return make(s, std::move(st), o, ve(s, rough(s)));
}
std::unique_ptr<Simulation> rough_tc_ve(const Scene& s, ParticleState st, Options o) {
    return make(s, std::move(st), o, tc(ve(s, rough(s))));
}
std::unique_ptr<Simulation> smooth_ve_eb(const Scene& s, ParticleState st, Options o) {
    return make(s, std::move(st), o, guarded(s, ve(s, smooth(s))));
}
std::unique_ptr<Simulation> smooth_tc_ve_eb(const Scene& s, ParticleState st, Options o) {
    return make(s, std::move(st), o, guarded(s, tc(ve(s, smooth(s)))));
}
std::unique_ptr<Simulation> rough_ve_eb(const Scene& s, ParticleState st, Options o) {
    return make(s, std::move(st), o, guarded(s, ve(s, rough(s))));
}
std::unique_ptr<Simulation> rough_tc_ve_eb(const Scene& s, ParticleState st, Options o) {
    return make(s, std::move(st), o, guarded(s, tc(ve(s, rough(s)))));
}

// Driven by the white-noise thermostat (forcing.hpp), smooth spheres only (scene validation).
std::unique_ptr<Simulation> smooth_ve_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, ve(s, smooth(s)));
}
std::unique_ptr<Simulation> smooth_tc_ve_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, tc(ve(s, smooth(s))));
}
std::unique_ptr<Simulation> smooth_ve_eb_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, guarded(s, ve(s, smooth(s))));
}
std::unique_ptr<Simulation> smooth_tc_ve_eb_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, guarded(s, tc(ve(s, smooth(s)))));
}

} // namespace gg::edmd::loops
