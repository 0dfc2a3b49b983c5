#include "analysis/cooling_theory.hpp"
#include "analysis/step_budget.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "analysis/theory.hpp"
#include "analysis/viscoelastic.hpp"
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
    c.restitution = s.contact.restitution;
    if (s.is_mixture() && s.is_viscoelastic()) { // smooth, free cooling (scene validation)
        std::vector<theory::MixtureSpecies> mix;
        const double volume = std::pow(s.derived.box_side, 3);
        for (const auto& sp : s.species) {
            mix.push_back({static_cast<double>(sp.count) / volume, sp.diameter, sp.mass});
            c.species_count.push_back(static_cast<double>(sp.count));
            c.species_t_tr0.push_back(c.t_tr0);
            c.species_t_rot0.push_back(0.0);
        }
        c.mixture = std::make_shared<const theory::MixtureCooling>(
            theory::MixtureCooling::viscoelastic(mix, s.derived.pair_viscoelastic_beta));
        c.name = "viscoelastic mixture: each species' T with each pair's e(g_n) of the viscoelastic contact averaged "
                 "over its impacts, Maxwellian, BMCSL contact values (theory.md 11.7)";
        c.tau = s.derived.haff_tau; // at the start
        c.tau_asymptotic = std::numeric_limits<double>::infinity(); // e -> 1
        c.ratio_asymptotic = c.ratio_initial;
        c.critical_box_size = s.derived.critical_box_size;
        c.rate_coefficient = s.derived.enskog_rate / std::sqrt(c.t_tr0);
        return c;
    }
    if (s.is_mixture() && c.rough) { // rough constant-e spheres, free cooling (scene validation)
        std::vector<theory::MixtureSpecies> mix;
        const double volume = std::pow(s.derived.box_side, 3);
        theory::MixtureCooling::Temperatures t0;
        double n_rot = 0.0;
        for (const auto& sp : s.species) {
            mix.push_back({static_cast<double>(sp.count) / volume, sp.diameter, sp.mass});
            c.species_count.push_back(static_cast<double>(sp.count));
            c.species_t_tr0.push_back(c.t_tr0);
            c.species_t_rot0.push_back(ParticleState::kInertia * sp.mass * sp.diameter * sp.diameter * w * w);
            n_rot += static_cast<double>(sp.count) * c.species_t_rot0.back();
        }
        c.mixture = std::make_shared<const theory::MixtureCooling>(mix, s.pair_restitution, s.pair_friction,
                                                                             s.contact.tangential_restitution);
        c.ratio_initial = n_rot / (c.count * c.t_tr0);
        const auto hcs = c.mixture->hcs(c.t_tr0);
        double tr = 0.0, rot = 0.0;
        for (std::size_t k = 0; k < mix.size(); ++k) {
            tr += c.species_count[k] * hcs.ratio.tr[k];
            rot += c.species_count[k] * hcs.ratio.rot[k];
        }
        c.ratio_asymptotic = rot / tr;
        c.name = fmt::format("rough mixture: Walton's rule per pair of species (beta0 = {}), Maxwellian translational "
                             "and rotational temperatures per species, BMCSL contact values (theory.md 11.6), from "
                             "T_rot/T_tr = {:.3g}",
                             s.contact.tangential_restitution, c.ratio_initial);
        // The Haff time of T_tr at the start, and in the HCS (derived.haff_tau, at the mixture's T0).
        const auto rates = c.mixture->rates({c.species_t_tr0, c.species_t_rot0});
        double loss = 0.0;
        for (std::size_t k = 0; k < mix.size(); ++k) loss -= c.species_count[k] * rates.tr[k];
        const double zeta0 = loss / (c.count * c.t_tr0);
        c.tau = zeta0 > 0.0 ? 2.0 / zeta0 : std::numeric_limits<double>::infinity();
        c.tau_asymptotic = s.derived.haff_tau;
        c.critical_box_size = s.derived.critical_box_size;
        c.rate_coefficient = s.derived.enskog_rate / std::sqrt(c.t_tr0);
        return c;
    }
    if (s.is_mixture()) { // smooth constant-e spheres, free cooling (scene validation)
        // Initial spins (fixed: smooth spheres keep them) with each species' inertia.
        double rot = 0.0;
        for (const auto& sp : s.species)
            rot += static_cast<double>(sp.count) * ParticleState::kInertia * sp.mass * sp.diameter * sp.diameter * w * w;
        c.t_rot0 = rot / c.count;
        c.ratio_initial = c.t_tr0 > 0 ? c.t_rot0 / c.t_tr0 : 0.0;
        c.name = s.species.size() == 2
                     ? "mixture of smooth spheres: Haff's law with the HCS cooling rate of Garzo & Dufty (Maxwellian, "
                       "BMCSL contact values, the HCS temperature ratio; theory.md 11.3)"
                     : "mixture of smooth spheres: Haff's law with the cooling rate of Garzo & Dufty at equal species "
                       "temperatures (Maxwellian, BMCSL contact values; theory.md 11.3)";
        c.tau = c.tau_asymptotic = s.derived.haff_tau;
        c.ratio_asymptotic = c.ratio_initial;
        c.critical_box_size = s.derived.critical_box_size;
        c.rate_coefficient = s.derived.enskog_rate / std::sqrt(c.t_tr0);
        return c;
    }
    if (!c.rough && !s.is_viscoelastic()) {
        c.tail_power = s.is_driven() ? 1.5 : 1.0;
        c.tail_coefficient = s.is_driven() ? theory::tail_coefficient_driven(c.restitution)
                                           : theory::tail_coefficient_cooling(c.restitution);
    }
    if (s.is_driven()) { // smooth constant-e spheres only (scene validation)
        c.driven = true;
        c.noise = s.derived.thermostat_noise;
        c.temperature_steady = s.derived.thermostat_temperature;
        const double ts = c.temperature_steady;
        c.pressure_steady = s.derived.number_density * ts * (1.0 + 2.0 * (1.0 + c.restitution) * c.nu * s.derived.chi);
        c.correlation_time = ts / (3.0 * c.mass * c.noise);
        if (s.is_viscoelastic()) { // theory.md 10.7: smooth only (scene validation), Maxwellian
            c.viscoelastic = true;
            c.beta = s.derived.viscoelastic_beta;
            c.a2_steady = std::numeric_limits<double>::quiet_NaN();
            c.collision_rate_steady = theory::enskog_rate(c.nu, c.sigma, c.mass, ts);
            // The collisional pressure carries (1 + e) per unit normal speed: e averaged with the
            // weight g_n of the colliding pairs' p(g_n) = (g/s^2) exp(-g^2/(2 s^2)), s^2 = 2T/m, i.e.
            // sqrt(y) exp(-y) dy in y = g^2/(2 s^2) (midpoint rule in u = sqrt(y), 2000 points on [0, 8]).
            const auto& e_of = ViscoelasticRestitution::get();
            const double kappa = c.beta * std::pow(2.0 * ts / c.mass, 0.1);
            double num = 0.0, den = 0.0;
            for (int i = 0; i < 2000; ++i) {
                const double u = (i + 0.5) * 8.0 / 2000, weight = u * u * std::exp(-u * u);
                num += e_of(kappa * std::pow(2.0 * u * u, 0.1)) * weight;
                den += weight;
            }
            c.pressure_steady = s.derived.number_density * ts * (1.0 + 2.0 * (1.0 + num / den) * c.nu * s.derived.chi);
            c.name = "smooth viscoelastic spheres driven by white noise: dT/dt = 2 m D - zeta(T) T, Enskog cooling rate "
                     "with e(g) averaged over a Maxwellian's collisions";
            const double zeta0 = c.viscoelastic_rate(c.t_tr0);
            c.tau = c.tau_asymptotic = 2.0 / zeta0;
            c.loss_initial = 3.0 * zeta0 / theory::enskog_rate(c.nu, c.sigma, c.mass, c.t_tr0);
            c.tau_viscoelastic = std::numeric_limits<double>::quiet_NaN();
            c.ratio_asymptotic = c.ratio_initial;
            c.critical_box_size = theory::critical_box_size_for_rate(c.nu, 1.0, c.loss_initial) * c.sigma;
            return c;
        }
        if (c.rough) { // theory.md 10.6: Walton's rule, Maxwellian, the heating on T_tr
            c.walton = std::make_shared<const theory::WaltonCooling>(c.restitution, s.contact.friction,
                                                                     s.contact.tangential_restitution);
            c.a2_steady = std::numeric_limits<double>::quiet_NaN();
            c.collision_rate_steady = theory::enskog_rate(c.nu, c.sigma, c.mass, ts);
            c.ratio_asymptotic = s.derived.thermostat_ratio;
            c.name = fmt::format("rough spheres driven by white noise on the translations: Walton-rule kinetic theory "
                                 "of T_tr and T_rot (mu = {}, beta0 = {}) with the heating 2 m D, Maxwellian",
                                 s.contact.friction, s.contact.tangential_restitution);
            c.tau = c.walton->haff_tau(c.nu, c.sigma, c.mass, c.t_tr0, c.ratio_initial);
            c.tau_asymptotic = c.walton->haff_tau(c.nu, c.sigma, c.mass, c.t_tr0, c.ratio_asymptotic);
            c.critical_box_size = theory::critical_box_size_for_rate(c.nu, c.restitution, c.walton->a(c.ratio_asymptotic)) *
                                  c.sigma;
            return c;
        }
        c.a2_steady = theory::sonine_a2_driven(c.restitution);
        c.collision_rate_steady = theory::enskog_rate(c.nu, c.sigma, c.mass, ts) * (1.0 - c.a2_steady / 16.0);
        c.name = "smooth spheres driven by white noise: dT/dt = 2 m D - zeta(T) T, Enskog cooling rate with the driven "
                 "Sonine a2 (van Noije & Ernst 1998)";
        c.tau = c.tau_asymptotic = s.derived.haff_tau;
        c.ratio_asymptotic = c.ratio_initial;
        c.critical_box_size = s.derived.critical_box_size;
        return c;
    }
    if (s.is_viscoelastic()) {
        c.viscoelastic = true;
        c.beta = s.derived.viscoelastic_beta;
        if (c.rough) {
            const double mu = s.contact.friction, beta0 = s.contact.tangential_restitution;
            c.walton_viscoelastic =
                std::make_shared<const theory::ViscoelasticWaltonCooling>(c.beta, c.mass, c.t_tr0, mu, beta0);
            c.walton = std::make_shared<const theory::WaltonCooling>(1.0, mu, beta0); // e -> 1 at late times
            const auto& ve = *c.walton_viscoelastic;
            c.name = fmt::format("rough viscoelastic spheres: Walton-rule kinetic theory of T_tr and T_rot with each "
                                 "impact's e(g_n) (mu = {}, beta0 = {}), from T_rot/T_tr = {:.3g}; late times: the "
                                 "e = 1 Walton-rule theory",
                                 mu, beta0, c.ratio_initial);
            c.tau = ve.haff_tau(c.nu, c.sigma, c.t_tr0, c.ratio_initial);
            c.loss_initial = ve.a(c.ratio_initial, c.t_tr0);
            c.tau_viscoelastic = std::numeric_limits<double>::quiet_NaN();
            c.ratio_asymptotic = c.walton->asymptotic_ratio();
            // An infinite ratio (rotation freezes) is the R -> infinity limit of the theory's tables.
            c.tau_asymptotic = c.walton->haff_tau(c.nu, c.sigma, c.mass, c.t_tr0, c.ratio_asymptotic);
            double a_max = std::max(c.loss_initial, ve.a(std::numeric_limits<double>::infinity(), c.t_tr0));
            for (double r = c.ratio_initial; r < 1e12; r = 1.1 * r + 0.01) a_max = std::max(a_max, ve.a(r, c.t_tr0));
            c.critical_box_size = theory::critical_box_size_for_rate(c.nu, 1.0, a_max) * c.sigma;
            return c;
        }
        c.name = "smooth viscoelastic spheres: Enskog cooling rate with e(g) averaged over a Maxwellian's collisions";
        const double zeta0 = c.viscoelastic_rate(c.t_tr0);
        c.tau = 2.0 / zeta0; // the Haff time of the initial rate
        c.loss_initial = 3.0 * zeta0 / theory::enskog_rate(c.nu, c.sigma, c.mass, c.t_tr0);
        c.tau_asymptotic = std::numeric_limits<double>::infinity();
        c.ratio_asymptotic = c.ratio_initial;
        // First order in q: 1 - e^2 = 2 c1 q, averaged: 2 c1 beta Gamma(21/10) (4 T/m)^{1/10}.
        const double loss1 = 2.0 * ViscoelasticRestitution::kC1 * c.beta * std::tgamma(2.1) *
                             std::pow(4.0 * c.t_tr0 / c.mass, 0.1);
        c.tau_viscoelastic = 5.0 / (3.0 * zeta0 * loss1 / c.loss_initial);
        c.critical_box_size = theory::critical_box_size_for_rate(c.nu, 1.0, c.loss_initial) * c.sigma;
        return c;
    }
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
    // An infinite ratio (rotation freezes while translation cools on) is the R -> infinity limit.
    c.tau_asymptotic = walton.haff_tau(c.nu, c.sigma, c.mass, c.t_tr0, c.ratio_asymptotic);
    // The largest translational cooling rate from the initial ratio on, R -> infinity included.
    double a_max = std::max(walton.a(c.ratio_initial), walton.a(std::numeric_limits<double>::infinity()));
    for (double r = c.ratio_initial; r < 1e12; r = 1.1 * r + 0.01) a_max = std::max(a_max, walton.a(r));
    c.critical_box_size = theory::critical_box_size_for_rate(c.nu, e, a_max) * c.sigma;
    return c;
}


double CoolingTheory::collision_rate(double temperature) const {
    if (rate_coefficient > 0.0) return rate_coefficient * std::sqrt(temperature);
    return theory::enskog_rate(nu, sigma, mass, temperature);
}

double CoolingTheory::viscoelastic_rate(double temperature) const {
    // zeta = (w_E / 3) <1 - e^2>, w_E the Enskog collision rate at T.
    const double kappa = beta * std::pow(2.0 * temperature / mass, 0.1);
    return theory::enskog_rate(nu, sigma, mass, temperature) * viscoelastic_collision_loss(kappa) / 3.0;
}

std::vector<std::pair<double, double>> CoolingTheory::energies(const std::vector<double>& times) const {
    std::vector<std::pair<double, double>> out;
    out.reserve(times.size());
    const double to_e = 1.5 * count; // E = (3/2) N T for each of translation and rotation
    if (mixture) { // each species' T_tr and T_rot (theory.md 11.6), summed
        for (const auto& t : mixture->temperatures({species_t_tr0, species_t_rot0}, times)) {
            double tr = 0.0, rot = 0.0;
            for (std::size_t k = 0; k < t.tr.size(); ++k) {
                tr += 1.5 * species_count[k] * t.tr[k];
                rot += 1.5 * species_count[k] * t.rot[k];
            }
            out.emplace_back(tr, rot);
        }
        return out;
    }
    if (driven && viscoelastic) { // dT/dt = 2 m D - zeta(T) T by RK4, steps of 1 % of the fastest rate
        const double gain = 2.0 * mass * noise;
        auto f = [&](double T) { return gain - viscoelastic_rate(std::max(T, 1e-300)) * std::max(T, 0.0); };
        double t = 0.0, T = t_tr0;
        theory::StepBudget budget;
        for (double target : times) {
            while (t < target && budget.open()) {
                const double rate = std::max(1.5 * viscoelastic_rate(std::max(T, 1e-300)), gain / std::max(T, 1e-300));
                const double h = std::min(target - t, 0.01 / rate);
                if (!budget.allows(t, h)) { // not computed from here on (step_budget.hpp)
                    T = std::numeric_limits<double>::quiet_NaN();
                    break;
                }
                const double k1 = f(T), k2 = f(T + 0.5 * h * k1), k3 = f(T + 0.5 * h * k2), k4 = f(T + h * k3);
                T += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
                t += h;
            }
            out.emplace_back(to_e * T, to_e * t_rot0);
        }
        return out;
    }
    if (driven && rough) {
        for (const auto& [tt, tr] : walton->temperatures(nu, sigma, mass, t_tr0, t_rot0, times, 2.0 * mass * noise))
            out.emplace_back(to_e * tt, to_e * tr);
        return out;
    }
    if (driven) {
        const auto T = theory::driven_temperatures(nu, restitution, sigma, mass, noise, t_tr0, times);
        for (double x : T) out.emplace_back(to_e * x, to_e * t_rot0);
        return out;
    }
    if (viscoelastic) {
        if (rough) {
            for (const auto& [tt, tr] : walton_viscoelastic->temperatures(nu, sigma, t_tr0, t_rot0, times))
                out.emplace_back(to_e * tt, to_e * tr);
            return out;
        }
        // d ln T / dt = -zeta(T) by RK4 with steps of 1 % in T, along the (sorted) times.
        double t = 0.0, lt = std::log(t_tr0);
        auto f = [&](double l) { return -viscoelastic_rate(std::exp(l)); };
        theory::StepBudget budget;
        for (double target : times) {
            while (t < target && budget.open()) {
                const double h = std::min(target - t, 0.01 / viscoelastic_rate(std::exp(lt)));
                if (!budget.allows(t, h)) { // not computed from here on (step_budget.hpp)
                    lt = std::numeric_limits<double>::quiet_NaN();
                    break;
                }
                const double k1 = f(lt), k2 = f(lt + 0.5 * h * k1), k3 = f(lt + 0.5 * h * k2), k4 = f(lt + h * k3);
                lt += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
                t += h;
            }
            out.emplace_back(to_e * std::exp(lt), to_e * t_rot0);
        }
        return out;
    }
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

std::vector<double> CoolingTheory::species_ratio(const std::vector<double>& times) const {
    std::vector<double> out;
    if (!mixture || mixture->size() != 2) return out;
    for (const auto& t : mixture->temperatures({species_t_tr0, species_t_rot0}, times))
        out.push_back(t.tr[0] > 0.0 ? t.tr[1] / t.tr[0] : std::numeric_limits<double>::quiet_NaN());
    return out;
}

std::vector<double> CoolingTheory::collisions_per_particle(const std::vector<double>& times) const {
    std::vector<double> out;
    out.reserve(times.size());
    if (times.empty()) return out;
    // dC/dt = w_E(T_tr(t)) on 64 points per decade of t, each interval with w_E a power of t
    // through its ends (Haff's closed form is reproduced to 2e-5, tested), from 1e-6 of the first
    // Haff time, below which C grows linearly (w_E(T0) t).
    const double t_max = times.back();
    const double t_min = std::min(1e-6 * tau, t_max);
    std::vector<double> grid{0.0};
    if (t_max > 0.0)
        for (double t = t_min; t < t_max; t *= std::pow(10.0, 1.0 / 64)) grid.push_back(t);
    grid.push_back(std::max(t_max, 0.0));
    std::vector<double> all = grid;
    all.insert(all.end(), times.begin(), times.end());
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    const auto e = energies(all);
    const double to_t = 1.0 / (1.5 * count);
    double c = 0.0;
    std::size_t next = 0;
    double prev_rate = collision_rate(e[0].first * to_t);
    for (std::size_t k = 0; k < all.size() && next < times.size(); ++k) {
        const double rate = collision_rate(e[k].first * to_t);
        if (k == 1 || (k > 1 && all[k - 1] <= 0.0)) c += 0.5 * (rate + prev_rate) * (all[k] - all[k - 1]);
        else if (k > 1) {
            // The rate as a power of t across the interval, integrated exactly (exact for Haff's
            // early w_E ~ const and late w_E ~ 1/t).
            const double lr = std::log(all[k] / all[k - 1]), p1 = std::log(rate / prev_rate) / lr + 1.0;
            const double x = p1 * lr;
            c += prev_rate * all[k - 1] * (std::abs(x) > 1e-8 ? std::expm1(x) / p1 : lr);
        }
        prev_rate = rate;
        while (next < times.size() && times[next] <= all[k]) {
            out.push_back(c);
            ++next;
        }
    }
    while (out.size() < times.size()) out.push_back(c);
    return out;
}

} // namespace gg::analysis
