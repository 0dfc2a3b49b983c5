#pragma once
// The TC model (Luding & McNamara, Granular Matter 1, 113 (1998); docs/theory.md 4.1): a collision
// is elastic (e = 1, and no tangential impulse, beta = -1, which also conserves energy) when
// either partner collided less than tc ago; otherwise the wrapped rule applies. This removes
// the infinite collision sequences of inelastic collapse. Parameter: tc >= 0 (a physical time;
// the engine converts it to its internal clock, including after velocity rescalings).
#include "collision_rule.hpp"
#include "rules/smooth.hpp"

namespace gg::edmd {

template <class Rule> struct TcModel {
    static constexpr bool kRotation = Rule::kRotation;
    static constexpr bool kTc = true;
    Rule rule;

    /// A wrapped rule with a physical velocity scale (viscoelastic.hpp) follows the rescalings.
    void rescale(double lambda)
        requires requires(Rule& r) { r.rescale(lambda); }
    {
        rule.rescale(lambda);
    }

    /// `recent`: one of the partners collided less than tc ago.
    Outcome collide(Vec3& vi, Vec3& vj, Vec3* wi, Vec3* wj, const Vec3& n, bool recent) const {
        if (recent) return SmoothRule::apply(vi, vj, n, 1.0);
        return rule.collide(vi, vj, wi, wj, n);
    }
    /// Mixtures (collision_rule.hpp): the same with unequal masses.
    Outcome collide(Vec3& vi, Vec3& vj, Vec3* wi, Vec3* wj, const Vec3& n, const PairMasses& m, bool recent) const {
        if (recent) return SmoothRule::apply(vi, vj, n, 1.0, m);
        return rule.collide(vi, vj, wi, wj, n, m);
    }
};

} // namespace gg::edmd
