#pragma once
#include <cmath>
// Walton-Braun linear hysteretic normal spring (Walton & Braun, J. Rheol. 30, 949 (1986);
// docs/theory.md 5.1). Overlap delta = sigma - r > 0; per-contact history: the maximum overlap.
//   loading (delta >= delta_max):        F = K1 delta,  delta_max := delta
//   unloading/reloading (delta < max):   F = K2 (delta - delta0),  delta0 = delta_max (1 - K1/K2)
//   F = 0 below the permanent overlap delta0; the history ends when the spheres separate.
// With K2 = K1/e^2 a binary collision has restitution e at any impact speed and lasts
// t_c = (pi/2)(1 + e) sqrt(m*/K1). Energy bookkeeping: the part (1 - e^2) K1 delta_max^2 / 2 of
// the loading work is never returned; it is booked as dissipated when delta_max grows, so
// E_kin + recoverable() + dissipated is conserved up to the integration error.
// Parameters: K1 > 0 (stiffness units), e in (0, 1].
#include <algorithm>

namespace gg::softdem {

struct WaltonBraun {
    static constexpr bool kRate = false; // the force depends on the overlap and its history only
    double k1 = 1.0;
    double k2 = 1.0;         // K1 / e^2
    double plastic = 0.0;    // 1 - K1/K2 = 1 - e^2

    struct Result {
        double force;        // magnitude, repulsive, >= 0
        double dissipated;   // energy newly lost this step
    };
    /// The approach speed that compresses an equal-sphere contact (m* = 1/2) to `overlap` on the
    /// loading branch: delta = v sqrt(m*/K1).
    double impact_speed(double overlap) const { return overlap * std::sqrt(2.0 * k1); }
    /// Updates the history (maximum overlap) and returns the normal force.
    Result force(double overlap, double& max_overlap) const {
        double lost = 0.0;
        if (overlap >= max_overlap) {
            lost = 0.5 * k1 * plastic * (overlap * overlap - max_overlap * max_overlap);
            max_overlap = overlap;
            return {k1 * overlap, lost};
        }
        return {std::max(0.0, k2 * (overlap - plastic * max_overlap)), lost};
    }
    /// Elastic energy the contact can still return.
    double recoverable(double overlap, double max_overlap) const {
        const double d = overlap - plastic * max_overlap;
        return d > 0.0 ? 0.5 * k2 * d * d : 0.0;
    }
};

} // namespace gg::softdem
