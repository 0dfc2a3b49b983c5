#include "engine.hpp"

#include <fmt/format.h>

#include "error.hpp"
#include "loop_rules.hpp"

namespace gg::edmd {
namespace {

// The one table of collision loops: picked once per run from the scene.
struct LoopEntry {
    const char* name;
    bool rough, tc, elastic_below;
    std::unique_ptr<Simulation> (*make)(const Scene&, ParticleState, Options);
    bool viscoelastic = false;
    bool driven = false; // thermostat.kind = "white_noise"
    bool mixture = false; // [[species]]
    bool sheared = false; // shear.rate > 0
};

using namespace loops;
#define GG_LOOP(NAME, ROUGH, TC, RULE)                                                                   \
    {NAME, ROUGH, TC, false, [](const Scene& s, ParticleState st, Options o) -> std::unique_ptr<Simulation> { \
         return make(s, std::move(st), o, RULE);                                                          \
     }}
const LoopEntry kLoops[] = {
    GG_LOOP("smooth", false, false, smooth(s)),
    GG_LOOP("smooth+tc", false, true, tc(smooth(s))),
    GG_LOOP("rough-walton", true, false, rough(s)),
    GG_LOOP("rough-walton+tc", true, true, tc(rough(s))),
    {"smooth+elastic-below", false, false, true, smooth_eb},
    {"smooth+tc+elastic-below", false, true, true, smooth_tc_eb},
    {"rough-walton+elastic-below", true, false, true, rough_eb},
    {"rough-walton+tc+elastic-below", true, true, true, rough_tc_eb},
    {"smooth+viscoelastic", false, false, false, smooth_ve, true},
    {"smooth+viscoelastic+tc", false, true, false, smooth_tc_ve, true},
    {"rough-walton+viscoelastic", true, false, false, rough_ve, true},
    {"rough-walton+viscoelastic+tc", true, true, false, rough_tc_ve, true},
    {"smooth+viscoelastic+elastic-below", false, false, true, smooth_ve_eb, true},
    {"smooth+viscoelastic+tc+elastic-below", false, true, true, smooth_tc_ve_eb, true},
    {"rough-walton+viscoelastic+elastic-below", true, false, true, rough_ve_eb, true},
    {"rough-walton+viscoelastic+tc+elastic-below", true, true, true, rough_tc_ve_eb, true},
    {"smooth+white-noise", false, false, false, smooth_wn, false, true},
    {"smooth+tc+white-noise", false, true, false, smooth_tc_wn, false, true},
    {"smooth+elastic-below+white-noise", false, false, true, smooth_eb_wn, false, true},
    {"smooth+tc+elastic-below+white-noise", false, true, true, smooth_tc_eb_wn, false, true},
    {"rough-walton+white-noise", true, false, false, rough_wn, false, true},
    {"rough-walton+tc+white-noise", true, true, false, rough_tc_wn, false, true},
    {"rough-walton+elastic-below+white-noise", true, false, true, rough_eb_wn, false, true},
    {"rough-walton+tc+elastic-below+white-noise", true, true, true, rough_tc_eb_wn, false, true},
    {"smooth+viscoelastic+white-noise", false, false, false, smooth_ve_wn, true, true},
    {"smooth+viscoelastic+tc+white-noise", false, true, false, smooth_tc_ve_wn, true, true},
    {"smooth+viscoelastic+elastic-below+white-noise", false, false, true, smooth_ve_eb_wn, true, true},
    {"smooth+viscoelastic+tc+elastic-below+white-noise", false, true, true, smooth_tc_ve_eb_wn, true, true},
    {"smooth+species", false, false, false, smooth_mix, false, false, true},
    {"smooth+tc+species", false, true, false, smooth_tc_mix, false, false, true},
    {"rough-walton+species", true, false, false, rough_mix, false, false, true},
    {"rough-walton+tc+species", true, true, false, rough_tc_mix, false, false, true},
    {"smooth+viscoelastic+species", false, false, false, smooth_ve_mix, true, false, true},
    {"smooth+viscoelastic+tc+species", false, true, false, smooth_tc_ve_mix, true, false, true},
    {"smooth+lees-edwards", false, false, false, smooth_le, false, false, false, true},
    {"smooth+tc+lees-edwards", false, true, false, smooth_tc_le, false, false, false, true},
    {"rough-walton+lees-edwards", true, false, false, rough_le, false, false, false, true},
    {"rough-walton+tc+lees-edwards", true, true, false, rough_tc_le, false, false, false, true},
};
#undef GG_LOOP

const LoopEntry& pick(const Scene& s) {
    for (const auto& e : kLoops)
        if (e.rough == s.rough() && e.tc == (s.edmd.tc > 0.0) && e.elastic_below == (s.edmd.elastic_below > 0.0) &&
            e.viscoelastic == s.is_viscoelastic() && e.driven == s.is_driven() && e.mixture == s.is_mixture() &&
            e.sheared == s.is_sheared())
            return e;
    throw ConfigError(fmt::format("edmd: no collision loop for this scene (contact.friction = {}, contact.model = {}, "
                                  "thermostat.kind = {})", s.contact.friction, s.contact.model, s.thermostat.kind));
}

} // namespace

const char* loop_name(const Scene& scene) { return pick(scene).name; }

std::unique_ptr<Simulation> make_simulation(const Scene& scene, ParticleState initial, Options options) {
    return pick(scene).make(scene, std::move(initial), options);
}

std::unique_ptr<Simulation> make_simulation(const Scene& scene, ParticleState initial) {
    Options o;
    o.rescale_threshold = scene.edmd.rescale_threshold;
    o.collapse_rate_ratio = scene.edmd.collapse_rate_ratio;
    return make_simulation(scene, std::move(initial), o);
}

void validate(const Scene& s) {
    // Every other scene that passes the common validation is valid for edmd: boxes smaller than
    // three diameters use the single-cell mode with explicit periodic images.
    const double side = s.derived.box_side / s.particles.diameter;
    if (s.is_sheared() && side < 4.0)
        throw ConfigError(fmt::format(
            "edmd: shear.rate = {} 1/s in a box of {:.4g} diameters (particles.count = {}, box.solid_fraction = {}): "
            "the Lees-Edwards cell scans need at least 4 diameters; use more particles or a lower solid fraction",
            s.shear.rate, side, s.particles.count, s.box.solid_fraction));
}

std::string describe(const Scene& scene) {
    const double side = scene.derived.box_side / scene.particles.diameter;
    const double reach = scene.is_mixture() ? scene.derived.max_diameter / scene.particles.diameter : 1.0;
    const int cells = side >= 3.0 * reach ? static_cast<int>(side / reach) : 1;
    std::string r = fmt::format("edmd loop                      : {} ({} cells per side)\n", loop_name(scene),
                                scene.is_sheared() ? std::max(cells, 4) : cells);
    if (scene.is_driven())
        r += fmt::format("white-noise kicks              : a random pair every {:.4g} s (+d, -d; each sphere {:.4g} "
                         "times per second)\n",
                         2.0 / (static_cast<double>(scene.particles.count) * scene.derived.thermostat_kick_rate),
                         scene.derived.thermostat_kick_rate);
    return r;
}

void run(RunSetup& setup) {
    Options o;
    o.rescale_threshold = setup.scene.edmd.rescale_threshold;
    o.collapse_rate_ratio = setup.scene.edmd.collapse_rate_ratio;
    o.virial = setup.observers.needs().virial;
    auto sim = make_simulation(setup.scene, std::move(setup.state), o);
    sim->run(setup);
}

const EngineInfo& engine_info() {
    static const EngineInfo info{"edmd", run, validate, describe, 1,
                                 "event-driven dynamics processes one event at a time (use softdem for threads)"};
    return info;
}

} // namespace gg::edmd
