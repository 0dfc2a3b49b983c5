#pragma once
// Mindlin-type tangential spring for Hertz (viscoelastic) contacts, with Coulomb sliding
// (Mindlin, J. Appl. Mech. 16, 259 (1949); Mindlin & Deresiewicz, J. Appl. Mech. 20, 327 (1953);
// the incremental form with the unloading rule of Thornton, Cummins & Cleary, Powder Technol.
// 210, 189 (2011); docs/theory.md 9.4). The no-slip stiffness grows with the contact radius
// a = sqrt(R_eff xi_n): k_t = 8 G* a, which for equal spheres is k_t = kappa dF_el/dxi_n with
// kappa = 2 (1 - nu)/(2 - nu), i.e. k_t = stiffness * sqrt(xi_n), stiffness = kappa (3/2) rho.
//   Loading (k_t grows): dF_t = -k_t d(slip): the force is kept while the stiffness grows, so the
//     spring xi (F_t = -k_t xi) shrinks by k_old/k_new, and the step's slip adds k_mean/k_new of
//     itself (k_mean the step's mean stiffness; k_new alone made beta converge at first order).
//   Unloading (k_t falls): F_t is scaled down with k_t (xi kept): the contact area shrinks and
//     releases the tangential load it carried (Mindlin & Deresiewicz; Thornton et al.).
// Both rules lower the spring's energy (1/2) k_t |xi|^2 at fixed slip, so the model never creates
// energy (the total-displacement form F_t = -k_t(xi_n) s does, when k_t grows under a stretched
// spring: Thornton et al. 2011). That loss is booked as dissipated, with the sliding loss of the
// shared Coulomb step (cundall_strack.hpp), so E_kin + stored + dissipated is conserved up to
// the integration error. No tangential damping (the dissipative stress acts in the normal
// direction only, as in the viscoelastic theory of docs/theory.md 9.1).
// Per-contact history: xi and the stiffness of the last step (0 for a new contact).
// Parameters (reduced units): stiffness > 0, mu >= 0.
#include <cmath>

#include "models/cundall_strack.hpp"

namespace gg::softdem {

struct Mindlin {
    double stiffness = 1.0; // k_t / sqrt(overlap)
    double mu = 0.0;

    struct History {
        Vec3 xi{};
        double kt = 0.0; // k_t of the last step
    };
    using Result = SpringResult;
    Result force(History& h, const Vec3& n, const Vec3& gt, double normal_force, double overlap, double dt) const {
        const double kt = stiffness * std::sqrt(overlap), k_old = h.kt;
        const double len2 = rotate_into_plane(h.xi, n);
        const double before = 0.5 * k_old * len2;
        const Vec3 f_old = h.xi * (-k_old);
        Vec3 slip = gt * dt;
        if (kt > k_old) {
            // Loading: dF_t = -k_t d(slip), F_new = -k_old xi_old - k_mean slip = -k_new xi_new, with
            // k_mean the mean of c sqrt(xi_n) over the step for xi_n linear in time,
            // (2/3)(k_old^2 + k_old k_new + k_new^2)/(k_old + k_new): exact for the first step of
            // a contact (k from 0: (2/3) k_new), where the trapezoid's k_new/2 left a force error
            // of order dt^{3/2} that the incremental law carries through the contact.
            const double s = k_old / kt;
            h.xi *= s;
            slip *= (2.0 / 3.0) * (s * s + s + 1.0) / (s + 1.0);
            coulomb_spring_step(h.xi, len2 * s * s, slip, kt, mu * normal_force);
        } else {
            // Unloading: F_t = -k_t xi with xi carried by the slip.
            coulomb_spring_step(h.xi, len2, slip, kt, mu * normal_force);
        }
        h.kt = kt;
        const Vec3 f = h.xi * (-kt);
        // Dissipated: the force's work over the slip (trapezoid) less the spring's energy change;
        // it includes what the stiffness rules release (>= 0, the header).
        const double lost = -0.5 * dot(f_old + f, gt) * dt - (0.5 * kt * norm2(h.xi) - before);
        return {f, lost};
    }
    double energy(const History& h) const { return 0.5 * h.kt * norm2(h.xi); }
};

} // namespace gg::softdem
