#pragma once
// Cundall-Strack tangential spring with Coulomb sliding (Cundall & Strack, Geotechnique 29, 47
// (1979); docs/theory.md 5.3). Per-contact history: the spring elongation xi (a 3-vector).
//   xi is rotated into the current tangent plane (its length kept), then xi += g_t dt with g_t
//   the tangential velocity of the contact point; F_t = -k_t xi; if |F_t| > mu F_n the spring is
//   cut back to |xi| = mu F_n / k_t (sliding), and the energy removed from it is dissipated.
// Parameters: k_t > 0 (stiffness units), mu >= 0. With k_t = (2/7) K1 the tangential and normal
// oscillations have equal frequency for solid spheres.
#include <cmath>

#include "vec3.hpp"

namespace gg::softdem {

struct CundallStrack {
    double kt = 1.0;
    double mu = 0.0;

    struct Result {
        Vec3 force;        // on sphere i
        double dissipated; // energy removed by sliding this step
    };
    Result force(Vec3& xi, const Vec3& n, const Vec3& gt, double normal_force, double dt) const {
        const double len2 = norm2(xi);
        xi -= n * dot(xi, n);
        const double proj2 = norm2(xi);
        if (proj2 > 0.0) xi *= std::sqrt(len2 / proj2);
        const double before = 0.5 * kt * len2;
        const Vec3 f_old = xi * (-kt);
        xi += gt * dt;
        Vec3 f = xi * (-kt);
        const double cap = mu * normal_force;
        const double f2 = norm2(f);
        if (f2 > cap * cap) {
            const double scale = cap / std::sqrt(f2);
            f *= scale;
            xi *= scale;
        }
        const double lost = -0.5 * dot(f_old + f, gt) * dt - (0.5 * kt * norm2(xi) - before);
        return {f, lost};
    }
    double energy(const Vec3& xi) const { return 0.5 * kt * norm2(xi); }
};

} // namespace gg::softdem
