#include "engine.hpp"

#include <cmath>
#include <fmt/format.h>

#include "engine_impl.hpp"
#include "error.hpp"

namespace gg::softdem {

namespace {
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

double max_skin(const Scene& s) { return std::min(2.0, 0.99 * (0.5 * s.derived.box_side / s.particles.diameter - 1.0)); }

void validate(const Scene& s) {
    const double side = s.derived.box_side / s.particles.diameter;
    if (side <= 2.02)
        throw ConfigError(fmt::format(
            "softdem: the box side is {:.4g} diameters (particles.count = {}, box.solid_fraction = {}); "
            "softdem needs more than 2.02 diameters (minimum-image contacts); use more particles or a lower "
            "solid fraction",
            side, s.particles.count, s.box.solid_fraction));
}

std::string describe(const Scene& s) {
    const std::string skin = s.softdem.skin ? fmt::format("Verlet skin {:.3g} diameters", std::min(*s.softdem.skin, max_skin(s)))
                                            : std::string("adaptive Verlet skin");
    return fmt::format("softdem loop                   : {} ({})\n",
                       s.rough() ? "walton-braun + cundall-strack, rotation" : "walton-braun, no rotation", skin);
}

std::unique_ptr<Simulation> make_simulation(const Scene& s, ParticleState initial, Options o) {
    validate(s);
    const Units u = s.units();
    const double dt = o.dt > 0 ? o.dt : s.derived.time_step / u.time();
    // skin <= 0: adaptive, up to the largest the box allows.
    const double skin = o.skin > 0 ? std::min(o.skin, max_skin(s)) : s.softdem.skin ? std::min(*s.softdem.skin, max_skin(s))
                                                                                    : -max_skin(s);
    const double max_ov = o.max_overlap > 0 ? o.max_overlap : s.softdem.max_overlap;
    const ContactModel model = model_of(s);
    const double dt_si = dt * u.time();
    // The one place where the loop is chosen: with or without friction.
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

} // namespace gg::softdem
