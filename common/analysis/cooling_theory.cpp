#include "analysis/cooling_theory.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "analysis/theory.hpp"
#include "particle_state.hpp"

namespace gg::analysis {


CoolingTheory cooling_theory(const Scene& s) {
    CoolingTheory c;
    c.nu = s.box.solid_fraction;
    c.sigma = s.particles.diameter;
    c.mass = s.particles.mass;
    c.count = static_cast<double>(s.particles.count);
    c.t_tr0 = s.derived.temperature0;
    const double w = s.initial.angular_velocity_std;
    c.t_rot0 = ParticleState::kInertia * c.mass * c.sigma * c.sigma * w * w; // T_rot = I w_std^2, I = m sigma^2/10
    c.ratio_initial = c.t_tr0 > 0 ? c.t_rot0 / c.t_tr0 : 0.0;
    c.rough = s.rough();
    if (!c.rough) {
        c.name = "smooth spheres: Haff's law, Enskog cooling rate (Maxwellian)";
        c.tau = c.tau_asymptotic = s.derived.haff_tau;
        c.ratio_asymptotic = c.ratio_initial; // spins never change
        c.critical_box_size = s.derived.critical_box_size;
        return c;
    }
    const double e = s.contact.restitution;
    c.walton = std::make_shared<const theory::WaltonCooling>(e, s.contact.friction, s.contact.tangential_restitution);
    const auto& walton = *c.walton;
    c.name = fmt::format("rough spheres: Walton-rule kinetic theory of T_tr and T_rot (mu = {}, beta0 = {}), "
                         "from T_rot/T_tr = {:.3g}",
                         s.contact.friction, s.contact.tangential_restitution, c.ratio_initial);
    c.tau = walton.haff_tau(c.nu, c.sigma, c.mass, c.t_tr0, c.ratio_initial);
    c.ratio_asymptotic = walton.asymptotic_ratio();
    c.tau_asymptotic = std::isfinite(c.ratio_asymptotic)
                           ? walton.haff_tau(c.nu, c.sigma, c.mass, c.t_tr0, c.ratio_asymptotic)
                           : walton.haff_tau(c.nu, c.sigma, c.mass, c.t_tr0, 999.0);
    // The largest translational cooling rate from the initial ratio on (the table's R grid).
    double a_max = walton.a(c.ratio_initial);
    for (double r = c.ratio_initial; r < 999.0; r = 1.1 * r + 0.01) a_max = std::max(a_max, walton.a(r));
    c.critical_box_size = theory::critical_box_size_for_rate(c.nu, e, a_max) * c.sigma;
    return c;
}

std::vector<std::pair<double, double>> CoolingTheory::energies(const std::vector<double>& times) const {
    std::vector<std::pair<double, double>> out;
    out.reserve(times.size());
    const double to_e = 1.5 * count; // E = (3/2) N T for each of translation and rotation
    if (!rough) {
        for (double t : times) {
            const double f = std::isfinite(tau) ? 1.0 + t / tau : 1.0;
            out.emplace_back(to_e * t_tr0 / (f * f), to_e * t_rot0);
        }
        return out;
    }
    for (const auto& [tt, tr] : walton->temperatures(nu, sigma, mass, t_tr0, t_rot0, times))
        out.emplace_back(to_e * tt, to_e * tr);
    return out;
}

} // namespace gg::analysis
