// The loops of mixtures (sizes.hpp: each sphere's radius and mass; docs/theory.md 11.4), listed
// in the loop table of engine.cpp; their own translation unit, so that the loops of equal
// spheres compile as before.
#include <cmath>

#include "loop_rules.hpp"
#include "rules/viscoelastic_pairs.hpp"

namespace gg::edmd::loops {

std::unique_ptr<Simulation> smooth_mix(const Scene& s, ParticleState st, Options o) {
    return std::make_unique<Loop<SmoothRule, NoForcing, Mixture>>(s, std::move(st), smooth(s), o);
}
std::unique_ptr<Simulation> smooth_tc_mix(const Scene& s, ParticleState st, Options o) {
    return std::make_unique<Loop<TcModel<SmoothRule>, NoForcing, Mixture>>(s, std::move(st), tc(smooth(s)), o);
}
// Rough mixtures (theory.md 11.6): Walton's rule with each pair's e and mu (PairMasses::rough); the
// rule's beta0 is contact.tangential_restitution.
std::unique_ptr<Simulation> rough_mix(const Scene& s, ParticleState st, Options o) {
    return std::make_unique<Loop<RoughWaltonRule, NoForcing, Mixture>>(s, std::move(st), rough(s), o);
}
std::unique_ptr<Simulation> rough_tc_mix(const Scene& s, ParticleState st, Options o) {
    return std::make_unique<Loop<TcModel<RoughWaltonRule>, NoForcing, Mixture>>(s, std::move(st), tc(rough(s)), o);
}

// Smooth viscoelastic mixtures (theory.md 11.7): each pair of species' beta_ij, in units of
// velocity_std as in loops_viscoelastic.cpp.
namespace {
template <class Rule> ViscoelasticPairs<Rule> ve_pairs(const Scene& s, Rule r) {
    ViscoelasticPairs<Rule> v{r, {}, {}};
    for (double b : s.derived.pair_viscoelastic_beta) v.beta_reduced.push_back(b * std::pow(s.initial.velocity_std, 0.2));
    v.beta = v.beta_reduced;
    return v;
}
} // namespace
std::unique_ptr<Simulation> smooth_ve_mix(const Scene& s, ParticleState st, Options o) {
    return std::make_unique<Loop<ViscoelasticPairs<SmoothRule>, NoForcing, Mixture>>(s, std::move(st), ve_pairs(s, smooth(s)), o);
}
std::unique_ptr<Simulation> smooth_tc_ve_mix(const Scene& s, ParticleState st, Options o) {
    return std::make_unique<Loop<TcModel<ViscoelasticPairs<SmoothRule>>, NoForcing, Mixture>>(s, std::move(st),
                                                                                             tc(ve_pairs(s, smooth(s))), o);
}

} // namespace gg::edmd::loops
