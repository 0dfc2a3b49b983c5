#include "impact.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "engine.hpp"
#include "error.hpp"

namespace gg::softdem {

namespace {

constexpr double kSpeed = 2.0; // relative speed in units of velocity_std: a typical impact
constexpr double kSide = 22.0; // box side in diameters: no periodic image within reach

// Contact-point velocity of sphere 0 relative to sphere 1, split about the unit normal n
// (from 1 to 0); radius 1/2 in reduced units.
std::pair<double, Vec3> contact_velocity(const ParticleState& s, const Vec3& n) {
    Vec3 g = s.velocity[0] - s.velocity[1];
    if (!s.angular_velocity.empty()) g -= cross((s.angular_velocity[0] + s.angular_velocity[1]) * 0.5, n);
    const double gn = dot(g, n);
    return {gn, g - n * gn};
}

} // namespace

ImpactOutcome impact(const Scene& scene, double angle, double phase, double dt_reduced) {
    if (!(angle >= 0.0 && angle < 0.5 * std::numbers::pi))
        throw ConfigError(fmt::format("impact: the angle {} rad must be in [0, pi/2)", angle));
    if (!(phase >= 0.0 && phase < 1.0)) throw ConfigError(fmt::format("impact: the phase {} must be in [0, 1)", phase));
    const double dt = dt_reduced > 0 ? dt_reduced : scene.derived.time_step / scene.units().time();
    // Sphere 1 at rest at the centre, sphere 0 coming in along -x with impact parameter b: the
    // normal at contact, from 1 to 0, is (cos angle, sin angle, 0).
    const double b = std::sin(angle), xc = std::cos(angle);
    const int approach = 3; // whole steps of free flight before the step in which they touch
    ParticleState st;
    st.box_side = kSide;
    const double c = 0.5 * kSide;
    st.position = {{c + xc + kSpeed * (approach + phase) * dt, c + b, c}, {c, c, c}};
    st.velocity = {{-kSpeed, 0, 0}, {0, 0, 0}};
    st.angular_velocity = {{}, {}};
    st.image.assign(2, {0, 0, 0});
    const Vec3 n0{xc, b, 0};
    const auto [gn0, gt0] = contact_velocity(st, n0);
    Options o;
    o.dt = dt;
    o.max_overlap = 0.5;
    o.threads = 1;
    auto sim = make_simulation(scene, std::move(st), o);
    ImpactOutcome out;
    bool touched = false;
    const double tc = scene.derived.contact_duration / scene.units().time();
    const auto limit = static_cast<std::uint64_t>(approach + 4 + 4.0 * tc / dt);
    ParticleState s;
    for (std::uint64_t k = 0; k < limit; ++k) {
        sim->advance_steps(1);
        s = sim->state();
        const double overlap = 1.0 - norm(s.position[0] - s.position[1]);
        if (overlap > 0) {
            touched = true;
        } else if (touched) {
            break;
        }
    }
    if (!touched || 1.0 - norm(s.position[0] - s.position[1]) > 0)
        throw PhysicsError(fmt::format("impact: the spheres did not {} within {} steps (dt = {:.4g} reduced)",
                                       touched ? "separate" : "meet", limit, dt));
    // The free flight after separation is exact (straight lines), so the line of centres at the
    // moment of separation is found by tracing it back to |d| = 1; measuring it a part of a step
    // later would add an O(dt) error of the measurement (the line of centres keeps turning).
    Vec3 d = s.position[0] - s.position[1];
    const Vec3 g = s.velocity[0] - s.velocity[1];
    const double dg = dot(d, g), gg = norm2(g);
    const double back = gg > 0 ? (dg - std::sqrt(std::max(0.0, dg * dg - gg * (norm2(d) - 1.0)))) / gg : 0.0;
    d -= g * back;
    d *= 1.0 / norm(d);
    const auto [gn1, gt1] = contact_velocity(s, d);
    out.restitution = -gn1 / gn0;
    out.beta = norm2(gt0) > 0 ? -dot(gt1, gt0) / norm2(gt0) : -1.0;
    return out;
}

ImpactOutcome impact_model(const Scene& scene, double angle) {
    // The model's continuous outcome: 20000 steps per contact, where every error left is below
    // 1e-8 (every outcome converges at second order, pooled RMS error x n^2 below ~3 at any
    // angle; docs/theory.md 5.5).
    const double tc = scene.derived.contact_duration / scene.units().time();
    return impact(scene, angle, 0.5, tc / 20000);
}

double sliding_beta(const Scene& scene, double angle) {
    if (!scene.rough() || angle <= 0) return -1.0;
    const double kappa = 0.4;
    // Viscoelastic spheres: e at this impact's normal speed.
    const double e = scene.is_viscoelastic() ? scene.restitution_at(kSpeed * std::cos(angle) * scene.initial.velocity_std)
                                             : scene.contact.restitution;
    return -1.0 + scene.contact.friction * (1.0 + e) * (1.0 + 1.0 / kappa) / std::tan(angle);
}

std::vector<ImpactRow> impact_table(const Scene& scene, const std::vector<double>& angles_deg, int phases) {
    if (phases < 1) throw ConfigError(fmt::format("impact: --phases = {} must be at least 1", phases));
    const double dt = scene.derived.time_step / scene.units().time();
    std::vector<ImpactRow> rows;
    for (double deg : angles_deg) {
        if (!(deg >= 0.0 && deg < 90.0))
            throw ConfigError(fmt::format("impact: --angles {} must be in [0, 90) degrees", deg));
        const double a = deg * std::numbers::pi / 180.0;
        ImpactRow r;
        r.angle_deg = deg;
        r.steps_per_contact = scene.derived.contact_duration / (dt * scene.units().time());
        const ImpactOutcome model = impact_model(scene, a);
        r.restitution_model = model.restitution;
        r.beta_model = model.beta;
        r.beta_sliding = sliding_beta(scene, a);
        double se2 = 0, sb2 = 0;
        for (int k = 0; k < phases; ++k) {
            const ImpactOutcome o = impact(scene, a, (k + 0.5) / phases, dt);
            const double de = o.restitution - model.restitution, db = o.beta - model.beta;
            r.restitution_mean += o.restitution / phases;
            r.beta_mean += o.beta / phases;
            se2 += de * de;
            sb2 += db * db;
            r.restitution_worst_error = std::max(r.restitution_worst_error, std::abs(de));
            r.beta_worst_error = std::max(r.beta_worst_error, std::abs(db));
        }
        r.restitution_rms_error = std::sqrt(se2 / phases);
        r.beta_rms_error = std::sqrt(sb2 / phases);
        rows.push_back(r);
    }
    return rows;
}

} // namespace gg::softdem
