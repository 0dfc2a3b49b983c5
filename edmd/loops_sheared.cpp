// The loops between Lees-Edwards boundaries (uniform shear flow, theory.md 12), listed in the loop
// table of engine.cpp; their own translation unit, so that the unsheared loops compile as before.
#include "loop_rules.hpp"

namespace gg::edmd::loops {

std::unique_ptr<Simulation> smooth_le(const Scene& s, ParticleState st, Options o) {
    return make_sheared(s, std::move(st), o, smooth(s));
}
std::unique_ptr<Simulation> smooth_tc_le(const Scene& s, ParticleState st, Options o) {
    return make_sheared(s, std::move(st), o, tc(smooth(s)));
}
std::unique_ptr<Simulation> rough_le(const Scene& s, ParticleState st, Options o) {
    return make_sheared(s, std::move(st), o, rough(s));
}
std::unique_ptr<Simulation> rough_tc_le(const Scene& s, ParticleState st, Options o) {
    return make_sheared(s, std::move(st), o, tc(rough(s)));
}

} // namespace gg::edmd::loops
