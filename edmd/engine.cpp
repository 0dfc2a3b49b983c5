#include "engine.hpp"

#include <fmt/format.h>

#include "engine_impl.hpp"
#include "error.hpp"
#include "rules/elastic_below.hpp"
#include "rules/rough_walton.hpp"
#include "rules/smooth.hpp"
#include "rules/tc_model.hpp"

namespace gg::edmd {
namespace {

// The one table of collision loops: picked once per run from the scene.
struct LoopEntry {
    const char* name;
    bool rough, tc, elastic_below;
    std::unique_ptr<Simulation> (*make)(const Scene&, ParticleState, Options);
};

SmoothRule smooth(const Scene& s) { return {s.contact.restitution}; }
RoughWaltonRule rough(const Scene& s) {
    return {s.contact.restitution, s.contact.friction, s.contact.tangential_restitution};
}
template <class Rule> TcModel<Rule> tc(Rule r) { return {r}; }
template <class Rule> ElasticBelow<Rule> elastic_below(const Scene& s, Rule r) {
    return {r, s.edmd.elastic_below / s.initial.velocity_std};
}
template <class Rule> std::unique_ptr<Simulation> make(const Scene& s, ParticleState st, Options o, Rule r) {
    return std::make_unique<Loop<Rule>>(s, std::move(st), r, o);
}

#define GG_LOOP(NAME, ROUGH, TC, EB, RULE)                                                                   \
    {NAME, ROUGH, TC, EB, [](const Scene& s, ParticleState st, Options o) -> std::unique_ptr<Simulation> { \
         return make(s, std::move(st), o, RULE);                                                           \
     }}
const LoopEntry kLoops[] = {
    GG_LOOP("smooth", false, false, false, smooth(s)),
    GG_LOOP("smooth+tc", false, true, false, tc(smooth(s))),
    GG_LOOP("rough-walton", true, false, false, rough(s)),
    GG_LOOP("rough-walton+tc", true, true, false, tc(rough(s))),
    GG_LOOP("smooth+elastic-below", false, false, true, elastic_below(s, smooth(s))),
    GG_LOOP("smooth+tc+elastic-below", false, true, true, elastic_below(s, tc(smooth(s)))),
    GG_LOOP("rough-walton+elastic-below", true, false, true, elastic_below(s, rough(s))),
    GG_LOOP("rough-walton+tc+elastic-below", true, true, true, elastic_below(s, tc(rough(s)))),
};
#undef GG_LOOP

const LoopEntry& pick(const Scene& s) {
    for (const auto& e : kLoops)
        if (e.rough == s.rough() && e.tc == (s.edmd.tc > 0.0) && e.elastic_below == (s.edmd.elastic_below > 0.0))
            return e;
    return kLoops[0];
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

void validate(const Scene&) {
    // Every scene that passes the common validation is valid for edmd: boxes smaller than three
    // diameters use the single-cell mode with explicit periodic images.
}

std::string describe(const Scene& scene) {
    const double side = scene.derived.box_side / scene.particles.diameter;
    const int cells = side >= 3.0 ? static_cast<int>(side) : 1;
    return fmt::format("edmd loop                      : {} ({} cells per side)\n", loop_name(scene), cells);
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
