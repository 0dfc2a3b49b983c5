#pragma once
// Cundall-Strack tangential spring with Coulomb sliding (Cundall & Strack, Geotechnique 29, 47
// (1979); docs/theory.md 5.3). Per-contact history: the spring elongation xi (a 3-vector).
//   xi is rotated into the current tangent plane (its length kept), then xi += g_t dt with g_t
//   the tangential velocity of the contact point; F_t = -k_t xi; if |F_t| > mu F_n the spring is
//   held at |xi| = mu F_n / k_t (sliding), turned towards the slip by the midpoint rule, and the
//   energy removed from it is dissipated.
// Parameters: k_t > 0 (stiffness units), mu >= 0. With k_t = (2/7) K1 the tangential and normal
// oscillations have equal frequency for solid spheres.
// The spring step with its Coulomb cap (coulomb_spring_step) is shared with the Mindlin-type
// spring of viscoelastic contacts (mindlin.hpp), whose stiffness changes with the overlap.
#include <cmath>

#include "vec3.hpp"

namespace gg::softdem {

struct SpringResult {
    Vec3 force;        // on sphere i
    double dissipated; // energy removed by sliding this step
};

/// Rotates the spring into the tangent plane of normal n, keeping its length; returns |xi|^2.
inline double rotate_into_plane(Vec3& xi, const Vec3& n) {
    const double len2 = norm2(xi);
    xi -= n * dot(xi, n);
    const double proj2 = norm2(xi);
    if (proj2 > 0.0) xi *= std::sqrt(len2 / proj2);
    return len2;
}

/// One step of a tangential spring of stiffness kt (F_t = -kt xi) stretched by `slip` and capped
/// at |F_t| <= cap; `len2` = |xi|^2 on entry.
inline void coulomb_spring_step(Vec3& xi, double len2, const Vec3& slip, double kt, double cap) {
    Vec3 trial = xi + slip;
    if (kt * kt * norm2(trial) > cap * cap) {
        // Sliding: the spring is held at the cap, |xi| = mu F_n / k_t, and turns towards the
        // slip, d(xi^)/dt = g_perp / |xi|. Cutting the trial spring back along itself turns
        // it by g_perp dt / (|xi| + g_par dt), a first-order error whenever the slip is not
        // along the spring (three-dimensional sliding: spinning spheres). The midpoint of
        // that equation turns it by g_perp dt / (R_mid + g_par dt / 2), second order
        // (docs/theory.md 5.3, docs/decisions.md 32). A spring overshooting through zero
        // (a reversal within one step) is cut back along the trial.
        const double r1 = cap / kt;
        const double len = std::sqrt(len2);
        if (len > 0.0) {
            const Vec3 u = xi * (1.0 / len);
            const double g_par = dot(slip, u);
            const double along = 0.5 * (len + r1 + g_par);
            if (len + g_par > 0.0 && along > 0.0) trial = u * along + (slip - u * g_par);
        }
        const double t2 = norm2(trial);
        xi = t2 > 0.0 ? trial * (r1 / std::sqrt(t2)) : trial;
    } else {
        xi = trial;
    }
}

struct CundallStrack {
    double kt = 1.0;
    double mu = 0.0;

    struct History {
        Vec3 xi{};
    };
    using Result = SpringResult;
    /// `overlap` is unused (constant stiffness); the signature is the one the loop calls.
    Result force(History& h, const Vec3& n, const Vec3& gt, double normal_force, double /*overlap*/,
                 double dt) const {
        const double len2 = rotate_into_plane(h.xi, n);
        const double before = 0.5 * kt * len2;
        const Vec3 f_old = h.xi * (-kt);
        coulomb_spring_step(h.xi, len2, gt * dt, kt, mu * normal_force);
        Vec3 f = h.xi * (-kt);
        // Dissipated: the force's work over the slip (trapezoid) less the spring's energy change.
        const double lost = -0.5 * dot(f_old + f, gt) * dt - (0.5 * kt * norm2(h.xi) - before);
        return {f, lost};
    }
    double energy(const History& h) const { return 0.5 * kt * norm2(h.xi); }
};

} // namespace gg::softdem
