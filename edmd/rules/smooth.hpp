#pragma once
// Smooth inelastic hard spheres with constant normal restitution e.
//   g_n' = -e g_n;  impulse on i: J = -(m/2)(1 + e)(g.n) n, on j: -J.
//   Energy loss per collision: (1 - e^2)(m/4)(g.n)^2 (reduced mass m/2).
//   Unequal masses: the same with the reduced mass m_i m_j/(m_i + m_j) (docs/theory.md 11.4).
// Parameter: e in (0, 1]. Reference: any kinetic-theory text; docs/theory.md 1.3.
#include "collision_rule.hpp"

namespace gg::edmd {

struct SmoothRule {
    static constexpr bool kRotation = false;
    static constexpr bool kTc = false;
    double restitution = 1.0;

    Outcome collide(Vec3& vi, Vec3& vj, Vec3*, Vec3*, const Vec3& n) const {
        return apply(vi, vj, n, restitution);
    }
    static Outcome apply(Vec3& vi, Vec3& vj, const Vec3& n, double e) {
        const double gn = dot(vi - vj, n);
        const Vec3 dv = n * (-0.5 * (1.0 + e) * gn);
        vi += dv;
        vj -= dv;
        return {0.25 * (1.0 - e * e) * gn * gn, -0.5 * (1.0 + e) * gn, -gn};
    }
    /// Unequal masses (mixtures): J = -mu_ij (1 + e)(g.n) n on i, dv_i = J/m_i, dv_j = -J/m_j; loss
    /// (1 - e^2)(mu_ij/2)(g.n)^2; virial per unit contact distance -mu_ij (1 + e)(g.n).
    /// (The pair's own restitution, m.restitution, replaces the rule's.)
    Outcome collide(Vec3& vi, Vec3& vj, Vec3*, Vec3*, const Vec3& n, const PairMasses& m) const {
        return apply(vi, vj, n, m.restitution, m);
    }
    static Outcome apply(Vec3& vi, Vec3& vj, const Vec3& n, double e, const PairMasses& m) {
        const double gn = dot(vi - vj, n);
        const double k = -(1.0 + e) * gn;
        vi += n * (k * m.frac_i);
        vj -= n * (k * m.frac_j);
        return {0.5 * m.reduced * (1.0 - e * e) * gn * gn, m.reduced * k, -gn};
    }
};

} // namespace gg::edmd
