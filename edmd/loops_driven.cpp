// The loops of the white-noise thermostat (forcing.hpp: pair kicks), listed in the loop table of
// engine.cpp; their own translation unit, so that the free-cooling loops compile as before.
#include "loop_rules.hpp"
#include "rules/elastic_below.hpp"

namespace gg::edmd::loops {


std::unique_ptr<Simulation> smooth_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, smooth(s));
}
std::unique_ptr<Simulation> smooth_tc_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, tc(smooth(s)));
}
std::unique_ptr<Simulation> smooth_eb_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, guarded(s, smooth(s)));
}
std::unique_ptr<Simulation> smooth_tc_eb_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, guarded(s, tc(smooth(s))));
}

std::unique_ptr<Simulation> rough_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, rough(s));
}
std::unique_ptr<Simulation> rough_tc_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, tc(rough(s)));
}
std::unique_ptr<Simulation> rough_eb_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, guarded(s, rough(s)));
}
std::unique_ptr<Simulation> rough_tc_eb_wn(const Scene& s, ParticleState st, Options o) {
    return make_driven(s, std::move(st), o, guarded(s, tc(rough(s))));
}

} // namespace gg::edmd::loops
