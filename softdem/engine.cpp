#include "engine.hpp"
#include "impact.hpp"

#include <cmath>
#include <numbers>
#include <fmt/format.h>

#include "analysis/theory.hpp"
#include "analysis/viscoelastic.hpp"
#include "engine_impl.hpp"
#include "error.hpp"
#include "sheared.hpp"

namespace gg::softdem {

namespace {
using ViscoelasticModel = ContactModelOf<HertzViscoelastic, Mindlin>;

ViscoelasticModel viscoelastic_model_of(const Scene& s) {
    // Reduced units (sigma = m = v0 = 1, m_eff = 1/2): F = rho xi^{3/2} with
    // rho_reduced = rho sigma^{5/2} / (m v0^2), A_reduced = A v0 / sigma. The Mindlin spring:
    // k_t = kappa dF_el/dxi = kappa (3/2) rho xi^{1/2}, kappa = 2 (1 - nu)/(2 - nu) (mindlin.hpp).
    const Units u = s.units();
    const double rho = s.derived.viscoelastic_rho_over_mass * 0.5 * s.particles.mass;
    const double rho_reduced =
        rho * std::pow(s.particles.diameter, 2.5) / (s.particles.mass * s.initial.velocity_std * s.initial.velocity_std);
    const double nu = s.viscoelastic.poisson_ratio;
    ViscoelasticModel m;
    m.normal = {rho_reduced, s.derived.dissipation_time / u.time()};
    m.tangential = {2.0 * (1.0 - nu) / (2.0 - nu) * 1.5 * rho_reduced, s.contact.friction};
    return m;
}

// Viscoelastic mixtures (theory.md 11.7): each pair's Hertz contact in reduced units (sigma_0 = m_0
// = v0 = 1): rho_ij = (rho/m)_ij m_ij, A as for equal spheres, 1/(2 m_ij).
ViscoelasticMixture viscoelastic_mixture_of(const Scene& s) {
    const Units u = s.units();
    const SpeciesTable t = species_table(s);
    const double scale = std::pow(s.particles.diameter, 2.5) / (s.particles.mass * s.initial.velocity_std * s.initial.velocity_std);
    std::vector<HertzViscoelastic> models;
    for (std::size_t i = 0; i < t.size(); ++i)
        for (std::size_t j = i; j < t.size(); ++j) {
            const std::size_t p = t.pair_index(static_cast<int>(i), static_cast<int>(j));
            const double mr = t.mass[i] * t.mass[j] / (t.mass[i] + t.mass[j]); // reduced units
            const double rho = s.derived.pair_viscoelastic_rho_over_mass[p] * mr * s.particles.mass * scale;
            models.push_back({rho, s.derived.dissipation_time / u.time(), 0.5 / mr});
        }
    return ViscoelasticMixture(t, std::move(models));
}

// The shortest pair contact of a mixture (binary_collision), its index.
std::size_t shortest_pair(const Scene& s) {
    std::size_t p = 0;
    for (std::size_t q = 0; q < s.derived.pair_contact_duration.size(); ++q)
        if (s.derived.pair_contact_duration[q] < s.derived.pair_contact_duration[p]) p = q;
    return p;
}

// The thermostat's kicks in reduced units (sigma = m = v0 = 1): every M steps, M dt the scene's
// interval between a sphere's kicks (at least one step), each of variance 2 D M dt / (1 - 1/N) per
// component before the step's mean kick is removed (forcing.hpp, docs/theory.md 10).
WhiteNoise white_noise(const Scene& s, double dt) {
    const Units u = s.units();
    const double v0 = s.initial.velocity_std;
    const double noise = s.derived.thermostat_noise * u.time() / (v0 * v0);
    const double rate = s.derived.thermostat_kick_rate * u.time();
    WhiteNoise w;
    w.every = static_cast<std::uint64_t>(std::max(1.0, std::round(1.0 / (rate * dt))));
    const double n = static_cast<double>(s.particles.count);
    w.sigma = std::sqrt(2.0 * noise * static_cast<double>(w.every) * dt / (1.0 - 1.0 / n));
    w.rng = Rng(s.initial.seed, 2); // streams 0 and 1 draw the initial state
    return w;
}

// Mixtures (theory.md 11.5): each pair of species' Walton-Braun spring in reduced units.
Mixture mixture_of(const Scene& s) {
    std::vector<WaltonBraun> models;
    for (std::size_t p = 0; p < s.derived.pair_loading_stiffness.size(); ++p) {
        const double k1 = s.derived.pair_loading_stiffness[p] / s.units().stiffness(), e = s.pair_restitution[p];
        models.push_back({k1, k1 / (e * e), 1.0 - e * e});
    }
    // Rough mixtures: k_t = ratio K1 per pair (so each pair's tangential and normal oscillations keep
    // the ratio of equal spheres: the tangential mass of solid spheres is (2/7) m_ij for any pair).
    std::vector<CundallStrack> tangential;
    if (s.rough())
        for (std::size_t p = 0; p < models.size(); ++p)
            tangential.push_back({s.softdem.tangential_stiffness_ratio * models[p].k1, s.pair_friction[p]});
    return Mixture(species_table(s), std::move(models), std::move(tangential));
}

ContactModel model_of(const Scene& s) {
    const Units u = s.units();
    const double k1 = s.derived.loading_stiffness / u.stiffness();
    const double e = s.contact.restitution;
    ContactModel m;
    m.normal = {k1, k1 / (e * e), 1.0 - e * e};
    m.tangential = {s.derived.tangential_stiffness / u.stiffness(), s.contact.friction};
    return m;
}
} // namespace

double max_skin(const Scene& s) {
    const double reach = s.is_mixture() ? s.derived.max_diameter / s.particles.diameter : 1.0;
    return std::min(2.0, 0.99 * (0.5 * s.derived.box_side / s.particles.diameter - reach));
}

namespace {
void validate_box(const Scene& s) {
    const double side = s.derived.box_side / s.particles.diameter;
    if (s.is_mixture()) {
        const double reach = s.derived.max_diameter / s.particles.diameter;
        if (side <= 2.02 * reach)
            throw ConfigError(fmt::format(
                "softdem: the box side is {:.4g} reference diameters, not more than 2.02 of the largest diameters "
                "({:.4g}); softdem needs more (minimum-image contacts); use more particles or a lower solid fraction",
                side, reach));
        return;
    }
    if (side <= 2.02)
        throw ConfigError(fmt::format(
            "softdem: the box side is {:.4g} diameters (particles.count = {}, box.solid_fraction = {}); "
            "softdem needs more than 2.02 diameters (minimum-image contacts); use more particles or a lower "
            "solid fraction",
            side, s.particles.count, s.box.solid_fraction));
}

void finite_positive(std::string_view what, double v, std::string_view unit, std::string_view keys) {
    if (std::isnormal(v) && v > 0.0) return;
    throw ConfigError(fmt::format("softdem: the derived {} is {} {} (from {}); it must be a finite positive "
                                  "number: choose less extreme values",
                                  what, v, unit, keys));
}

// Checks of the step that hold for every normal model: a fast sphere (5 standard deviations of
// one velocity component) must not move deeper into a contact in one step than the overlap guard
// allows (such a step skips contacts unseen), and a binary collision must not gain energy on
// average (realised e above 1 by more than the 1 % that the energy guard of a run allows): no
// contact model allows it (docs/theory.md 5.4). Elastic spheres at a coarse step scatter around
// e = 1 and pass.
// A run must end within a step budget that any machine can spend (issue 34: a Young modulus of 1e300
// Pa derived steps of ~1e-120 s and ran for ever). The simulated time is a lower bound from the
// stop, so that only what cannot end is refused: the duration; for a collision count the steady
// collision rate (driven, sheared), Haff's law (smooth constant-e spheres), or else C mean free
// times at T0 (a cooling gas collides ever more slowly); for an energy ratio Haff's law (smooth).
constexpr double kMaxSteps = 1e12; // ~1e7 s of a 1000-sphere run at 10 us a step
void validate_step_count(const Scene& s) {
    const auto& d = s.derived;
    const double tau = d.haff_tau, loss = 1.0 - s.contact.restitution * s.contact.restitution;
    double t = s.run.duration, why_c = 0.0;
    const char* by = "run.duration";
    if (s.run.collisions_per_particle > 0) {
        by = "run.collisions_per_particle";
        why_c = s.run.collisions_per_particle;
        const double steady = s.is_sheared() ? d.shear_temperature : s.is_driven() ? d.thermostat_temperature : 0.0;
        const bool haff = !s.rough() && !s.is_viscoelastic() && !s.is_mixture() && std::isfinite(tau) && loss > 0;
        if (std::isfinite(steady) && steady > 0)
            t = why_c / theory::enskog_rate(s.box.solid_fraction, s.particles.diameter, s.particles.mass, steady);
        else if (haff)
            t = tau * std::expm1(std::min(why_c * loss / 6.0, 700.0));
        else
            t = why_c * d.mean_free_time;
    } else if (s.run.energy_ratio > 0) {
        if (!std::isfinite(tau) || s.rough() || s.is_viscoelastic() || s.is_mixture()) return; // no bound here
        by = "run.energy_ratio";
        t = tau * (1.0 / std::sqrt(s.run.energy_ratio) - 1.0);
    }
    const double steps = t / d.time_step;
    if (!(steps <= kMaxSteps))
        throw ConfigError(fmt::format(
            "softdem.dt = {:.4g} s ({}) would take ~{:.3g} steps to reach the stop ({} = {}, ~{:.3g} s of simulated "
            "time), more than any run can spend ({:.0e}); give softer springs, a larger step or a shorter run",
            d.time_step, s.softdem.dt ? "given" : "t_c/50 of the contact", steps, by,
            s.run.collisions_per_particle > 0 ? why_c : s.run.energy_ratio > 0 ? s.run.energy_ratio : s.run.duration,
            t, kMaxSteps));
}

void validate_step(const Scene& s) {
    validate_step_count(s);
    const auto& d = s.derived;
    const double jump = 5.0 * s.initial.velocity_std * d.time_step / s.particles.diameter;
    if (!(jump < s.softdem.max_overlap))
        throw ConfigError(fmt::format(
            "softdem.dt = {:.4g} s moves a sphere at 5 velocity_std {:.3g} diameters per step, more than "
            "softdem.max_overlap = {}: contacts would be jumped over; use a smaller dt (the contact duration "
            "t_c = {:.4g} s; t_c/50 = {:.4g} s) or stiffer contacts",
            d.time_step, jump, s.softdem.max_overlap, d.contact_duration, d.contact_duration / 50));
    const BinaryCollision c = binary_collision(s);
    if (!(c.mean_restitution <= 1.01 && c.worst_error < 1.0))
        throw ConfigError(fmt::format(
            "softdem.dt = {:.4g} s ({:.3g} steps per contact) makes a binary collision gain energy: realised "
            "restitution {:.4g} (worst error {:.3g}) against e = {:.4g}; use dt <= t_c/50 = {:.4g} s",
            d.time_step, c.steps_per_contact, c.mean_restitution, c.worst_error, binary_collision_target(s),
            d.contact_duration / 50));
    // An under-resolved contact: the run would not be the scene's material (issue 33: 1.96 steps per
    // contact realised e = 0.938 for 0.85 and cooled four times too slowly, with a warning only).
    const double bias = c.mean_restitution - binary_collision_target(s);
    // (5 steps exactly may compute as 4.999...: the bound allows for the rounding of t_c/dt.)
    if (!s.softdem.coarse_step && (c.steps_per_contact < kMinStepsPerContact * (1 - 1e-9) || std::abs(bias) > kMaxRestitutionBias))
        throw ConfigError(fmt::format(
            "softdem.dt = {:.4g} s resolves a contact (t_c = {:.4g} s) with {:.3g} steps and biases a binary "
            "collision's realised restitution by {:+.3g} (mean {:.4g} against e = {:.4g}, worst error {:.3g}); the "
            "run would not be this scene's material: at least {} steps per contact and a bias within {} are needed. "
            "Use dt <= t_c/50 = {:.4g} s (omit softdem.dt), or set softdem.coarse_step = true to run it anyway",
            d.time_step, d.contact_duration, c.steps_per_contact, bias, c.mean_restitution, binary_collision_target(s),
            c.worst_error, kMinStepsPerContact, kMaxRestitutionBias, d.contact_duration / 50));
}

// contact.model = "viscoelastic": the Hertz contact's own limits (docs/theory.md 9).
void validate_viscoelastic(const Scene& s) {
    const auto& d = s.derived;
    const char* from = "viscoelastic.young_modulus, viscoelastic.poisson_ratio, initial.velocity_std";
    finite_positive("time step dt", d.time_step, "s", s.softdem.dt ? "softdem.dt" : from);
    finite_positive("time step in units of d/v0", d.time_step / s.units().time(), "", from);
    // The fastest expected impact (6 velocity_std) must overlap by less than the guard:
    // xi_max = (5 m_eff v^2 / (4 rho))^{2/5} (elastic; damping only shortens it).
    const double v = 6.0 * s.initial.velocity_std;
    double xi = std::pow(1.25 * v * v / d.viscoelastic_rho_over_mass, 0.4) / s.particles.diameter;
    if (s.is_mixture()) { // each pair, in units of its contact distance sigma_ij
        xi = 0.0;
        std::size_t p = 0;
        for (std::size_t i = 0; i < s.species.size(); ++i)
            for (std::size_t j = i; j < s.species.size(); ++j, ++p)
                xi = std::max(xi, std::pow(1.25 * v * v / d.pair_viscoelastic_rho_over_mass[p], 0.4) /
                                      (0.5 * (s.species[i].diameter + s.species[j].diameter)));
    }
    if (!(xi < s.softdem.max_overlap))
        throw ConfigError(fmt::format(
            "softdem: viscoelastic spheres of viscoelastic.young_modulus = {:.4g} Pa overlap by {:.3g} diameters at an "
            "impact of 6 velocity_std, more than softdem.max_overlap = {}; give a stiffer material or a smaller "
            "initial.velocity_std", s.viscoelastic.young_modulus, xi, s.softdem.max_overlap));
    validate_step(s);
    validate_box(s);
}
} // namespace

void validate(const Scene& s) {
    if (s.is_viscoelastic()) {
        validate_viscoelastic(s);
        return;
    }
    // The derived contact quantities are checked as strictly as the keys: a step of 0 or NaN
    // (tiny mass, huge match velocity or modulus) used to loop for ever, a huge one to fling
    // spheres a million box lengths with "0 collisions, ok".
    const auto& d = s.derived;
    const std::string from = s.softdem.loading_stiffness ? "softdem.loading_stiffness"
                                                         : "softdem.young_modulus, softdem.poisson_ratio, "
                                                           "softdem.match_velocity, softdem.match";
    finite_positive("loading stiffness K1", d.loading_stiffness, "N/m", from);
    finite_positive("unloading stiffness K2 = K1/e^2", d.unloading_stiffness, "N/m", from);
    finite_positive("tangential stiffness k_t", d.tangential_stiffness, "N/m", "softdem.tangential_stiffness_ratio");
    finite_positive("contact duration t_c", d.contact_duration, "s", from);
    finite_positive("time step dt", d.time_step, "s", s.softdem.dt ? "softdem.dt" : from);
    const Units u = s.units();
    finite_positive("stiffness K1 in units of m v0^2/d^2", d.loading_stiffness / u.stiffness(), "", from);
    finite_positive("time step in units of d/v0", d.time_step / u.time(), "", "softdem.dt, particles.diameter, "
                    "initial.velocity_std");
    // Velocity Verlet on the loading spring is stable for dt < 2/omega_1, omega_1 = sqrt(K1/m*)
    // (docs/theory.md 5.4); past that the integration blows up whatever the physics. (The stiffer
    // unloading branch lasts a quarter of its period only, so it biases the restitution, which
    // the binary-collision check below measures, without growing without bound.)
    const double omega1 = std::sqrt(d.loading_stiffness / (0.5 * s.particles.mass));
    const double dt_stable = 2.0 / omega1;
    if (!(d.time_step < dt_stable))
        throw ConfigError(fmt::format(
            "softdem.dt = {:.4g} s is beyond the stability limit of velocity Verlet on the loading spring, "
            "2 sqrt(m*/K1) = {:.4g} s (contact duration t_c = {:.4g} s, {:.3g} steps per contact); use dt <= "
            "t_c/50 = {:.4g} s (omit softdem.dt)",
            d.time_step, dt_stable, d.contact_duration, d.contact_duration / d.time_step, d.contact_duration / 50));
    // A typical impact (normal speed 2 velocity_std; the Maxwellian mean is sqrt(pi) velocity_std)
    // must compress the loading spring by less than the overlap guard, delta = v sqrt(m*/K1);
    // otherwise every contact stops the run (exit 3) or the spheres pass through each other.
    const double overlap = 2.0 * s.initial.velocity_std * std::sqrt(0.5 * s.particles.mass / d.loading_stiffness) /
                           s.particles.diameter;
    if (!(overlap < s.softdem.max_overlap))
        throw ConfigError(fmt::format(
            "softdem: the loading stiffness K1 = {:.4g} N/m (from {}) is so soft that an impact at 2 velocity_std "
            "overlaps by {:.3g} diameters, more than softdem.max_overlap = {}; give stiffer springs or a smaller "
            "initial.velocity_std",
            d.loading_stiffness, from, overlap, s.softdem.max_overlap));
    validate_step(s);
    validate_box(s);
}

namespace {
// Two spheres (m = 1 each, m* = 1/2) meet head on at relative speed v and are integrated with the
// engine's velocity-Verlet step and normal model; the phase of the first contact within a step
// is sampled at 64 points, since the error depends on it.
template <class Normal> BinaryCollision integrate_binary(const Normal& model, double dt, double v, double target,
                                                         double steps_per_contact) {
    BinaryCollision out;
    out.steps_per_contact = steps_per_contact;
    if (!(out.steps_per_contact < kIntegratedStepsPerContact)) {
        // Finer than this the error is below 1e-6 (it falls like (dt/t_c)^2: 9e-5 at 104 steps)
        // and integrating would cost more than it tells.
        out.mean_restitution = target;
        out.integrated = false;
        return out;
    }
    const int phases = 64;
    double sum = 0.0;
    for (int k = 0; k < phases; ++k) {
        double gap = (k + 0.5) / phases * v * dt; // distance to contact at step 0
        double u = v;                             // approach speed, d(overlap)/dt
        double max_overlap = 0.0, force = 0.0;
        bool touched = false;
        for (int step = 0; step < 100000; ++step) {
            u -= 2.0 * force * 0.5 * dt; // half kick of the relative velocity (F/m* = 2F)
            gap -= u * dt;               // drift
            const double overlap = -gap;
            if (overlap > 0.0) {
                if constexpr (Normal::kRate) force = model.force(overlap, u, max_overlap, dt).force; // mid-step rate
                else force = model.force(overlap, max_overlap).force;
            } else {
                force = 0.0;
                max_overlap = 0.0;
            }
            touched = touched || overlap > 0.0;
            u -= 2.0 * force * 0.5 * dt;
            if (touched && overlap <= 0.0 && u < 0.0) break; // separated
        }
        const double e = -u / v;
        sum += e;
        out.worst_error = std::max(out.worst_error, std::abs(e - target));
    }
    out.mean_restitution = sum / phases;
    return out;
}
} // namespace

double binary_collision_target(const Scene& s) {
    if (s.is_mixture() && s.is_viscoelastic()) { // the shortest pair's e at the reference speed
        const std::size_t p = shortest_pair(s);
        return analysis::ViscoelasticRestitution::get()(s.derived.pair_viscoelastic_beta[p] *
                                                        std::pow(s.derived.reference_speed, 0.2));
    }
    if (s.is_mixture()) return s.pair_restitution[shortest_pair(s)]; // the shortest pair contact's (binary_collision)
    return s.is_viscoelastic() ? s.restitution_at(s.derived.reference_speed) : s.contact.restitution;
}

BinaryCollision binary_collision(const Scene& s) {
    // Walton-Braun is linear, so its outcome does not depend on the speed: v = velocity_std. A
    // viscoelastic contact is integrated at the reference speed, against e there.
    const double dt = s.derived.time_step / s.units().time();
    const double steps = s.derived.contact_duration / s.derived.time_step;
    if (s.is_viscoelastic() && s.is_mixture()) {
        // The shortest pair's contact as a reference pair of m* = 1/2: the overlap's equation depends on
        // rho/m* and A only, so rho_ref = rho_ij/(2 m_ij) gives the same contact (theory.md 11.7).
        const HertzViscoelastic pair = viscoelastic_mixture_of(s).pair_model[shortest_pair(s)];
        return integrate_binary(HertzViscoelastic{pair.rho * pair.half_inv_mass, pair.a}, dt,
                                s.derived.reference_speed / s.initial.velocity_std, binary_collision_target(s), steps);
    }
    if (s.is_viscoelastic())
        return integrate_binary(viscoelastic_model_of(s).normal, dt, s.derived.reference_speed / s.initial.velocity_std,
                                binary_collision_target(s), steps);
    if (s.is_mixture()) {
        // The shortest pair contact: Walton-Braun is linear, so a reference pair (m* = 1/2) with the
        // stiffness that gives it that duration has the same realised restitution at this dt.
        const std::size_t p = shortest_pair(s); // the shortest pair contact, and its restitution
        const double tc = s.derived.pair_contact_duration[p] / s.units().time(), e = s.pair_restitution[p];
        const double w = 0.5 * std::numbers::pi * (1.0 + e) / tc;
        const double k1 = 0.5 * w * w;
        return integrate_binary(WaltonBraun{k1, k1 / (e * e), 1.0 - e * e}, dt, 1.0, e, steps);
    }
    return integrate_binary(model_of(s).normal, dt, 1.0, s.contact.restitution, steps);
}

std::vector<std::string> warnings(const Scene& s) {
    std::vector<std::string> w;
    const BinaryCollision c = binary_collision(s);
    if (c.worst_error > kResolvedRestitution)
        w.push_back(fmt::format(
            "softdem.dt = {:.4g} s resolves a contact with {:.3g} steps: a binary collision's realised restitution "
            "is off by up to {:.2g} (mean {:.5g} against e = {:.6g}, over the phases of first contact); "
            "for errors below {} use dt <= t_c/{:.0f} = {:.4g} s",
            s.derived.time_step, c.steps_per_contact, c.worst_error, c.mean_restitution, binary_collision_target(s),
            kResolvedRestitution, kResolvedStepsPerContact, s.derived.contact_duration / kResolvedStepsPerContact));
    // Under shear the contacts' finite duration changes the steady state more than their overlap
    // suggests (issue 33: dilute T* +4-6 % at a Young modulus / 100, +14 % at / 1000, with e exact):
    // a contact must be short against the mean free time and the shear time at the steady T.
    if (s.is_sheared()) {
        const double t = std::isfinite(s.derived.shear_temperature) && s.derived.shear_temperature > 0
                             ? s.derived.shear_temperature
                             : s.derived.temperature0;
        const double mft = 1.0 / theory::enskog_rate(s.box.solid_fraction, s.particles.diameter, s.particles.mass, t);
        const double tc = s.derived.contact_duration, in_contact = tc / mft, strain = tc * s.shear.rate;
        if (in_contact > kShearContactFraction || strain > kShearContactFraction)
            w.push_back(fmt::format(
                "under shear the contacts (t_c = {:.4g} s) last {:.3g} of the mean free time ({:.4g} s at the steady T "
                "= {:.4g} J) and a strain gamma t_c = {:.3g}: soft contacts shift the sheared steady state beyond what "
                "the realised e shows (studies/shear: -1.8 % in T at t_c/mean free time = 0.03; more for softer "
                "springs); for the hard-sphere limit keep both below {} (stiffer springs)",
                tc, in_contact, mft, t, strain, kShearContactFraction));
    }
    return w;
}

std::string describe(const Scene& s) {
    const std::string skin = s.softdem.skin ? fmt::format("Verlet skin {:.3g} diameters", std::min(*s.softdem.skin, max_skin(s)))
                                            : std::string("adaptive Verlet skin");
    const BinaryCollision c = binary_collision(s);
    const std::string binary =
        c.integrated ? fmt::format("realised e = {:.6g} (mean over contact phases), worst |e - {}| = {:.2g}, {:.3g} "
                                   "steps per contact",
                                   c.mean_restitution, binary_collision_target(s), c.worst_error, c.steps_per_contact)
                     : fmt::format("{:.3g} steps per contact: error below 1e-6, not integrated", c.steps_per_contact);
    const char* loop = s.is_viscoelastic() ? (s.rough()       ? "viscoelastic hertz + mindlin, rotation"
                                              : s.is_mixture() ? "viscoelastic hertz per pair of species, no rotation"
                                              : s.is_driven() ? "viscoelastic hertz, no rotation, white-noise kicks"
                                                              : "viscoelastic hertz, no rotation")
                       : s.rough() && s.is_driven() ? "walton-braun + cundall-strack, rotation, white-noise kicks"
                       : s.rough() && s.is_mixture() ? "walton-braun + cundall-strack per pair of species, rotation"
                       : s.rough()          ? "walton-braun + cundall-strack, rotation"
                       : s.is_driven()      ? "walton-braun, no rotation, white-noise kicks"
                       : s.is_mixture()     ? "walton-braun per pair of species, no rotation"
                                            : "walton-braun, no rotation";
    std::string r = fmt::format("softdem loop                   : {}{} ({})\nbinary collision at this dt    : {}\n", loop,
                                s.is_sheared() ? ", Lees-Edwards shear" : "", skin, binary);
    if (s.is_driven()) {
        const WhiteNoise w = white_noise(s, s.derived.time_step / s.units().time());
        r += fmt::format("white-noise kicks              : every {} steps ({:.4g} s), each sphere at once, the step's "
                         "mean kick removed\n", w.every, static_cast<double>(w.every) * s.derived.time_step);
    }
    if (s.is_viscoelastic() && s.rough()) {
        // The sticking limit of the Mindlin spring, for matching Walton's beta0 (edmd and the theory).
        Scene stick = s;
        stick.contact.friction = 10.0;
        const double nu = s.viscoelastic.poisson_ratio;
        r += fmt::format("mindlin tangential spring      : k_t = kappa dF_el/dxi, kappa = 2 (1 - nu)/(2 - nu) = {:.4g} "
                         "(viscoelastic.poisson_ratio = {}); a sticking impact (mu = 10, 10 deg, 2 velocity_std) gives "
                         "beta = {:.4f}: the contact.tangential_restitution for edmd's Walton rule and the theory "
                         "(theory.md 9.4)\n",
                         2.0 * (1.0 - nu) / (2.0 - nu), nu, impact_model(stick, 10.0 * std::numbers::pi / 180).beta);
    }
    return r;
}

std::unique_ptr<Simulation> make_simulation(const Scene& s, ParticleState initial, Options o) {
    validate(s);
    const Units u = s.units();
    const double dt = o.dt > 0 ? o.dt : s.derived.time_step / u.time();
    // skin <= 0: adaptive, up to the largest the box allows.
    const double skin = o.skin > 0 ? std::min(o.skin, max_skin(s)) : s.softdem.skin ? std::min(*s.softdem.skin, max_skin(s))
                                                                                    : -max_skin(s);
    const double max_ov = o.max_overlap > 0 ? o.max_overlap : s.softdem.max_overlap;
    const double dt_si = dt * u.time();
    // The one place where the loop is chosen: the normal model, with or without friction.
    if (s.is_viscoelastic() && s.is_mixture()) // smooth, cooling freely (scene validation)
        return std::make_unique<Loop<false, HertzViscoelastic, Mindlin, NoForcing, ViscoelasticMixture>>(
            s, std::move(initial), viscoelastic_model_of(s), dt, skin, max_ov, s.derived.contact_duration, dt_si,
            o.threads, NoForcing{}, viscoelastic_mixture_of(s));
    if (s.is_viscoelastic()) {
        if (s.is_driven()) // smooth only (scene validation)
            return std::make_unique<Loop<false, HertzViscoelastic, Mindlin, WhiteNoise>>(
                s, std::move(initial), viscoelastic_model_of(s), dt, skin, max_ov, s.derived.contact_duration, dt_si,
                o.threads, white_noise(s, dt));
        if (s.rough())
            return std::make_unique<Loop<true, HertzViscoelastic, Mindlin>>(
                s, std::move(initial), viscoelastic_model_of(s), dt, skin, max_ov, s.derived.contact_duration, dt_si,
                o.threads);
        return std::make_unique<Loop<false, HertzViscoelastic, Mindlin>>(
            s, std::move(initial), viscoelastic_model_of(s), dt, skin, max_ov, s.derived.contact_duration, dt_si,
            o.threads);
    }
    const ContactModel model = model_of(s);
    if (s.is_sheared()) // one size, constant e, no thermostat (scene validation)
        return make_sheared(s, std::move(initial), model, dt, skin, max_ov, dt_si, o.threads);
    if (s.is_mixture() && s.rough()) // constant-e spheres cooling freely (scene validation)
        return std::make_unique<Loop<true, WaltonBraun, CundallStrack, NoForcing, Mixture>>(
            s, std::move(initial), model, dt, skin, max_ov, s.derived.contact_duration, dt_si, o.threads, NoForcing{},
            mixture_of(s));
    if (s.is_mixture())
        return std::make_unique<Loop<false, WaltonBraun, CundallStrack, NoForcing, Mixture>>(
            s, std::move(initial), model, dt, skin, max_ov, s.derived.contact_duration, dt_si, o.threads, NoForcing{},
            mixture_of(s));
    if (s.is_driven() && s.rough()) // constant-e spheres only (scene validation); kicks on the translations
        return std::make_unique<Loop<true, WaltonBraun, CundallStrack, WhiteNoise>>(
            s, std::move(initial), model, dt, skin, max_ov, s.derived.contact_duration, dt_si, o.threads,
            white_noise(s, dt));
    if (s.is_driven())
        return std::make_unique<Loop<false, WaltonBraun, CundallStrack, WhiteNoise>>(
            s, std::move(initial), model, dt, skin, max_ov, s.derived.contact_duration, dt_si, o.threads,
            white_noise(s, dt));
    if (s.rough())
        return std::make_unique<Loop<true>>(s, std::move(initial), model, dt, skin, max_ov,
                                            s.derived.contact_duration, dt_si, o.threads);
    return std::make_unique<Loop<false>>(s, std::move(initial), model, dt, skin, max_ov,
                                         s.derived.contact_duration, dt_si, o.threads);
}

int max_threads() {
#if defined(_OPENMP)
    return 0;
#else
    return 1;
#endif
}

void run(RunSetup& setup) {
    Options o;
    o.threads = setup.threads;
    o.max_overlap = setup.scene.softdem.max_overlap;
    auto sim = make_simulation(setup.scene, std::move(setup.state), o);
    sim->run(setup);
}

const EngineInfo& engine_info() {
    static const EngineInfo info{"softdem", run, validate, describe, max_threads(),
                                 "this build has no OpenMP (cmake -DGG_OPENMP=ON)", warnings, impact_table};
    return info;
}

} // namespace gg::softdem
