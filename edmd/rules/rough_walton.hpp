#pragma once
// Rough inelastic spheres, Walton's rule with Coulomb friction (Walton 1993, Mech. Mater. 16,
// 239; docs/theory.md 3.1-3.2). Equal solid spheres, I = q m a^2, q = 2/5, a = sigma/2.
//   contact velocity g_c = g - a (w_i + w_j) x n,  g = v_i - v_j,  n from j to i;
//   g_n = (g_c.n) n, g_t = g_c - g_n;
//   beta = min(beta0, -1 + mu (1 + e)(1 + 1/q) |g_n|/|g_t|)  (sticking vs sliding);
//   J = -(m/2)(1 + e) g_n - (m/2) q/(1 + q) (1 + beta) g_t  (impulse on i, -J on j);
//   v_i += J/m, v_j -= J/m, and both w change by -(a/I) n x J.
// Result: g_n' = -e g_n, g_t' = -beta g_t; angular momentum about the contact point conserved.
// Parameters: e in (0, 1], mu >= 0, beta0 in [-1, 1].
#include <cmath>

#include "collision_rule.hpp"

namespace gg::edmd {

struct RoughWaltonRule {
    static constexpr bool kRotation = true;
    static constexpr bool kTc = false;
    double restitution = 1.0;
    double friction = 0.0;
    double beta0 = -1.0;

    static constexpr double kQ = kSolidSphereQ; // I / (m a^2)
    static constexpr double kRadius = 0.5;     // a in diameters
    static constexpr double kSpin = kRadius / (kQ * kRadius * kRadius); // a / I with m = 1

    /// Tangential restitution for a given |g_n|, |g_t| (Walton's sticking/sliding switch).
    double beta(double gn_abs, double gt_abs) const {
        if (gt_abs <= 0.0) return beta0;
        const double sliding = -1.0 + friction * (1.0 + restitution) * (1.0 + 1.0 / kQ) * gn_abs / gt_abs;
        return std::min(beta0, sliding);
    }

    Outcome collide(Vec3& vi, Vec3& vj, Vec3* wi, Vec3* wj, const Vec3& n) const {
        const double before = pair_energy(vi, vj, wi, wj);
        // The spin term (w x n) is normal to n, so g_n comes from the translation alone; taking it
        // from g_c would let round-off of fast spins (|w| >> |v| late in a cooling run) corrupt it.
        const Vec3 g = vi - vj;
        const double gn = dot(g, n);
        const Vec3 gt = (g - n * gn) - cross((*wi + *wj) * kRadius, n);
        const double b = beta(std::abs(gn), norm(gt));
        const Vec3 jt = gt * (-0.5 * kQ / (1.0 + kQ) * (1.0 + b));
        const Vec3 J = n * (-0.5 * (1.0 + restitution) * gn) + jt;
        vi += J;
        vj -= J;
        // Only the tangential impulse exerts a torque (n x J_n = 0, exactly, not to round-off).
        const Vec3 dw = cross(n, jt) * (-kSpin);
        *wi += dw;
        *wj += dw;
        return {before - pair_energy(vi, vj, wi, wj), -0.5 * (1.0 + restitution) * gn, -gn};
    }

    /// Unequal solid spheres (mixtures, docs/theory.md 11.6): the same rule with the pair's reduced
    /// mass mu_ij, radii a_i, a_j, restitution and friction. The contact velocity is
    /// g_c = g - (a_i w_i + a_j w_j) x n; with I_k = q m_k a_k^2 (q the same for all species) the
    /// tangential impulse that sets g_t' = -beta g_t is -mu_ij q/(1 + q)(1 + beta) g_t, so the
    /// sticking/sliding switch is the equal spheres' one with the pair's mu and e; the spins change
    /// by dw_k = -(a_k/I_k) n x J (the same sign for both: J on i, -J on j at the opposite side).
    /// The virial is per unit contact distance (collision_rule.hpp).
    Outcome collide(Vec3& vi, Vec3& vj, Vec3* wi, Vec3* wj, const Vec3& n, const PairMasses& m) const {
        auto energy = [&] {
            return 0.5 * (m.mass_i * norm2(vi) + m.mass_j * norm2(vj)) +
                   0.5 * kQ * (m.mass_i * m.radius_i * m.radius_i * norm2(*wi) + m.mass_j * m.radius_j * m.radius_j * norm2(*wj));
        };
        const double before = energy();
        const double e = m.restitution;
        const Vec3 g = vi - vj;
        const double gn = dot(g, n);
        const Vec3 gt = (g - n * gn) - cross(*wi * m.radius_i + *wj * m.radius_j, n);
        const double gt_abs = norm(gt);
        double b = beta0;
        if (gt_abs > 0.0) b = std::min(beta0, -1.0 + m.friction * (1.0 + e) * (1.0 + 1.0 / kQ) * std::abs(gn) / gt_abs);
        // The impulse per unit reduced mass, J/mu_ij: dv_i = frac_i J/mu, dv_j = -frac_j J/mu.
        const Vec3 pt = gt * (-kQ / (1.0 + kQ) * (1.0 + b));
        const Vec3 p = n * (-(1.0 + e) * gn) + pt;
        vi += p * m.frac_i;
        vj -= p * m.frac_j;
        const Vec3 nxp = cross(n, pt);
        *wi -= nxp * m.spin_i;
        *wj -= nxp * m.spin_j;
        return {before - energy(), -m.reduced * (1.0 + e) * gn, -gn};
    }
};

} // namespace gg::edmd
