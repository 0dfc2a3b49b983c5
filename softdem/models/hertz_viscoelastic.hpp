#pragma once
// Viscoelastic Hertz contact (Brilliantov, Spahn, Hertzsch & Poschel, PRE 53, 5382 (1996);
// docs/theory.md 9): overlap xi > 0, its rate xi' (approach positive),
//   F = rho xi^{3/2} + (3/2) A rho xi^{1/2} xi',   never attractive (F = max(0, ...)).
// A binary collision has the restitution e(q), q = A (rho/m_eff)^{2/5} v^{1/5}, that edmd's
// viscoelastic rule uses (analysis::ViscoelasticRestitution). No history. Energy bookkeeping:
// the stored energy is the elastic (2/5) rho xi^{5/2}; a step books as dissipated the damping
// power (3/2) A rho xi^{1/2} xi'^2 dt, or, while the force is cut at 0 (the surfaces have parted
// before xi returned to 0), the elastic power rho xi^{3/2} |xi'| dt that is not given back; so
// E_kin + recoverable() + dissipated is conserved up to the integration error.
// The rate is the one at the end of the step, predicted from the mid-step rate and the contact's
// force of the previous step (history): xi'(t + dt) ~ xi'(t + dt/2) - (F_prev/m_eff) dt/2. The
// mid-step rate alone lags by half a step and made e converge at first order in dt (1e-3 at
// 50 steps per contact for e = 0.6); with the prediction it converges at second order (tested).
// Parameters (reduced units): rho > 0, A >= 0, and 1/(2 m_eff) (1 for equal spheres, m_eff = 1/2).
#include <algorithm>
#include <cmath>

namespace gg::softdem {

struct HertzViscoelastic {
    static constexpr bool kRate = true; // the force depends on the overlap's rate
    double rho = 1.0;
    double a = 0.0;
    double half_inv_mass = 1.0; // 1/(2 m_eff): 1 for equal spheres (m_eff = 1/2), a mixture pair's own otherwise

    struct Result {
        double force;      // magnitude, repulsive, >= 0
        double dissipated; // energy lost over this step
    };
    /// `rate_mid`: d(overlap)/dt at mid-step; `previous`: this contact's force at the last step
    /// (0 for a new contact), updated here.
    Result force(double overlap, double rate_mid, double& previous, double dt) const {
        const double rate = rate_mid - previous * dt * half_inv_mass; // F/m_eff over dt/2
        const double root = std::sqrt(overlap);
        const double elastic = rho * overlap * root, damping = 1.5 * a * rho * root * rate;
        if (elastic + damping >= 0.0) {
            previous = elastic + damping;
            return {previous, damping * rate * dt};
        }
        previous = 0.0;
        return {0.0, -elastic * rate * dt};
    }
    /// The approach speed that compresses the contact to `overlap` elastically (damping only
    /// shortens it): m_eff v^2 / 2 = (2/5) rho xi^{5/2}.
    double impact_speed(double overlap) const {
        return std::sqrt(1.6 * rho * half_inv_mass * overlap * overlap * std::sqrt(overlap));
    }
    double recoverable(double overlap) const { return 0.4 * rho * overlap * overlap * std::sqrt(overlap); }
};

} // namespace gg::softdem
