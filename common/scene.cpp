#include "scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <variant>

#include "analysis/shear_flow.hpp"
#include "analysis/theory.hpp"
#include "analysis/mixture.hpp"
#include "analysis/mixture_cooling.hpp"
#include "analysis/viscoelastic.hpp"
#include "error.hpp"

namespace gg {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

enum class Type { Integer, Float, Boolean, String };
using Value = std::variant<std::int64_t, double, bool, std::string>;

/// One scene key: its type, default, allowed range and meaning. A key without a default is
/// optional (absent = derived).
struct KeySpec {
    std::string_view name;
    Type type;
    std::optional<Value> fallback;
    double lo = -kInf, hi = kInf;
    bool lo_open = false, hi_open = false;
    std::vector<std::string_view> choices;
    std::string_view unit;
    std::string_view help;
    void (*set)(Scene&, const Value&);
    std::optional<Value> (*get)(const Scene&);
    bool may_be_empty = false; // a string key whose empty value means "derived"
};

double as_f(const Value& v) {
    if (auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
    return std::get<double>(v);
}
std::int64_t as_i(const Value& v) { return std::get<std::int64_t>(v); }
bool as_b(const Value& v) { return std::get<bool>(v); }
const std::string& as_s(const Value& v) { return std::get<std::string>(v); }

#define GG_F(field) [](Scene& s, const Value& v) { s.field = as_f(v); }, \
    [](const Scene& s) -> std::optional<Value> { return Value{s.field}; }
#define GG_OPT_F(field) [](Scene& s, const Value& v) { s.field = as_f(v); }, \
    [](const Scene& s) -> std::optional<Value> { \
        return s.field ? std::optional<Value>(Value{*s.field}) : std::nullopt; }
#define GG_I(field) [](Scene& s, const Value& v) { s.field = as_i(v); }, \
    [](const Scene& s) -> std::optional<Value> { return Value{static_cast<std::int64_t>(s.field)}; }
#define GG_U(field) [](Scene& s, const Value& v) { s.field = static_cast<std::uint64_t>(as_i(v)); }, \
    [](const Scene& s) -> std::optional<Value> { return Value{static_cast<std::int64_t>(s.field)}; }
#define GG_B(field) [](Scene& s, const Value& v) { s.field = as_b(v); }, \
    [](const Scene& s) -> std::optional<Value> { return Value{s.field}; }
#define GG_S(field) [](Scene& s, const Value& v) { s.field = as_s(v); }, \
    [](const Scene& s) -> std::optional<Value> { return Value{s.field}; }

// The key table. Ranges: [lo, hi] with open ends where flagged. Keep docs/scene.md in step.
const std::vector<KeySpec>& key_table() {
    static const std::vector<KeySpec> table = {
        {"particles.count", Type::Integer, Value{std::int64_t{1000}}, 2, 1e8, false, false, {}, "",
         "number of spheres", GG_I(particles.count)},
        {"particles.diameter", Type::Float, Value{1.0e-3}, 0, kInf, true, true, {}, "m",
         "sphere diameter", GG_F(particles.diameter)},
        {"particles.mass", Type::Float, Value{1.308e-6}, 0, kInf, true, true, {}, "kg",
         "sphere mass (solid spheres, I = m d^2/10)", GG_F(particles.mass)},
        {"box.solid_fraction", Type::Float, Value{0.1}, 0, 0.7, true, false, {}, "",
         "solid fraction of the periodic cube (FCC start reaches 0.74; 0.7 keeps a margin)",
         GG_F(box.solid_fraction)},
        {"initial.seed", Type::Integer, Value{std::int64_t{1}}, 0, 9.2e18, false, false, {}, "",
         "seed of positions and velocities", GG_U(initial.seed)},
        {"initial.velocity_std", Type::Float, Value{1.0}, 0, kInf, true, true, {}, "m/s",
         "standard deviation of each velocity component", GG_F(initial.velocity_std)},
        {"initial.angular_velocity_std", Type::Float, Value{0.0}, 0, kInf, false, true, {}, "rad/s",
         "standard deviation of each angular-velocity component", GG_F(initial.angular_velocity_std)},
        {"initial.exact_energy", Type::Boolean, Value{true}, -kInf, kInf, false, false, {}, "",
         "rescale the drawn velocities so that E0 = (3/2) N m velocity_std^2 exactly",
         GG_B(initial.exact_energy)},
        {"initial.melt_sweeps", Type::Integer, Value{std::int64_t{50}}, 0, 1e6, false, false, {}, "",
         "hard-sphere Monte Carlo sweeps that melt the FCC start", GG_I(initial.melt_sweeps)},
        {"contact.restitution", Type::Float, Value{0.85}, 0, 1, true, false, {}, "",
         "normal coefficient of restitution e", GG_F(contact.restitution)},
        {"contact.friction", Type::Float, Value{0.1}, 0, 10, false, false, {}, "",
         "Coulomb friction coefficient mu; 0 = smooth spheres (no rotation)", GG_F(contact.friction)},
        {"contact.tangential_restitution", Type::Float, Value{0.33}, -1, 1, false, false, {}, "",
         "edmd: beta0 of Walton's rule for sticking impacts", GG_F(contact.tangential_restitution)},
        {"contact.model", Type::String, Value{std::string("constant")}, -kInf, kInf, false, false,
         {"constant", "viscoelastic"}, "",
         "normal restitution: constant (contact.restitution at any speed) or viscoelastic spheres, e(v) from "
         "[viscoelastic] (docs/theory.md 9)", GG_S(contact.model)},
        {"viscoelastic.young_modulus", Type::Float, Value{63.0e9}, 0, kInf, true, true, {}, "Pa",
         "Young's modulus of the viscoelastic spheres (Hertz rho = 2 Y sqrt(R_eff) / (3 (1 - nu^2)))",
         GG_F(viscoelastic.young_modulus)},
        {"viscoelastic.poisson_ratio", Type::Float, Value{0.2}, -1, 0.5, true, true, {}, "",
         "Poisson ratio of the viscoelastic spheres", GG_F(viscoelastic.poisson_ratio)},
        {"viscoelastic.dissipation_time", Type::Float, std::nullopt, 0, kInf, true, true, {}, "s",
         "A of the dissipative force (3/2) A rho xi^{1/2} dxi/dt; absent = from viscoelastic.restitution at "
         "viscoelastic.reference_speed", GG_OPT_F(viscoelastic.dissipation_time)},
        {"viscoelastic.restitution", Type::Float, std::nullopt, 0, 1, true, true, {}, "",
         "restitution at viscoelastic.reference_speed, from which A follows; absent = contact.restitution",
         GG_OPT_F(viscoelastic.restitution)},
        {"viscoelastic.reference_speed", Type::Float, std::nullopt, 0, kInf, true, true, {}, "m/s",
         "normal impact speed of viscoelastic.restitution; absent = sqrt(pi) initial.velocity_std, the mean "
         "normal speed of the initial gas's collisions", GG_OPT_F(viscoelastic.reference_speed)},
        {"thermostat.kind", Type::String, Value{std::string("none")}, -kInf, kInf, false, false,
         {"none", "white_noise"}, "",
         "none (free cooling) or white_noise: random, momentum-conserving velocity kicks that drive a steady "
         "state (docs/theory.md 10; smooth or rough constant-e spheres, smooth viscoelastic ones)",
         GG_S(thermostat.kind)},
        {"thermostat.noise", Type::Float, std::nullopt, 0, kInf, true, true, {}, "m^2/s^3",
         "noise strength D: each velocity component gains variance 2 D per second; absent = from "
         "thermostat.velocity_std", GG_OPT_F(thermostat.noise)},
        {"thermostat.velocity_std", Type::Float, std::nullopt, 0, kInf, true, true, {}, "m/s",
         "the steady velocity std that D is chosen for (the driven theory: Enskog with the driven a2, or "
         "Walton's rule for rough spheres); absent = initial.velocity_std", GG_OPT_F(thermostat.velocity_std)},
        {"thermostat.kicks_per_collision", Type::Float, std::nullopt, 0, 1e4, true, false, {}, "",
         "kicks per particle per collision time at the steady temperature (edmd: pair kicks; softdem: every "
         "particle at once, at most once a step); absent = 10", GG_OPT_F(thermostat.kicks_per_collision)},
        {"thermostat.average_from", Type::Float, std::nullopt, 0, kInf, false, true, {}, "s",
         "start of the summary's steady-state averages; absent = where the transient ends (MSER rule on T_tr)",
         GG_OPT_F(thermostat.average_from)},
        {"shear.rate", Type::Float, Value{0.0}, 0, kInf, false, true, {}, "1/s",
         "uniform shear flow: Lees-Edwards boundaries with the flow u_x = rate (y - L/2) along x, gradient along y "
         "(docs/theory.md 12); 0 = no shear. Smooth or rough constant-e spheres of one size, no thermostat",
         GG_F(shear.rate)},
        {"shear.average_from", Type::Float, std::nullopt, 0, kInf, false, true, {}, "s",
         "start of the summary's steady-state averages of a sheared run; absent = where the transient ends (MSER "
         "rule on the temperature)", GG_OPT_F(shear.average_from)},
        {"shear.profile_bins", Type::Integer, Value{std::int64_t{16}}, 2, 10000, false, false, {}, "",
         "layers across y of the velocity-profile observer (each should hold tens of spheres)",
         GG_I(shear.profile_bins)},
        {"edmd.tc", Type::Float, Value{0.0}, 0, kInf, false, true, {}, "s",
         "TC-model duration (Luding-McNamara); 0 = off", GG_F(edmd.tc)},
        {"edmd.rescale_threshold", Type::Float, Value{1.0e-6}, 0, 1, false, true, {}, "",
         "rescale velocities when the kinetic energy has dropped by this factor; 0 = never",
         GG_F(edmd.rescale_threshold)},
        {"edmd.collapse_rate_ratio", Type::Float, Value{1.0e3}, 1, kInf, true, true, {}, "",
         "stop (exit 3) when the collision rate exceeds the Enskog rate by this factor",
         GG_F(edmd.collapse_rate_ratio)},
        {"edmd.elastic_below", Type::Float, Value{0.0}, 0, kInf, false, true, {}, "m/s",
         "collisions approaching slower than this are elastic (a collapse guard; 0 = off; bias: docs/theory.md 4.4)",
         GG_F(edmd.elastic_below)},
        {"softdem.young_modulus", Type::Float, Value{63.0e9}, 0, kInf, true, true, {}, "Pa",
         "Young's modulus used to match K1 to Hertz", GG_F(softdem.young_modulus)},
        {"softdem.poisson_ratio", Type::Float, Value{0.2}, -1, 0.5, true, true, {}, "",
         "Poisson ratio used to match K1 to Hertz", GG_F(softdem.poisson_ratio)},
        {"softdem.match_velocity", Type::Float, Value{1.0}, 0, kInf, true, true, {}, "m/s",
         "normal impact speed at which K1 matches Hertz", GG_F(softdem.match_velocity)},
        {"softdem.match", Type::String, Value{std::string("overlap")}, -kInf, kInf, false, false,
         {"overlap", "duration"}, "",
         "Hertz matching rule: equal maximum overlap or equal contact duration", GG_S(softdem.match)},
        {"softdem.loading_stiffness", Type::Float, std::nullopt, 0, kInf, true, true, {}, "N/m",
         "Walton-Braun loading stiffness K1; absent = matched to Hertz", GG_OPT_F(softdem.loading_stiffness)},
        {"softdem.tangential_stiffness_ratio", Type::Float, Value{2.0 / 7.0}, 0, 100, true, false, {},
         "", "k_t / K1 of the Cundall-Strack spring", GG_F(softdem.tangential_stiffness_ratio)},
        {"softdem.dt", Type::Float, std::nullopt, 0, kInf, true, true, {}, "s",
         "time step; absent = contact duration / 50", GG_OPT_F(softdem.dt)},
        {"softdem.coarse_step", Type::Boolean, Value{false}, -kInf, kInf, false, false, {}, "",
         "accept a step that resolves a contact with fewer than 5 steps or biases a binary collision's e by more "
         "than 0.01 (refused otherwise; studies of the step error need it)", GG_B(softdem.coarse_step)},
        {"softdem.max_overlap", Type::Float, Value{0.05}, 0, 0.5, true, false, {}, "",
         "stop (exit 3) when an overlap exceeds this fraction of the diameter", GG_F(softdem.max_overlap)},
        {"softdem.skin", Type::Float, std::nullopt, 0, 2, true, false, {}, "",
         "Verlet-list skin in diameters; absent = chosen at each list rebuild (cost model, docs/engines.md)",
         GG_OPT_F(softdem.skin)},
        {"run.duration", Type::Float, Value{1.2}, 0, kInf, true, true, {}, "s",
         "simulated time (ignored when collisions_per_particle or energy_ratio is set)",
         GG_F(run.duration)},
        {"run.collisions_per_particle", Type::Float, Value{0.0}, 0, kInf, false, true, {}, "",
         "stop after this many collisions per particle; 0 = off", GG_F(run.collisions_per_particle)},
        {"run.energy_ratio", Type::Float, Value{0.0}, 0, 1, false, true, {}, "",
         "stop when E/E0 falls below this; 0 = off", GG_F(run.energy_ratio)},
        {"output.file", Type::String, Value{std::string("cooling.h5")}, -kInf, kInf, false, false, {},
         "", "H5MD output file", GG_S(output.file)},
        {"output.energy_samples", Type::Integer, Value{std::int64_t{400}}, 2, 1e7, false, false, {},
         "", "number of sample times over the run", GG_I(output.energy_samples)},
        {"output.sampling", Type::String, Value{std::string("log")}, -kInf, kInf, false, false,
         {"log", "linear"}, "", "spacing of the sample times", GG_S(output.sampling)},
        {"output.first_sample", Type::Float, Value{0.0}, 0, kInf, false, true, {}, "s",
         "first log-spaced sample time; 0 = mean free time / 100", GG_F(output.first_sample)},
        {"output.snapshots", Type::Integer, Value{std::int64_t{2}}, 0, 1e6, false, false, {}, "",
         "particle snapshots (positions, velocities) spread over the samples; first and last included",
         GG_I(output.snapshots)},
        {"output.mdanalysis", Type::Boolean, Value{true}, -kInf, kInf, false, false, {}, "",
         "also write the snapshots' positions and box in nm (/particles/MDAnalysis), which MDAnalysis's "
         "H5MD reader needs (it knows no metre)", GG_B(output.mdanalysis)},
        {"output.author", Type::String, Value{std::string("")}, -kInf, kInf, false, false, {}, "",
         "/h5md/author name; empty = $GG_AUTHOR, else the login name", GG_S(output.author), true},
        {"observers.velocity_distribution", Type::Boolean, Value{true}, -kInf, kInf, false, false, {},
         "", "histograms of velocity components and speeds", GG_B(observers.velocity_distribution)},
        {"observers.pair_correlation", Type::Boolean, Value{true}, -kInf, kInf, false, false, {}, "",
         "pair distribution g(r)", GG_B(observers.pair_correlation)},
        {"observers.structure", Type::Boolean, Value{true}, -kInf, kInf, false, false, {}, "",
         "density fluctuations, S(k_min), transverse velocity mode", GG_B(observers.structure)},
        {"observers.correlations", Type::Boolean, Value{false}, -kInf, kInf, false, false, {}, "",
         "structure factor S(k), density and velocity pair correlations on a mesh, and their correlation lengths",
         GG_B(observers.correlations)},
        {"observers.correlation_mesh", Type::Integer, Value{std::int64_t{0}}, 0, 256, false, false, {}, "",
         "cells per side of the correlations mesh (a power of two, at least 4); 0 = the largest power of two "
         "with cells of at least a diameter, at most 128", GG_I(observers.correlation_mesh)},
        {"observers.pressure", Type::Boolean, Value{true}, -kInf, kInf, false, false, {}, "",
         "pressure from the collision/contact virial", GG_B(observers.pressure)},
        {"observers.every", Type::Integer, Value{std::int64_t{10}}, 1, 1e9, false, false, {}, "",
         "distributions, g(r) and correlations at every k-th sample", GG_I(observers.every)},
        {"observers.velocity_bins", Type::Integer, Value{std::int64_t{80}}, 4, 1e5, false, false, {},
         "", "bins of the velocity histograms", GG_I(observers.velocity_bins)},
        {"observers.pair_bins", Type::Integer, Value{std::int64_t{200}}, 4, 1e5, false, false, {}, "",
         "bins of g(r)", GG_I(observers.pair_bins)},
        {"observers.pair_range", Type::Float, Value{5.0}, 1, kInf, true, true, {}, "diameters",
         "largest r of g(r) (capped at half the box)", GG_F(observers.pair_range)},
        {"observers.velocity_tails", Type::Boolean, Value{false}, -kInf, kInf, false, false, {}, "",
         "the speed distribution f(c) of c = peculiar speed/sqrt(2T/m), accumulated from observers.tails_from to the end "
         "of the run, for its high-speed tails (theory.md 10.5)", GG_B(observers.velocity_tails)},
        {"observers.tail_range", Type::Float, Value{5.0}, 1, 50, false, false, {}, "",
         "largest c of the tails histogram", GG_F(observers.tail_range)},
        {"observers.tail_bins", Type::Integer, Value{std::int64_t{100}}, 4, 1e5, false, false, {}, "",
         "bins of the tails histogram", GG_I(observers.tail_bins)},
        {"observers.tails_from", Type::Float, Value{0.0}, 0, kInf, false, true, {}, "s",
         "start of the tails accumulation (after the transient of a driven gas)", GG_F(observers.tails_from)},
        {"observers.tallies_per_sample", Type::Integer, Value{std::int64_t{1}}, 1, 1e6, false, false, {}, "",
         "velocity tallies into the tails histogram per sample interval: k - 1 more at evenly spaced times "
         "between two samples, which write nothing else (needs observers.velocity_tails)",
         GG_I(observers.tallies_per_sample)},
    };
    return table;
}

std::string type_name(Type t) {
    switch (t) {
    case Type::Integer: return "an integer";
    case Type::Float: return "a number";
    case Type::Boolean: return "true or false";
    case Type::String: return "a string";
    }
    return "?";
}

std::string format_double(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::string s = fmt::format("{}", v);
    if (s.find_first_of(".en") == std::string::npos) s += ".0";
    return s;
}

std::string format_value(const Value& v) {
    return std::visit(
        [](const auto& x) -> std::string {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, std::string>) return fmt::format("\"{}\"", x);
            else if constexpr (std::is_same_v<T, bool>) return x ? "true" : "false";
            else if constexpr (std::is_same_v<T, double>) return format_double(x);
            else return fmt::format("{}", x);
        },
        v);
}

std::string range_text(const KeySpec& k) {
    if (k.type == Type::Boolean) return "true or false";
    if (k.type == Type::String) {
        if (k.choices.empty()) return "any string";
        std::string s = "one of";
        for (auto c : k.choices) s += fmt::format(" \"{}\"", c);
        return s;
    }
    if (k.lo == -kInf && k.hi == kInf) return "any value";
    auto num = [&](double x) {
        return k.type == Type::Integer ? fmt::format("{}", static_cast<std::int64_t>(x))
                                       : format_double(x);
    };
    if (k.hi == kInf) return fmt::format("{} {}", k.lo_open ? ">" : ">=", num(k.lo));
    return fmt::format("{}{}, {}{}", k.lo_open ? "(" : "[", num(k.lo), num(k.hi),
                       k.hi_open ? ")" : "]");
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1,
                               prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

// The nearest key by edit distance, or "" when none is close (a suggestion must look like a typo
// of what was written: within a third of its length, and at most 4 edits).
std::string nearest_key(std::string_view name) {
    std::string_view best;
    std::size_t best_d = std::numeric_limits<std::size_t>::max();
    const auto leaf = name.substr(name.rfind('.') == std::string_view::npos ? 0 : name.rfind('.') + 1);
    for (const auto& k : key_table()) {
        const auto kleaf = k.name.substr(k.name.rfind('.') + 1);
        const std::size_t d = std::min(edit_distance(name, k.name), edit_distance(leaf, kleaf) + 1);
        if (d < best_d) {
            best_d = d;
            best = k.name;
        }
    }
    const std::size_t close = std::min<std::size_t>(4, std::max<std::size_t>(1, name.size() / 3));
    return best_d <= close ? std::string(best) : std::string();
}

const KeySpec* find_key(std::string_view name) {
    for (const auto& k : key_table())
        if (k.name == name) return &k;
    return nullptr;
}

[[noreturn]] void unknown_key(std::string_view name) {
    const std::string near = nearest_key(name);
    if (!near.empty())
        throw ConfigError(fmt::format("scene: unknown key '{}' (did you mean '{}'? every key, and the tables "
                                      "[[species]], [[species_pairs]] and [polydisperse]: `keys`, docs/scene.md)",
                                      name, near));
    std::string sections;
    for (const auto& k : key_table()) {
        const std::string sec(k.name.substr(0, k.name.find('.')));
        if (sections.find("[" + sec + "]") == std::string::npos) sections += (sections.empty() ? "[" : ", [") + sec + "]";
    }
    throw ConfigError(fmt::format("scene: unknown key '{}'; the sections are {}, and the tables [[species]], "
                                  "[[species_pairs]] and [polydisperse] (every key: `keys`, docs/scene.md)",
                                  name, sections));
}

// Every leaf of the document must be a known key.
void check_known(const toml::table& tbl, const std::string& prefix) {
    for (const auto& [k, node] : tbl) {
        const std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        if (path == "species" || path == "species_pairs" || path == "polydisperse") continue; // read_mixture()
        if (const auto* sub = node.as_table()) {
            bool is_section = false;
            for (const auto& spec : key_table())
                if (spec.name.starts_with(path + ".")) is_section = true;
            if (!is_section) unknown_key(path);
            check_known(*sub, path);
        } else if (!find_key(path)) {
            unknown_key(path);
        }
    }
}

Value read_value(const KeySpec& spec, const toml::node& node) {
    const std::string where = std::string(spec.name);
    std::ostringstream got;
    node.visit([&](const auto& x) {
        if constexpr (toml::is_table<decltype(x)>) got << "a table";
        else if constexpr (toml::is_array<decltype(x)>) got << "an array";
        else if constexpr (toml::is_string<decltype(x)>) got << '"' << x.get() << '"';
        else got << x;
    });
    auto bad_type = [&]() -> Value {
        throw ConfigError(fmt::format("scene: {} must be {} (got {})", where, type_name(spec.type),
                                      got.str()));
    };
    switch (spec.type) {
    case Type::Integer:
        if (auto v = node.as_integer()) return Value{v->get()};
        if (auto v = node.as_floating_point(); v && std::floor(v->get()) == v->get() &&
                                               std::abs(v->get()) < 9.2e18)
            return Value{static_cast<std::int64_t>(v->get())};
        return bad_type();
    case Type::Float:
        if (auto v = node.as_floating_point()) return Value{v->get()};
        if (auto v = node.as_integer()) return Value{static_cast<double>(v->get())};
        return bad_type();
    case Type::Boolean:
        if (auto v = node.as_boolean()) return Value{v->get()};
        return bad_type();
    case Type::String:
        if (auto v = node.as_string()) return Value{v->get()};
        return bad_type();
    }
    return bad_type();
}

void check_range(const KeySpec& spec, const Value& v) {
    if (spec.type == Type::String) {
        if (spec.choices.empty()) {
            if (as_s(v).empty() && !spec.may_be_empty)
                throw ConfigError(fmt::format("scene: {} must not be empty", spec.name));
            return;
        }
        if (std::find(spec.choices.begin(), spec.choices.end(), as_s(v)) == spec.choices.end())
            throw ConfigError(fmt::format("scene: {} must be {} (got \"{}\")", spec.name,
                                          range_text(spec), as_s(v)));
        return;
    }
    if (spec.type == Type::Boolean) return;
    const double x = as_f(v);
    const bool ok = std::isfinite(x) && (spec.lo_open ? x > spec.lo : x >= spec.lo) &&
                    (spec.hi_open ? x < spec.hi : x <= spec.hi);
    if (!ok)
        throw ConfigError(fmt::format("scene: {} must be {} (got {})", spec.name, range_text(spec),
                                      format_value(v)));
}

// --set species[K].FIELD=VALUE: one field of the file's K-th [[species]] (0-based). Setting mass
// drops the species' density and the other way round, so that a sweep can vary either.
void override_species(toml::table& root, const std::string& key, const std::string& text) {
    const auto close = key.find("].");
    toml::array* arr = root.get("species") ? root.get("species")->as_array() : nullptr;
    std::size_t k = 0;
    bool ok = close != std::string::npos && close > 8;
    if (ok) {
        const std::string index = key.substr(8, close - 8);
        ok = !index.empty() && index.find_first_not_of("0123456789") == std::string::npos && index.size() < 4;
        if (ok) k = std::stoul(index);
    }
    const std::string field = ok ? key.substr(close + 2) : std::string();
    if (!ok || (field != "name" && field != "count" && field != "diameter" && field != "mass" && field != "density"))
        throw ConfigError(fmt::format("--set {}: expected species[K].FIELD with K the species' index (0-based) and FIELD "
                                      "one of name, count, diameter, mass, density", key));
    if (!arr || k >= arr->size() || !arr->get(k)->is_table())
        throw ConfigError(fmt::format("--set {}: the scene has {} [[species]]; an override can only change one that "
                                      "the file defines", key, arr ? arr->size() : 0));
    toml::table& t = *arr->get(k)->as_table();
    if (field == "mass") t.erase("density");
    if (field == "density") t.erase("mass");
    toml::table doc;
    try {
        doc = toml::parse("v = " + text);
    } catch (const toml::parse_error&) {
        t.insert_or_assign(field, text); // a bare word is a string
        return;
    }
    doc.get("v")->visit([&](const auto& node) { t.insert_or_assign(field, node); });
}

void apply_override(toml::table& root, const std::string& assignment,
                    std::vector<std::pair<std::string, std::string>>& record) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        throw ConfigError(fmt::format("--set: expected KEY=VALUE (got '{}')", assignment));
    if (assignment.find_first_of("\n\r") != std::string::npos) // TOML would read one line and drop the rest
        throw ConfigError(fmt::format("--set {}: a value holds a line break; give one KEY=VALUE per --set",
                                      assignment.substr(0, eq)));
    auto trim = [](std::string t) {
        const auto a = t.find_first_not_of(" \t"), b = t.find_last_not_of(" \t");
        return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
    };
    const std::string key = trim(assignment.substr(0, eq));
    const std::string text = trim(assignment.substr(eq + 1));
    if (key.empty()) throw ConfigError(fmt::format("--set: expected KEY=VALUE (got '{}')", assignment));
    if (key.starts_with("species[")) {
        override_species(root, key, text);
        record.emplace_back(key, text);
        return;
    }
    const bool poly = key.starts_with("polydisperse.") && key.find('.', 13) == std::string::npos && key.size() > 13;
    if (!poly && !find_key(key)) unknown_key(key); // [polydisperse] checks its own keys (expand_polydisperse)
    record.emplace_back(key, text);
    if (text.empty()) { // KEY= unsets the key: its default (or its derived value) applies, as if the file lacked it
        toml::table* at = &root;
        std::string_view path = key;
        for (auto dot = path.find('.'); at && dot != std::string_view::npos; dot = path.find('.')) {
            auto* sub = at->get(path.substr(0, dot));
            at = sub ? sub->as_table() : nullptr;
            path.remove_prefix(dot + 1);
        }
        if (at) at->erase(path);
        return;
    }
    // Walk/create the sections, then set the leaf.
    toml::table* tbl = &root;
    std::string_view rest = key;
    for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
        const std::string section(rest.substr(0, dot));
        auto* sub = tbl->get(section);
        if (!sub) sub = &tbl->insert(section, toml::table{}).first->second;
        if (!sub->is_table())
            throw ConfigError(fmt::format("--set {}: '{}' is not a section", key, section));
        tbl = sub->as_table();
        rest.remove_prefix(dot + 1);
    }
    const std::string leaf(rest);
    toml::table doc;
    try {
        doc = toml::parse("v = " + text);
    } catch (const toml::parse_error&) {
        tbl->insert_or_assign(leaf, text); // a bare word is a string
        return;
    }
    doc.get("v")->visit([&](const auto& node) { tbl->insert_or_assign(leaf, node); });
}

// [[species_pairs]]: per unordered pair of species (named by `species = ["a", "b"]`), the normal
// restitution and the Coulomb friction (either or both); pairs not listed, and what a listed pair
// leaves out, keep contact.restitution and contact.friction.
void read_species_pairs(const toml::table& root, Scene& s) {
    const std::size_t k = s.species.size();
    s.pair_restitution.assign(k * (k + 1) / 2, s.contact.restitution);
    s.pair_friction.assign(k * (k + 1) / 2, s.contact.friction);
    const toml::node* node = root.get("species_pairs");
    if (!node) return;
    const toml::array* arr = node->as_array();
    if (!arr || !arr->is_array_of_tables())
        throw ConfigError("scene: species_pairs must be an array of tables ([[species_pairs]] with species = [\"a\", "
                          "\"b\"] and restitution and/or friction)");
    std::vector<char> seen(s.pair_restitution.size(), 0);
    for (std::size_t q = 0; q < arr->size(); ++q) {
        const toml::table& t = *arr->get(q)->as_table();
        const std::string where = fmt::format("species_pairs[{}]", q);
        for (const auto& [key, value] : t)
            if (key.str() != "species" && key.str() != "restitution" && key.str() != "friction")
                throw ConfigError(fmt::format("scene: unknown key '{}.{}'; a species pair has species = [\"a\", \"b\"], "
                                              "restitution and friction", where, key.str()));
        const toml::array* names = t.get("species") ? t.get("species")->as_array() : nullptr;
        if (!names || names->size() != 2 || !names->get(0)->is_string() || !names->get(1)->is_string())
            throw ConfigError(fmt::format("scene: {}.species must be two species names, e.g. [\"small\", \"large\"]",
                                          where));
        int idx[2];
        for (int e = 0; e < 2; ++e) {
            const std::string name = names->get(static_cast<std::size_t>(e))->value_or(std::string());
            idx[e] = -1;
            for (std::size_t m = 0; m < k; ++m)
                if (s.species[m].name == name) idx[e] = static_cast<int>(m);
            if (idx[e] < 0) {
                std::string known;
                for (const auto& sp : s.species) known += (known.empty() ? "'" : ", '") + sp.name + "'";
                throw ConfigError(fmt::format("scene: {}.species names '{}', which is not a species (they are {})",
                                              where, name, known));
            }
        }
        auto number = [&](const char* key) -> std::optional<double> {
            const toml::node* v = t.get(key);
            if (!v) return std::nullopt;
            if (auto d = v->value_exact<double>()) return d;
            if (auto i = v->value_exact<std::int64_t>()) return static_cast<double>(*i);
            throw ConfigError(fmt::format("scene: {}.{} must be a number", where, key));
        };
        const auto e = number("restitution"), mu = number("friction");
        if (!e && !mu)
            throw ConfigError(fmt::format("scene: {} gives neither restitution (in (0, 1]) nor friction (in [0, 10]); "
                                          "give one or both", where));
        if (e && s.is_viscoelastic())
            throw ConfigError(fmt::format("scene: {}.restitution with contact.model = \"viscoelastic\": each pair's "
                                          "restitution e(g_n) follows from the material (viscoelastic.*) and the "
                                          "pair's sizes and masses (docs/theory.md 11.7); remove it", where));
        if (e && !(*e > 0.0 && *e <= 1.0))
            throw ConfigError(fmt::format("scene: {}.restitution = {} is outside (0, 1]", where, format_double(*e)));
        if (mu && !(*mu >= 0.0 && *mu <= 10.0))
            throw ConfigError(fmt::format("scene: {}.friction = {} is outside [0, 10]", where, format_double(*mu)));
        const std::size_t p = theory::mixture_pair(idx[0], idx[1], static_cast<int>(k));
        if (seen[p])
            throw ConfigError(fmt::format("scene: {} repeats the pair '{}'-'{}'", where, s.species[idx[0]].name,
                                          s.species[idx[1]].name));
        seen[p] = 1;
        if (e) s.pair_restitution[p] = *e;
        if (mu) s.pair_friction[p] = *mu;
    }
}

// [[species]] (theory.md 11): an array of tables, each with count, diameter and mass or density
// (and an optional name). Read here rather than through the key table: the table's keys are
// single values. With species, particles.count, .diameter and .mass are the mixture's total and
// the reference species' values and may not be given.
void read_species(const toml::table& root, Scene& s) {
    const toml::node* node = root.get("species");
    if (!node) {
        if (root.get("species_pairs"))
            throw ConfigError("scene: [[species_pairs]] without [[species]]: pair properties need a mixture");
        return;
    }
    const toml::array* arr = node->as_array();
    if (!arr || !arr->is_array_of_tables())
        throw ConfigError("scene: species must be an array of tables ([[species]] with count, diameter and mass or "
                          "density in each)");
    if (arr->size() < 2)
        throw ConfigError(fmt::format("scene: [[species]] lists {} species; a mixture needs at least 2 (one species: "
                                      "use particles.count, particles.diameter and particles.mass)", arr->size()));
    if (arr->size() > 16)
        throw ConfigError(fmt::format("scene: [[species]] lists {} species; at most 16 are supported", arr->size()));
    for (const char* key : {"particles.count", "particles.diameter", "particles.mass"})
        if (root.at_path(key).node())
            throw ConfigError(fmt::format("scene: {} is given together with [[species]]; with species each gives its "
                                          "own count, diameter and mass (particles.* then hold the total and the "
                                          "reference species' values): remove {}", key, key));
    std::int64_t total = 0;
    for (std::size_t k = 0; k < arr->size(); ++k) {
        const toml::table& t = *arr->get(k)->as_table();
        const std::string where = fmt::format("species[{}]", k);
        for (const auto& [key, value] : t) {
            const std::string_view name = key.str();
            if (name != "name" && name != "count" && name != "diameter" && name != "mass" && name != "density")
                throw ConfigError(fmt::format("scene: unknown key '{}.{}'; a species has name, count, diameter and mass "
                                              "or density", where, name));
        }
        auto number = [&](const char* key) -> std::optional<double> {
            const toml::node* v = t.get(key);
            if (!v) return std::nullopt;
            if (auto i = v->value_exact<std::int64_t>()) return static_cast<double>(*i);
            if (auto d = v->value_exact<double>()) return *d;
            throw ConfigError(fmt::format("scene: {}.{} must be a number", where, key));
        };
        Species sp;
        sp.name = k == 0 ? "0" : std::to_string(k);
        if (const toml::node* v = t.get("name")) {
            const auto str = v->value_exact<std::string>();
            // Control characters (NUL, line breaks: issue 34, the export then wrote them) are refused too.
            const bool control = str && std::any_of(str->begin(), str->end(), [](char c) {
                                     return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
                                 });
            if (!str || str->empty() || str->size() > 32 || str->find_first_of(" \t/\"") != std::string::npos || control)
                throw ConfigError(fmt::format("scene: {}.name must be a non-empty string of at most 32 characters "
                                              "without spaces, '/', quotes or control characters", where));
            sp.name = *str;
        }
        const toml::node* cnode = t.get("count");
        const auto count = cnode ? cnode->value_exact<std::int64_t>() : std::nullopt;
        if (!count)
            throw ConfigError(fmt::format("scene: {}.count must be given as an integer (the number of spheres of this "
                                          "species)", where));
        if (*count < 1 || *count > 100000000)
            throw ConfigError(fmt::format("scene: {}.count must be in [1, 1e8] (got {})", where, *count));
        sp.count = *count;
        const auto d = number("diameter");
        if (!d) throw ConfigError(fmt::format("scene: {}.diameter must be given (m)", where));
        if (!(*d > 0.0 && std::isfinite(*d)))
            throw ConfigError(fmt::format("scene: {}.diameter must be in (0, inf) m (got {})", where, format_double(*d)));
        sp.diameter = *d;
        const auto m = number("mass"), rho = number("density");
        if (m.has_value() == rho.has_value())
            throw ConfigError(fmt::format("scene: {} needs exactly one of mass (kg) and density (kg/m^3, mass = density "
                                          "pi d^3/6)", where));
        if (m && !(*m > 0.0 && std::isfinite(*m)))
            throw ConfigError(fmt::format("scene: {}.mass must be in (0, inf) kg (got {})", where, format_double(*m)));
        if (rho && !(*rho > 0.0 && std::isfinite(*rho)))
            throw ConfigError(fmt::format("scene: {}.density must be in (0, inf) kg/m^3 (got {})", where,
                                          format_double(*rho)));
        sp.mass = m ? *m : *rho * std::numbers::pi * sp.diameter * sp.diameter * sp.diameter / 6.0;
        for (std::size_t q = 0; q < s.species.size(); ++q) {
            const Species& o = s.species[q];
            if (o.name == sp.name)
                throw ConfigError(fmt::format("scene: species[{}] and species[{}] are both named '{}'", q, k, sp.name));
            if (o.diameter == sp.diameter && o.mass == sp.mass)
                throw ConfigError(fmt::format("scene: species[{}] and species[{}] have the same diameter ({} m) and mass "
                                              "({} kg): they are one species; merge them into one count",
                                              q, k, format_double(sp.diameter), format_double(sp.mass)));
        }
        total += sp.count;
        s.species.push_back(sp);
    }
    if (total > 100000000)
        throw ConfigError(fmt::format("scene: the species' counts add up to {}; at most 1e8 spheres", total));
    // Mixtures are smooth spheres unless friction is asked for (contact.friction or a pair's), so
    // contact.friction defaults to 0 there (before the pairs take it as their default), and the
    // observers that assume one mass are off unless asked for (then validate_cross refuses them
    // by name); the velocity distributions are per species.
    if (!root.at_path("contact.friction").node()) s.contact.friction = 0.0;
    read_species_pairs(root, s);
    s.particles.count = total;
    s.particles.diameter = s.species[0].diameter;
    s.particles.mass = s.species[0].mass;
    for (const auto& [key, flag] : {std::pair{"observers.structure", &s.observers.structure},
                                    std::pair{"observers.correlations", &s.observers.correlations},
                                    std::pair{"observers.velocity_tails", &s.observers.velocity_tails}})
        if (!root.at_path(key).node()) *flag = false;
}

// [polydisperse]: a size distribution split into `classes` species of equal count (docs/scene.md):
// class k holds the spheres between the distribution's quantiles k/K and (k + 1)/K and has the
// diameter of the quantile (k + 1/2)/K, all of one material density. Lognormal: ln d normal with
// the given number-mean diameter and relative standard deviation `width` (sigma^2 = ln(1 + w^2)); uniform:
// d uniform in mean (1 -+ width). The classes become [[species]] tables, so everything downstream
// (validation, the resolved scene, the engines) sees an ordinary mixture.
toml::table expand_polydisperse(const toml::table& root) {
    const toml::table* t = root.get("polydisperse")->as_table();
    if (!t) throw ConfigError("scene: polydisperse must be a table ([polydisperse] with count, mean_diameter, width, ...)");
    if (root.get("species"))
        throw ConfigError("scene: [polydisperse] and [[species]] are both given; give one (the distribution's classes "
                          "are species)");
    for (const auto& [key, value] : *t) {
        const std::string_view k = key.str();
        if (k != "count" && k != "distribution" && k != "mean_diameter" && k != "width" && k != "classes" &&
            k != "density")
            throw ConfigError(fmt::format("scene: unknown key 'polydisperse.{}'; [polydisperse] has count, distribution, "
                                          "mean_diameter, width, classes and density", k));
    }
    auto number = [&](const char* key, double lo, double hi, const char* range) {
        const toml::node* v = t->get(key);
        std::optional<double> x;
        if (v && v->value_exact<double>()) x = *v->value_exact<double>();
        else if (v && v->value_exact<std::int64_t>()) x = static_cast<double>(*v->value_exact<std::int64_t>());
        if (!x || !(*x > lo && *x <= hi))
            throw ConfigError(fmt::format("scene: polydisperse.{} must be given in {}{}", key, range,
                                          x ? fmt::format(" (got {})", format_double(*x)) : std::string()));
        return *x;
    };
    auto integer = [&](const char* key, std::int64_t lo, std::int64_t hi, std::int64_t fallback) {
        const toml::node* v = t->get(key);
        if (!v) return fallback;
        const auto x = v->value_exact<std::int64_t>();
        if (!x || *x < lo || *x > hi)
            throw ConfigError(fmt::format("scene: polydisperse.{} must be an integer in [{}, {}]", key, lo, hi));
        return *x;
    };
    const std::string kind = t->get("distribution") ? t->get("distribution")->value_or(std::string()) : "lognormal";
    if (kind != "lognormal" && kind != "uniform")
        throw ConfigError(fmt::format("scene: polydisperse.distribution must be \"lognormal\" or \"uniform\" (got \"{}\")",
                                      kind));
    const std::int64_t classes = integer("classes", 2, 16, 8);
    const std::int64_t count = integer("count", classes, 100000000, -1);
    if (count < 0) throw ConfigError("scene: polydisperse.count must be given (the number of spheres)");
    const double mean = number("mean_diameter", 0.0, kInf, "(0, inf) m");
    const double width = kind == "uniform" ? number("width", 0.0, 0.99, "(0, 0.99] (half-width over mean)")
                                           : number("width", 0.0, 2.0, "(0, 2] (relative standard deviation)");
    const double density = number("density", 0.0, kInf, "(0, inf) kg/m^3");
    auto quantile = [&](double q) { // the diameter below which a fraction q of the spheres lie
        if (kind == "uniform") return mean * (1.0 - width + 2.0 * width * q);
        double lo = -40.0, hi = 40.0; // the standard normal's quantile, by bisection
        for (int k = 0; k < 200; ++k) {
            const double mid = 0.5 * (lo + hi);
            (0.5 * std::erfc(-mid / std::sqrt(2.0)) < q ? lo : hi) = mid;
        }
        const double s2 = std::log1p(width * width);
        return mean * std::exp(std::sqrt(s2) * 0.5 * (lo + hi) - 0.5 * s2);
    };
    toml::table out = root;
    out.erase("polydisperse");
    toml::array species;
    for (std::int64_t k = 0; k < classes; ++k) {
        toml::table sp;
        sp.insert("name", fmt::format("d{}", k));
        sp.insert("count", count / classes + (k < count % classes ? 1 : 0));
        sp.insert("diameter", quantile((static_cast<double>(k) + 0.5) / static_cast<double>(classes)));
        sp.insert("density", density);
        species.push_back(std::move(sp));
    }
    out.insert("species", std::move(species));
    return out;
}

void read_mixture(const toml::table& root, Scene& s) {
    if (root.get("polydisperse")) {
        read_species(expand_polydisperse(root), s);
        return;
    }
    read_species(root, s);
}

/// The mixture's species in SI (number densities in the scene's box).
std::vector<theory::MixtureSpecies> mixture_in_box(const Scene& s, double box_side) {
    std::vector<theory::MixtureSpecies> out;
    const double v = box_side * box_side * box_side;
    for (const auto& sp : s.species) out.push_back({static_cast<double>(sp.count) / v, sp.diameter, sp.mass});
    return out;
}

void derive_mixture(Scene& s) {
    auto& d = s.derived;
    double volume = 0.0;
    d.max_diameter = 0.0;
    for (const auto& sp : s.species) {
        volume += static_cast<double>(sp.count) * std::numbers::pi * sp.diameter * sp.diameter * sp.diameter / 6.0;
        d.max_diameter = std::max(d.max_diameter, sp.diameter);
    }
    const double nu = s.box.solid_fraction, e = s.contact.restitution;
    d.box_side = std::cbrt(volume / nu);
    d.number_density = static_cast<double>(s.particles.count) / (d.box_side * d.box_side * d.box_side);
    d.temperature0 = s.particles.mass * s.initial.velocity_std * s.initial.velocity_std;
    const auto mix = mixture_in_box(s, d.box_side);
    d.chi = theory::bmcsl_contact(mix, 0, 0);
    d.enskog_rate = theory::mixture_collision_rate(mix, d.temperature0);
    d.mean_free_time = 1.0 / d.enskog_rate;
    double zeta;
    if (s.rough()) { // Walton's rule per pair (theory.md 11.6): the HCS of all the temperatures
        const theory::MixtureCooling rough(mix, s.pair_restitution, s.pair_friction,
                                                s.contact.tangential_restitution);
        const auto hcs = rough.hcs(d.temperature0);
        d.temperature_ratio = mix.size() == 2 ? hcs.ratio.tr[1] : 0.0;
        d.rotation_ratio.resize(mix.size());
        for (std::size_t k = 0; k < mix.size(); ++k) d.rotation_ratio[k] = hcs.ratio.rot[k] / hcs.ratio.tr[k];
        // The mixture temperature T = sum x_k T_k at T0: zeta is homogeneous of degree 1/2.
        double t_mix = 0.0;
        for (std::size_t k = 0; k < mix.size(); ++k)
            t_mix += static_cast<double>(s.species[k].count) / static_cast<double>(s.particles.count) * hcs.ratio.tr[k];
        zeta = hcs.cooling_rate / std::sqrt(t_mix);
    } else {
        try {
            d.temperature_ratio = mix.size() == 2 ? theory::hcs_temperature_ratio(mix, s.pair_restitution) : 0.0;
            zeta = theory::mixture_hcs_cooling_rate(mix, s.pair_restitution, d.temperature0);
        } catch (const std::runtime_error&) {
            // Sizes or masses so far apart that the Garzo-Dufty ratio has no root in [1e-6, 1e6] (issue
            // 34: species[1].diameter = 1e-6 beside 1 mm spheres, or mass = 1e30, ended with exit 1).
            std::string what;
            for (std::size_t k = 0; k < s.species.size(); ++k)
                what += fmt::format("{}species[{}] ('{}'): diameter = {} m, mass = {} kg", k ? "; " : "", k,
                                    s.species[k].name, format_double(s.species[k].diameter),
                                    format_double(s.species[k].mass));
            throw ConfigError(fmt::format(
                "scene: the species' sizes and masses ({}) are beyond what the mixture's kinetic theory can follow: "
                "the HCS temperature ratio has no root in [1e-6, 1e6] (Garzo-Dufty, docs/theory.md 11.3); bring "
                "species[K].diameter and species[K].mass (or density) closer together", what));
        }
    }
    d.haff_tau = zeta > 0.0 ? 2.0 / zeta : kInf;
    d.haff_tau_sonine = d.haff_tau; // no Sonine correction for mixtures here
    d.sonine_a2 = 0.0;
    // The shear mode's L_c of equal spheres of the number-mean diameter (an estimate).
    double mean_d = 0.0;
    for (const auto& sp : s.species) mean_d += static_cast<double>(sp.count) * sp.diameter;
    mean_d /= static_cast<double>(s.particles.count);
    d.critical_box_size = theory::critical_box_size(nu, e) * mean_d;
}

// Viscoelastic mixtures (theory.md 11.7): each pair's beta_ij from the Hertz contact of radii R_i,
// R_j and reduced mass m_ij with the material's dissipation time A (derived, or given, for the
// reference pair), and the cooling at the start from each pair's e(g_n) (no HCS: e -> 1).
void derive_viscoelastic_mixture(Scene& s) {
    auto& d = s.derived;
    const auto& ve = s.viscoelastic;
    d.pair_viscoelastic_beta.clear();
    d.pair_viscoelastic_rho_over_mass.clear();
    for (std::size_t i = 0; i < s.species.size(); ++i)
        for (std::size_t j = i; j < s.species.size(); ++j) {
            const Species &a = s.species[i], &b = s.species[j];
            const double mr = a.mass * b.mass / (a.mass + b.mass);
            const double rr = 0.25 * a.diameter * b.diameter / (0.5 * (a.diameter + b.diameter));
            const double rho = 2.0 * ve.young_modulus * std::sqrt(rr) / (3.0 * (1.0 - ve.poisson_ratio * ve.poisson_ratio));
            d.pair_viscoelastic_rho_over_mass.push_back(rho / mr);
            d.pair_viscoelastic_beta.push_back(d.dissipation_time * std::pow(rho / mr, 0.4));
        }
    const auto mix = mixture_in_box(s, d.box_side);
    const auto th = theory::MixtureCooling::viscoelastic(mix, d.pair_viscoelastic_beta);
    const std::vector<double> t0(mix.size(), d.temperature0);
    const auto rates = th.rates({t0, std::vector<double>(mix.size(), 0.0)});
    double loss = 0.0;
    for (std::size_t k = 0; k < mix.size(); ++k)
        loss -= static_cast<double>(s.species[k].count) * rates.tr[k];
    const double zeta = loss / (static_cast<double>(s.particles.count) * d.temperature0);
    d.haff_tau = d.haff_tau_sonine = zeta > 0.0 ? 2.0 / zeta : kInf;
    d.temperature_ratio = std::numeric_limits<double>::quiet_NaN(); // no HCS
}

void derive(Scene& s) {
    auto& d = s.derived;
    const double N = static_cast<double>(s.particles.count);
    const double sigma = s.particles.diameter, m = s.particles.mass;
    const double nu = s.box.solid_fraction, e = s.contact.restitution;
    d.box_side = std::cbrt(N * std::numbers::pi * sigma * sigma * sigma / (6.0 * nu));
    d.number_density = N / (d.box_side * d.box_side * d.box_side);
    d.temperature0 = m * s.initial.velocity_std * s.initial.velocity_std;
    d.chi = theory::chi_cs(nu);
    d.enskog_rate = theory::enskog_rate(nu, sigma, m, d.temperature0);
    d.mean_free_time = 1.0 / d.enskog_rate;
    d.haff_tau = theory::haff_tau(nu, e, sigma, m, d.temperature0);
    d.haff_tau_sonine = theory::haff_tau_sonine(nu, e, sigma, m, d.temperature0);
    d.sonine_a2 = theory::sonine_a2(e);
    d.critical_box_size = theory::critical_box_size(nu, e) * sigma;
    if (s.is_mixture()) derive_mixture(s);

    if (s.is_viscoelastic()) {
        // theory.md 9: e depends on q = A (rho/m_eff)^{2/5} v^{1/5} only.
        const auto& ve = s.viscoelastic;
        const auto& table = analysis::ViscoelasticRestitution::get();
        d.viscoelastic_rho_over_mass = analysis::hertz_rho_over_mass(ve.young_modulus, ve.poisson_ratio, sigma, m);
        d.reference_speed = ve.reference_speed ? *ve.reference_speed : std::sqrt(std::numbers::pi) * s.initial.velocity_std;
        const double scale = std::pow(d.viscoelastic_rho_over_mass, 0.4);
        if (ve.dissipation_time) {
            d.dissipation_time = *ve.dissipation_time;
        } else {
            const double target = ve.restitution ? *ve.restitution : e;
            const char* key = ve.restitution ? "viscoelastic.restitution" : "contact.restitution";
            if (target < table.e_min() * 1.01)
                throw ConfigError(fmt::format(
                    "scene: {} = {} is below the lowest restitution of viscoelastic spheres that this toolkit "
                    "resolves ({:.3g}, at q = A (rho/m_eff)^(2/5) v^(1/5) = {}); ask for at least {:.3g}",
                    key, format_double(target), table.e_min(), table.q_max(), table.e_min() * 1.01));
            d.dissipation_time = table.q_of(target) / (scale * std::pow(d.reference_speed, 0.2));
        }
        d.viscoelastic_beta = d.dissipation_time * scale;
        if (s.is_mixture()) derive_viscoelastic_mixture(s);
    }

    if (s.is_driven()) {
        // theory.md 10: dT/dt = 2 m D - zeta(T) T; D from the steady velocity std unless given.
        const auto& th = s.thermostat;
        const double vs = th.velocity_std ? *th.velocity_std : s.initial.velocity_std;
        if (s.is_viscoelastic()) {
            // theory.md 10.7: 2 m D = zeta(T) T with the collision-averaged loss <1 - e^2>(T).
            const double beta = d.viscoelastic_beta;
            d.thermostat_noise = th.noise ? *th.noise : analysis::viscoelastic_driven_noise(nu, sigma, m, beta, m * vs * vs);
            d.thermostat_temperature = analysis::viscoelastic_driven_temperature(nu, sigma, m, beta, d.thermostat_noise);
        } else if (s.rough()) {
            // Walton's rule, kicks on the translations only (theory.md 10.6): T_rot is steady at the
            // driven ratio R (b(R) = 0), and T_tr where the noise balances the loss a(R).
            const theory::WaltonCooling walton(e, s.contact.friction, s.contact.tangential_restitution);
            d.thermostat_ratio = walton.driven_ratio();
            if (!std::isfinite(d.thermostat_ratio))
                throw ConfigError(fmt::format(
                    "scene: thermostat.kind = \"white_noise\" with contact.friction = {} and "
                    "contact.tangential_restitution = {}: the collisions feed rotation at every T_rot/T_tr, so the "
                    "driven gas has no steady state (theory.md 10.6)",
                    format_double(s.contact.friction), format_double(s.contact.tangential_restitution)));
            const double loss = walton.a(d.thermostat_ratio);
            if (!(loss > 0.0) && !th.noise)
                throw ConfigError("scene: these rough spheres lose no translational energy at their driven T_rot/T_tr, "
                                  "so the driven gas heats for ever and thermostat.velocity_std cannot set the noise; "
                                  "give thermostat.noise (m^2/s^3)");
            d.thermostat_noise = th.noise ? *th.noise : theory::driven_noise_for_loss(nu, loss, sigma, m, m * vs * vs);
            d.thermostat_temperature = theory::driven_temperature_for_loss(nu, loss, sigma, m, d.thermostat_noise);
        } else {
            d.thermostat_noise = th.noise ? *th.noise : theory::driven_noise(nu, e, sigma, m, m * vs * vs);
            d.thermostat_temperature = theory::driven_temperature(nu, e, sigma, m, d.thermostat_noise);
        }
        const double t_kick = std::isfinite(d.thermostat_temperature) ? d.thermostat_temperature : d.temperature0;
        d.thermostat_kick_rate = (th.kicks_per_collision ? *th.kicks_per_collision : 10.0) *
                                 theory::enskog_rate(nu, sigma, m, t_kick);
    }

    if (s.is_sheared()) {
        // theory.md 12: the steady T and eta of uniform shear flow, T = T* m sigma^2 gamma^2 and
        // eta = eta_gamma m gamma/sigma, at two levels of kinetic theory (shear_flow.hpp).
        const double g = s.shear.rate;
        const auto grad = analysis::usf_enskog_grad(nu, e);
        const auto ns = analysis::usf_enskog_ns(nu, e);
        d.shear_temperature = grad.temperature * m * sigma * sigma * g * g;
        d.shear_viscosity = grad.viscosity_rate * m * g / sigma;
        d.shear_temperature_ns = ns.temperature * m * sigma * sigma * g * g;
        d.shear_viscosity_ns = ns.viscosity_rate * m * g / sigma;
        if (s.rough()) // the theories are of smooth spheres
            d.shear_temperature = d.shear_viscosity = d.shear_temperature_ns = d.shear_viscosity_ns =
                std::numeric_limits<double>::quiet_NaN();
    }

    // Hertz contact of two identical spheres (theory.md 5.2) at the match velocity.
    const double m_red = 0.5 * m, r_red = 0.25 * sigma;
    const double e_star =
        s.softdem.young_modulus / (2.0 * (1.0 - s.softdem.poisson_ratio * s.softdem.poisson_ratio));
    const double v = s.softdem.match_velocity;
    d.hertz_max_overlap =
        std::pow(15.0 * m_red * v * v / (16.0 * e_star * std::sqrt(r_red)), 0.4);
    d.hertz_contact_time = 2.943 * d.hertz_max_overlap / v;
    if (s.softdem.loading_stiffness) {
        d.loading_stiffness = *s.softdem.loading_stiffness;
    } else if (s.softdem.match == "overlap") {
        d.loading_stiffness = m_red * v * v / (d.hertz_max_overlap * d.hertz_max_overlap);
    } else {
        const double w = std::numbers::pi / d.hertz_contact_time;
        d.loading_stiffness = m_red * w * w;
    }
    d.unloading_stiffness = d.loading_stiffness / (e * e);
    d.tangential_stiffness = s.softdem.tangential_stiffness_ratio * d.loading_stiffness;
    d.contact_duration = 0.5 * std::numbers::pi * (1.0 + e) * std::sqrt(m_red / d.loading_stiffness);
    if (s.is_viscoelastic()) {
        // softdem's viscoelastic Hertz contact (theory.md 9): the elastic contact lasts
        // 3.2181 (rho/m_eff)^{-2/5} v^{-1/5}, shortest for the fastest impacts; the step resolves
        // one at 6 velocity_std (exp(-9) = 1e-4 of the initial gas's collisions are faster).
        d.contact_duration = 3.2181 * std::pow(d.viscoelastic_rho_over_mass, -0.4) *
                             std::pow(6.0 * s.initial.velocity_std, -0.2);
    }
    if (s.is_mixture()) {
        // Each pair of species (theory.md 11.5): the Hertz contact of spheres of radii R_i, R_j
        // (R* = R_i R_j/(R_i + R_j), m* = m_ij) at the match velocity, matched by the same rule;
        // a given K1 applies to every pair. The step resolves the shortest contact.
        d.pair_loading_stiffness.clear();
        d.pair_contact_duration.clear();
        d.contact_duration = kInf;
        for (std::size_t i = 0; i < s.species.size(); ++i)
            for (std::size_t j = i; j < s.species.size(); ++j) {
                const Species &a = s.species[i], &b = s.species[j];
                const double mr = a.mass * b.mass / (a.mass + b.mass);
                const double rr = 0.25 * a.diameter * b.diameter / (0.5 * (a.diameter + b.diameter));
                const double dmax = std::pow(15.0 * mr * v * v / (16.0 * e_star * std::sqrt(rr)), 0.4);
                double k1;
                if (s.softdem.loading_stiffness) {
                    k1 = *s.softdem.loading_stiffness;
                } else if (s.softdem.match == "overlap") {
                    k1 = mr * v * v / (dmax * dmax);
                } else {
                    const double w = std::numbers::pi / (2.943 * dmax / v);
                    k1 = mr * w * w;
                }
                const double eij = s.pair_restitution[d.pair_loading_stiffness.size()];
                const double tc = 0.5 * std::numbers::pi * (1.0 + eij) * std::sqrt(mr / k1);
                d.pair_loading_stiffness.push_back(k1);
                d.pair_contact_duration.push_back(tc);
                d.contact_duration = std::min(d.contact_duration, tc);
            }
    }
    if (s.is_mixture() && s.is_viscoelastic()) {
        // softdem's viscoelastic pairs (theory.md 11.7): each pair's Hertz contact at 6 velocity_std, as
        // for equal spheres above; the step resolves the shortest.
        d.contact_duration = kInf;
        for (std::size_t p = 0; p < d.pair_contact_duration.size(); ++p) {
            d.pair_contact_duration[p] = 3.2181 * std::pow(d.pair_viscoelastic_rho_over_mass[p], -0.4) *
                                         std::pow(6.0 * s.initial.velocity_std, -0.2);
            d.contact_duration = std::min(d.contact_duration, d.pair_contact_duration[p]);
        }
    }
    d.time_step = s.softdem.dt ? *s.softdem.dt : d.contact_duration / 50.0;
    d.collisions_in_contact = d.contact_duration * d.enskog_rate;
}

// What a mixture ([[species]]) supports in this version (theory.md 11, decisions.md 40): smooth
// or rough (Walton / Cundall-Strack) constant-e spheres in both engines, edmd with or without TC,
// cooling freely.
void validate_mixture(const Scene& s) {
    if (!s.is_mixture()) return;
    auto refuse = [](std::string_view key, std::string value, std::string_view what) {
        throw ConfigError(fmt::format("scene: {} = {} with [[species]]: {} is not available for mixtures (they are "
                                      "smooth or rough constant-e spheres cooling freely); {}",
                                      key, value, what, "remove it or set it to its default"));
    };
    if (s.is_viscoelastic() && s.rough())
        refuse("contact.model", "\"viscoelastic\" with friction", "velocity-dependent restitution of rough spheres");
    if (s.is_driven()) refuse("thermostat.kind", "\"" + s.thermostat.kind + "\"", "the white-noise thermostat");
    if (s.edmd.elastic_below > 0.0)
        refuse("edmd.elastic_below", format_double(s.edmd.elastic_below), "the elastic-below guard (use edmd.tc)");
    for (const auto& [key, on] : {std::pair{"observers.structure", s.observers.structure},
                                  std::pair{"observers.correlations", s.observers.correlations},
                                  std::pair{"observers.velocity_tails", s.observers.velocity_tails}})
        if (on) refuse(key, "true", "this observer (it assumes one mass; the species observers replace it)");
}

// What uniform shear flow supports in this version (theory.md 12, decisions.md 42): smooth or rough
// constant-e spheres of one size, without a thermostat, in both engines.
void validate_shear(const Scene& s) {
    if (!s.is_sheared()) {
        if (s.shear.average_from)
            throw ConfigError("scene: shear.average_from is set but shear.rate = 0; it applies only to sheared runs");
        return;
    }
    auto refuse = [&](std::string_view key, std::string value, std::string_view what) {
        throw ConfigError(fmt::format("scene: {} = {} with shear.rate = {} 1/s: {} is not available under shear "
                                      "(sheared runs are smooth or rough constant-e spheres of one size); remove it "
                                      "or set it to its default",
                                      key, value, format_double(s.shear.rate), what));
    };
    if (s.is_mixture()) refuse("[[species]]", fmt::format("{} species", s.species.size()), "a mixture");
    if (s.is_driven()) refuse("thermostat.kind", "\"" + s.thermostat.kind + "\"", "a thermostat (the shear drives the gas)");
    if (s.is_viscoelastic()) refuse("contact.model", "\"viscoelastic\"", "velocity-dependent restitution");
    if (s.edmd.elastic_below > 0.0)
        refuse("edmd.elastic_below", format_double(s.edmd.elastic_below), "the elastic-below guard (use edmd.tc)");
    for (const auto& [key, on] : {std::pair{"observers.structure", s.observers.structure},
                                  std::pair{"observers.correlations", s.observers.correlations},
                                  std::pair{"observers.velocity_tails", s.observers.velocity_tails}})
        if (on) refuse(key, "true", "this observer (it assumes a homogeneous, unsheared gas)");
    if (s.run.energy_ratio > 0.0)
        throw ConfigError(fmt::format("scene: run.energy_ratio = {} with shear.rate = {} 1/s: a sheared gas heats or "
                                      "cools to a steady state, not down to a ratio; use run.duration or "
                                      "run.collisions_per_particle",
                                      format_double(s.run.energy_ratio), format_double(s.shear.rate)));
    if (s.shear.average_from && *s.shear.average_from >= s.run.duration && s.run.collisions_per_particle <= 0)
        throw ConfigError(fmt::format("scene: shear.average_from = {} s is not before the end of the run (run.duration = "
                                      "{} s): nothing would be averaged",
                                      format_double(*s.shear.average_from), format_double(s.run.duration)));
}

void validate_cross(const Scene& s) {
    validate_mixture(s);
    validate_shear(s);
    const auto& ve = s.viscoelastic;
    if (!s.is_viscoelastic()) {
        for (const auto& [key, set] : {std::pair{"viscoelastic.dissipation_time", ve.dissipation_time.has_value()},
                                       std::pair{"viscoelastic.restitution", ve.restitution.has_value()},
                                       std::pair{"viscoelastic.reference_speed", ve.reference_speed.has_value()}})
            if (set)
                throw ConfigError(fmt::format("scene: {} is set but contact.model = \"{}\"; it applies only to "
                                              "contact.model = \"viscoelastic\"", key, s.contact.model));
    } else if (ve.dissipation_time && ve.restitution) {
        throw ConfigError("scene: viscoelastic.dissipation_time and viscoelastic.restitution both given; give one "
                          "(A directly, or the restitution at viscoelastic.reference_speed from which A follows)");
    }
    const auto& th = s.thermostat;
    if (!s.is_driven()) {
        for (const auto& [key, set] : {std::pair{"thermostat.noise", th.noise.has_value()},
                                       std::pair{"thermostat.velocity_std", th.velocity_std.has_value()},
                                       std::pair{"thermostat.kicks_per_collision", th.kicks_per_collision.has_value()},
                                       std::pair{"thermostat.average_from", th.average_from.has_value()}})
            if (set)
                throw ConfigError(fmt::format("scene: {} is set but thermostat.kind = \"none\"; it applies only to "
                                              "thermostat.kind = \"white_noise\"", key));
    } else {
        if (th.noise && th.velocity_std)
            throw ConfigError("scene: thermostat.noise and thermostat.velocity_std both given; give one (D directly, or "
                              "the steady velocity std from which D follows)");
        if (s.is_viscoelastic() && s.rough())
            throw ConfigError(fmt::format(
                "scene: thermostat.kind = \"white_noise\" with contact.model = \"viscoelastic\" and contact.friction "
                "= {} is not available (no driven theory of rough viscoelastic spheres here); use contact.friction = 0 "
                "or contact.model = \"constant\"", format_double(s.contact.friction)));
        if (s.run.energy_ratio > 0.0)
            throw ConfigError(fmt::format(
                "scene: run.energy_ratio = {} with a thermostat: a driven gas does not cool down to a ratio; use "
                "run.duration or run.collisions_per_particle", format_double(s.run.energy_ratio)));
        if (th.average_from && *th.average_from >= s.run.duration && s.run.collisions_per_particle <= 0)
            throw ConfigError(fmt::format("scene: thermostat.average_from = {} s is not before the end of the run "
                                          "(run.duration = {} s): nothing would be averaged",
                                          format_double(*th.average_from), format_double(s.run.duration)));
        if (s.contact.restitution >= 1.0 && !s.rough() && !th.noise)
            throw ConfigError("scene: a thermostat with contact.restitution = 1 has no steady state (the elastic gas "
                              "heats at the injected rate for ever), so thermostat.velocity_std cannot set the noise; "
                              "give thermostat.noise (m^2/s^3)");
    }
    const auto& ob = s.observers;
    if (!ob.velocity_tails) {
        for (const auto& [key, set] : {std::pair{"observers.tallies_per_sample", ob.tallies_per_sample != 1},
                                       std::pair{"observers.tails_from", ob.tails_from != 0.0}})
            if (set)
                throw ConfigError(fmt::format("scene: {} is set but observers.velocity_tails = false; it applies only "
                                              "to the tails histogram (set observers.velocity_tails = true)", key));
    } else if (ob.tails_from >= s.run.duration && s.run.duration > 0.0 && s.run.collisions_per_particle <= 0 &&
               s.run.energy_ratio <= 0) {
        throw ConfigError(fmt::format("scene: observers.tails_from = {} s is not before the end of the run "
                                      "(run.duration = {} s): the tails histogram would stay empty",
                                      format_double(ob.tails_from), format_double(s.run.duration)));
    }
    const auto mesh = s.observers.correlation_mesh;
    if (mesh != 0 && (mesh < 4 || (mesh & (mesh - 1)) != 0))
        throw ConfigError(fmt::format(
            "scene: observers.correlation_mesh = {} must be 0 (derived) or a power of two from 4 to 256", mesh));
    // Rough spheres dissipate in sliding contacts (and sticking ones with |beta0| < 1) even at
    // e = 1; only smooth elastic spheres keep their energy.
    if (s.run.energy_ratio > 0.0 && s.contact.restitution >= 1.0 && !s.rough())
        throw ConfigError(fmt::format(
            "scene: run.energy_ratio = {} can never be reached with contact.restitution = 1 and "
            "contact.friction = 0 (smooth elastic gas); use run.duration or run.collisions_per_particle",
            format_double(s.run.energy_ratio)));
}

// Every quantity the engines and observers derive from the keys must be a normal double: keys in
// range can still multiply out of it (a diameter of 1e300 m gives an infinite volume, one of
// 5e-324 m a zero one), and a NaN or infinity there used to crash an observer or report "ok"
// with null energies.
void validate_derived(const Scene& s) {
    const Units u = s.units();
    const double N = static_cast<double>(s.particles.count);
    const std::string keys = "particles.diameter, particles.mass, initial.velocity_std, box.solid_fraction";
    auto require = [&](std::string_view what, double v, std::string_view unit) {
        if (std::isnormal(v) && v > 0.0) return;
        throw ConfigError(fmt::format(
            "scene: the derived {} is {} {}, outside the range of double precision ({} give it); hard-sphere "
            "cooling is scale-free, so give particles.diameter, particles.mass and initial.velocity_std in "
            "ordinary SI sizes (here diameter = {} m, mass = {} kg, velocity_std = {} m/s)",
            what, format_double(v), unit, keys, format_double(s.particles.diameter), format_double(s.particles.mass),
            format_double(s.initial.velocity_std)));
    };
    const auto& d = s.derived;
    require("box side", d.box_side, "m");
    require("sphere volume", s.particles.diameter * s.particles.diameter * s.particles.diameter, "m^3");
    require("number density", d.number_density, "m^-3");
    require("initial temperature m v0^2", d.temperature0, "J");
    require("initial kinetic energy", 1.5 * N * d.temperature0, "J");
    require("time unit d/v0", u.time(), "s");
    require("momentum unit m v0", u.momentum(), "kg m/s");
    require("angular-velocity unit v0/d", u.angular_velocity(), "1/s");
    require("force unit m v0^2/d", u.force(), "N");
    require("stiffness unit m v0^2/d^2", u.stiffness(), "N/m");
    require("pressure unit m v0^2/d^3", u.pressure(), "Pa");
    require("pressure scale n T0", d.number_density * d.temperature0, "Pa");
    require("Enskog collision rate", d.enskog_rate, "1/s");
    if (s.is_mixture() && d.box_side < 3.0 * d.max_diameter)
        throw ConfigError(fmt::format("scene: [[species]]: the box side {:.4g} m is less than 3 of the largest diameters "
                                      "({:.4g} m); mixtures need a larger box: more spheres or a lower "
                                      "box.solid_fraction", d.box_side, d.max_diameter));
    require("mean free time", d.mean_free_time, "s");
    if (s.contact.restitution < 1.0) require("Haff time", d.haff_tau, "s");
    if (s.is_driven()) {
        const char* from = s.thermostat.noise ? "thermostat.noise" : "thermostat.velocity_std";
        auto require_driven = [&](std::string_view what, double v, std::string_view unit) {
            if (std::isnormal(v) && v > 0.0) return;
            throw ConfigError(fmt::format("scene: the derived {} is {} {} (from {}); it must be a finite positive "
                                          "number: choose less extreme values",
                                          what, format_double(v), unit, from));
        };
        require_driven("thermostat noise D", d.thermostat_noise, "m^2/s^3");
        require_driven("noise D in units of v0^3/d", d.thermostat_noise * u.time() / (s.initial.velocity_std *
                                                                                      s.initial.velocity_std), "");
        require_driven("kick rate", d.thermostat_kick_rate, "1/s");
        require_driven("kick rate in units of v0/d", d.thermostat_kick_rate * u.time(), "");
        if (s.contact.restitution < 1.0) require_driven("steady temperature", d.thermostat_temperature, "J");
    }
    if (s.initial.angular_velocity_std > 0.0) {
        const double w = s.initial.angular_velocity_std / u.angular_velocity();
        if (!(std::isnormal(w) && w < 1e100))
            throw ConfigError(fmt::format("scene: initial.angular_velocity_std = {} rad/s is {} in units of "
                                          "velocity_std/diameter; it must lie within 1e-300..1e100 of that unit",
                                          format_double(s.initial.angular_velocity_std), format_double(w)));
    }
    if (s.output.first_sample > 0.0 && !std::isnormal(u.to_reduced_time(s.output.first_sample)))
        throw ConfigError(fmt::format("scene: output.first_sample = {} s is {} time units d/v0; it must be a normal "
                                      "double in those units",
                                      format_double(s.output.first_sample),
                                      format_double(u.to_reduced_time(s.output.first_sample))));
    // A first sample beyond the end was replaced silently by a thousandth of the run (issue 34).
    if (s.output.first_sample > 0.0 && s.run.collisions_per_particle <= 0 && s.run.energy_ratio <= 0 &&
        !(s.output.first_sample < s.run.duration))
        throw ConfigError(fmt::format("scene: output.first_sample = {} s is not before the end of the run "
                                      "(run.duration = {} s); give a smaller first sample, or 0 (a hundredth of the mean "
                                      "free time)",
                                      format_double(s.output.first_sample), format_double(s.run.duration)));
    if (!std::isnormal(u.to_reduced_time(s.run.duration)))
        throw ConfigError(fmt::format("scene: run.duration = {} s is {} time units d/v0; it must be a normal double "
                                      "in those units",
                                      format_double(s.run.duration), format_double(u.to_reduced_time(s.run.duration))));
}

// A run's time and energy must stay doubles: after C collisions per particle Haff's law gives
// E/E0 = exp(-C (1 - e^2)/3) and t = tau (exp(C (1 - e^2)/6) - 1) (docs/theory.md), so a deep
// collision-count run leaves the range of double precision (t > 1e308 s) long before it ends;
// such a run used to loop without end. It is refused here with the largest depth this scene can
// reach; the engines also stop cleanly (exit 3) if a run gets there anyway (clustering, rough).
constexpr double kMinEnergyRatio = 1e-280;  // E/E0 at the stop
constexpr double kMinEnergySi = 1e-290;     // J, total kinetic energy at the stop
constexpr double kMaxTime = 1e300;          // s and d/v0 units

void validate_depth(const Scene& s) {
    const double e0 = 1.5 * static_cast<double>(s.particles.count) * s.derived.temperature0; // J
    const double floor_ratio = std::max(kMinEnergyRatio, kMinEnergySi / e0);
    const double t_unit = s.units().time();
    const double t_max = std::min(kMaxTime, kMaxTime * t_unit); // s
    const double tau = s.derived.haff_tau;
    if (s.run.energy_ratio > 0.0) {
        if (s.run.energy_ratio < floor_ratio)
            throw ConfigError(fmt::format(
                "scene: run.energy_ratio = {} is below what double precision can follow for this scene: the "
                "smallest ratio is {:.3g} (E at the stop must stay above {} J and E/E0 above {}; E0 = {:.4g} J)",
                format_double(s.run.energy_ratio), floor_ratio, kMinEnergySi, kMinEnergyRatio, e0));
        if (std::isfinite(tau)) {
            const double t = tau * (1.0 / std::sqrt(s.run.energy_ratio) - 1.0);
            if (!(t < t_max))
                throw ConfigError(fmt::format(
                    "scene: run.energy_ratio = {} would be reached at t ~ {:.3g} s (Haff's law, tau = {:.4g} s), "
                    "beyond the largest time this scene can represent ({:.3g} s)",
                    format_double(s.run.energy_ratio), t, tau, t_max));
        }
    }
    const double C = s.run.collisions_per_particle;
    const double loss = 1.0 - s.contact.restitution * s.contact.restitution;
    // Haff's law bounds the depth of a freely cooling constant-e gas only: a driven or sheared gas
    // holds its energy, and a viscoelastic one loses ever less per collision as it cools (e -> 1),
    // so neither is judged by it (issue 34 found both refused); the engines' own guard stays.
    const bool haff_bounds = !s.is_driven() && !s.is_sheared() && !s.is_viscoelastic();
    if (C > 0.0 && loss > 0.0 && haff_bounds) {
        // The smooth-sphere loss is a lower bound for rough spheres, so this refuses only runs
        // that cannot fit; the engines' own guard covers the rest.
        const double log_ratio = -C * loss / 3.0;              // ln(E/E0)
        const double log_time = std::log(tau) + C * loss / 6.0; // ln(t / s), t >> tau
        const double c_max = std::min(-3.0 * std::log(floor_ratio) / loss,
                                      6.0 * (std::log(t_max) - std::log(tau)) / loss);
        if (log_ratio < std::log(floor_ratio) || log_time > std::log(t_max))
            throw ConfigError(fmt::format(
                "scene: run.collisions_per_particle = {} is too deep for double precision: Haff's law "
                "(e = {}) puts E/E0 at ~1e{:.0f} and t at ~1e{:.0f} s there, and this scene can follow the "
                "cooling only while E/E0 > {:.3g} and t < {:.3g} s, i.e. up to about {:.0f} collisions per "
                "particle; ask for at most that many",
                format_double(C), format_double(s.contact.restitution), log_ratio / std::log(10.0),
                log_time / std::log(10.0), floor_ratio, t_max, std::floor(c_max)));
    }
}

} // namespace

Scene parse_scene(std::string_view text, std::string_view source_path,
                  const std::vector<std::string>& overrides) {
    toml::table root;
    try {
        root = toml::parse(text, source_path);
    } catch (const toml::parse_error& err) {
        throw ConfigError(fmt::format("scene {}:{}:{}: {}", source_path,
                                      err.source().begin.line, err.source().begin.column,
                                      err.description()));
    }
    Scene s{};
    for (const auto& o : overrides) apply_override(root, o, s.overrides);
    check_known(root, "");
    for (const auto& spec : key_table()) {
        const toml::node* node = root.at_path(spec.name).node();
        if (node) {
            const Value v = read_value(spec, *node);
            check_range(spec, v);
            spec.set(s, v);
        } else if (spec.fallback) {
            spec.set(s, *spec.fallback);
        }
    }
    read_mixture(root, s);
    if (s.is_sheared()) {
        // As for mixtures: the observers that assume an unsheared gas are off unless asked for (then
        // validate_shear refuses them by name).
        for (const auto& [key, flag] : {std::pair{"observers.structure", &s.observers.structure},
                                        std::pair{"observers.correlations", &s.observers.correlations},
                                        std::pair{"observers.velocity_tails", &s.observers.velocity_tails}})
            if (!root.at_path(key).node()) *flag = false;
    }
    validate_cross(s);
    s.source_path = std::string(source_path);
    s.source_text = std::string(text);
    derive(s);
    validate_derived(s);
    validate_depth(s);
    return s;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw ConfigError(fmt::format("scene: '{}' is a directory, not a scene file", path));
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw ConfigError(fmt::format("scene: cannot read scene file '{}' (missing or unreadable)", path));
    // Read with a bound (issue 34: /dev/zero as a scene was read until memory ran out): a scene is text
    // of a few kB; kMaxSceneBytes leaves room for the largest mixtures.
    constexpr std::size_t kMaxSceneBytes = 16u << 20;
    std::string text(kMaxSceneBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    if (in.bad())
        throw ConfigError(fmt::format("scene: cannot read scene file '{}' (read error)", path));
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxSceneBytes)
        throw ConfigError(fmt::format("scene: '{}' is longer than {} MiB: not a scene file", path, kMaxSceneBytes >> 20));
    if (text.find('\0') != std::string::npos)
        throw ConfigError(fmt::format("scene: '{}' holds NUL bytes: not a scene file (TOML is text)", path));
    return parse_scene(text, path, overrides);
}

std::string Scene::resolved_toml() const {
    std::string out;
    std::string section;
    for (const auto& k : key_table()) {
        const auto dot = k.name.find('.');
        const std::string sec(k.name.substr(0, dot));
        if (sec != section) {
            out += fmt::format("{}[{}]\n", out.empty() ? "" : "\n", sec);
            section = sec;
        }
        const auto v = k.get(*this);
        const std::string unit = k.unit.empty() ? "" : fmt::format(" [{}]", k.unit);
        if (is_mixture() && sec == "particles") // the species' total and the reference species' values
            out += fmt::format("# {} = {} (from [[species]]){}\n", k.name.substr(dot + 1), format_value(*v), unit);
        else if (v)
            out += fmt::format("{} = {}{}\n", k.name.substr(dot + 1), format_value(*v),
                               unit.empty() ? "" : "   #" + unit);
        else
            out += fmt::format("# {} = (derived){}\n", k.name.substr(dot + 1), unit);
    }
    for (const auto& sp : species)
        out += fmt::format("\n[[species]]\nname = \"{}\"\ncount = {}\ndiameter = {}   # [m]\nmass = {}   # [kg]\n",
                           sp.name, sp.count, format_double(sp.diameter), format_double(sp.mass));
    for (std::size_t i = 0; i < species.size(); ++i)
        for (std::size_t j = i; j < species.size(); ++j) {
            const auto p = theory::mixture_pair(static_cast<int>(i), static_cast<int>(j), static_cast<int>(species.size()));
            out += fmt::format("\n[[species_pairs]]\nspecies = [\"{}\", \"{}\"]\nrestitution = {}\nfriction = {}\n",
                               species[i].name, species[j].name, format_double(pair_restitution[p]),
                               format_double(pair_friction[p]));
        }
    return out;
}

double Scene::restitution_at(double v) const {
    if (!is_viscoelastic()) return contact.restitution;
    return analysis::ViscoelasticRestitution::get()(derived.viscoelastic_beta * std::pow(std::abs(v), 0.2));
}

std::int64_t Scene::correlation_mesh() const {
    if (observers.correlation_mesh > 0) return observers.correlation_mesh;
    const double cells = derived.box_side / particles.diameter;
    std::int64_t m = 4;
    while (m < 128 && static_cast<double>(2 * m) <= cells) m *= 2;
    return m;
}

std::string Scene::stop_description() const {
    std::vector<std::string> parts;
    if (run.collisions_per_particle > 0)
        parts.push_back(fmt::format("{} collisions per particle", run.collisions_per_particle));
    if (run.energy_ratio > 0) parts.push_back(fmt::format("E/E0 < {}", run.energy_ratio));
    if (parts.empty()) return fmt::format("t = {} s (run.duration)", run.duration);
    std::string s = parts[0];
    if (parts.size() > 1) s += " or " + parts[1];
    return s + " (run.duration ignored)";
}

std::string Scene::derived_report() const {
    const auto& d = derived;
    const double sigma = particles.diameter;
    std::string r;
    if (is_mixture()) {
        // Per species and per pair at the initial, common temperature T0 (theory.md 11).
        const auto mix = mixture_in_box(*this, d.box_side);
        const int k = static_cast<int>(mix.size());
        const std::vector<double> t0(mix.size(), d.temperature0);
        r += fmt::format("mixture of {} species (reference for the reduced units: '{}'); at the common T0:\n", k,
                         species[0].name);
        // Rough mixtures: the translational cooling rate at the start (T_rot from initial.angular_velocity_std).
        // Viscoelastic mixtures: the same with each pair's e(g_n) (theory.md 11.7).
        std::vector<double> start_zeta;
        const bool own_theory = rough() || is_viscoelastic();
        if (own_theory) {
            const auto th = rough() ? theory::MixtureCooling(mix, pair_restitution, pair_friction, contact.tangential_restitution)
                                    : theory::MixtureCooling::viscoelastic(mix, d.pair_viscoelastic_beta);
            theory::MixtureCooling::Temperatures t{t0, {}};
            const double w = initial.angular_velocity_std;
            for (const auto& m : mix) t.rot.push_back(0.1 * m.mass * m.diameter * m.diameter * w * w);
            const auto rates = th.rates(t);
            for (int i = 0; i < k; ++i) start_zeta.push_back(-rates.tr[i] / d.temperature0);
        }
        for (int i = 0; i < k; ++i) {
            const double phi_i = mix[i].number_density * std::numbers::pi * std::pow(mix[i].diameter, 3) / 6.0;
            r += fmt::format("  species '{}': N = {}, x = {:.4g}, d = {:.6g} m, m = {:.6g} kg, solid fraction {:.4g}; "
                             "cooling rate zeta = {:.6g} 1/s ({})\n",
                             species[i].name, species[i].count,
                             static_cast<double>(species[i].count) / static_cast<double>(particles.count),
                             mix[i].diameter, mix[i].mass, phi_i,
                             own_theory ? start_zeta[i] : theory::mixture_cooling_rate(mix, i, t0, pair_restitution),
                             rough()             ? "of T_tr at the start, Walton's rule per pair, Maxwellian, theory.md 11.6"
                             : is_viscoelastic() ? "at the start, each pair's e(g_n), Maxwellian, theory.md 11.7"
                                                 : "Garzo-Dufty, Maxwellian");
        }
        for (int i = 0; i < k; ++i)
            for (int j = i; j < k; ++j) {
                const double chi = theory::bmcsl_contact(mix, i, j);
                const double rate = theory::pair_collision_rate(mix, i, j, chi, d.temperature0, d.temperature0);
                const auto p = static_cast<std::size_t>(i * k - i * (i - 1) / 2 + (j - i)); // SpeciesTable::pair_index
                const std::string soft =
                    is_viscoelastic()
                        ? fmt::format("softdem viscoelastic Hertz contact t_c = {:.6g} s (at 6 velocity_std)",
                                      d.pair_contact_duration[p])
                        : fmt::format("softdem Walton-Braun K1 = {:.6g} N/m ({}), t_c = {:.6g} s", d.pair_loading_stiffness[p],
                                      softdem.loading_stiffness ? "given" : "matched to Hertz " + softdem.match,
                                      d.pair_contact_duration[p]);
                r += fmt::format("  pair '{}'-'{}': {}{}{}; contact value g_ij (BMCSL) = {:.6g}; collisions {:.6g} "
                                 "1/s per particle (Enskog); {}\n",
                                 species[i].name, species[j].name,
                                 is_viscoelastic() ? std::string("viscoelastic") : "restitution " + format_double(pair_restitution[p]),
                                 rough() ? ", friction " + format_double(pair_friction[p]) : std::string(),
                                 is_viscoelastic()
                                     ? fmt::format(" (beta_ij = {:.6g} (s/m)^(1/5), e = {:.6g} at {:.4g} m/s)",
                                                   d.pair_viscoelastic_beta[p],
                                                   analysis::ViscoelasticRestitution::get()(
                                                       d.pair_viscoelastic_beta[p] * std::pow(d.reference_speed, 0.2)),
                                                   d.reference_speed)
                                     : std::string(),
                                 chi,
                                 rate * std::pow(d.box_side, 3) / static_cast<double>(particles.count), soft);
            }
        r += fmt::format("  pressure at T0 (BMCSL)        p     = {:.6g} Pa (Z = {:.6g})\n",
                         theory::bmcsl_pressure(mix, d.temperature0),
                         theory::bmcsl_pressure(mix, d.temperature0) / (d.number_density * d.temperature0));
        if (rough()) {
            const theory::MixtureCooling th(mix, pair_restitution, pair_friction, contact.tangential_restitution);
            const auto hcs = th.hcs(d.temperature0);
            r += fmt::format("  rough spheres: Walton's rule per pair (beta0 = {}), Maxwellian (theory.md 11.6); the HCS "
                             "temperatures relative to T_{} (translational){}:\n", format_double(contact.tangential_restitution),
                             species[0].name, hcs.converged ? "" : " [not converged]");
            for (int i = 0; i < k; ++i)
                r += fmt::format("    '{}': T_tr/T_tr,{} = {:.6g}, T_rot/T_tr = {:.6g}\n", species[i].name, species[0].name,
                                 hcs.ratio.tr[i], d.rotation_ratio[i]);
        } else if (is_viscoelastic()) {
            r += "  viscoelastic spheres: no HCS temperature ratio (e -> 1 as the gas cools); the cooling theory below "
                 "follows each species' T with each pair's e(g_n) (theory.md 11.7)\n";
        } else if (k == 2) {
            r += fmt::format("  HCS temperature ratio T_{}/T_{} = {:.6g} (Garzo-Dufty 1999, Maxwellian, BMCSL contact "
                             "values)\n", species[1].name, species[0].name, d.temperature_ratio);
        } else {
            r += "  HCS temperature ratios: no theory here for more than 2 species\n";
        }
    }
    r += fmt::format("box side                 L     = {:.6g} m ({:.5g} mm) = {:.5g} diameters\n", d.box_side,
                     d.box_side * 1e3, d.box_side / sigma);
    r += fmt::format("number density           n     = {:.6g} m^-3\n", d.number_density);
    r += fmt::format("initial temperature      T0    = {:.6g} J (m v0^2)\n", d.temperature0);
    r += fmt::format("{} chi   = {:.6g}\n", is_mixture() ? "contact value (BMCSL, 00)" : "contact value (CS)      ", d.chi);
    r += fmt::format("Enskog collision rate    w_E   = {:.6g} 1/s per particle (mean free time {:.6g} s){}\n",
                     d.enskog_rate, d.mean_free_time, is_mixture() ? " [mixture, BMCSL]" : "");
    // Smooth-sphere values; for rough scenes `check` adds the scene's own theory below them.
    const std::string smooth = is_mixture() && rough()
                                   ? " [rough mixture: HCS cooling rate of Walton's rule per pair, Maxwellian (theory.md 11.6)]"
                               : is_mixture() && is_viscoelastic()
                                   ? " [viscoelastic mixture: the cooling rate at the start, each pair's e(g_n) (theory.md 11.7)]"
                               : rough()      ? " [smooth spheres; not this scene's theory]"
                               : is_mixture() ? " [mixture: Garzo-Dufty HCS cooling rate; no Sonine correction]"
                                              : "";
    if (is_sheared() || is_driven()) {
        // A steady state: the free-cooling times and the cooling state's shear instability do not apply.
        r += fmt::format("free cooling (Haff, L_c)       : not this scene's ({} steady state below)\n",
                         is_sheared() ? "a sheared" : "a driven");
    } else {
        r += fmt::format("Haff time (Maxwellian)   tau   = {:.6g} s = {:.5g} t0 (t0 = d/v0){}\n", d.haff_tau,
                         d.haff_tau / units().time(), smooth);
        r += fmt::format("Haff time (Sonine a2)    tau   = {:.6g} s (a2 = {:.4g}){}\n", d.haff_tau_sonine,
                         d.sonine_a2, smooth);
        r += fmt::format("run duration / tau             = {:.5g} (tau: the Maxwellian Haff time above){}\n",
                         run.duration / d.haff_tau, smooth);
        r += fmt::format("critical box size (shear) L_c  = {:.6g} m = {:.5g} diameters; L/L_c = {:.3g} ({}){}\n",
                         d.critical_box_size, d.critical_box_size / sigma,
                         d.box_side / d.critical_box_size,
                         d.box_side < d.critical_box_size ? "shear-stable" : "shear-unstable", smooth);
    }
    if (is_sheared()) {
        const double m = particles.mass, g = shear.rate, L = d.box_side;
        r += fmt::format("uniform shear (Lees-Edwards)   : du_x/dy = {:.6g} 1/s, boundary speed jump {:.6g} m/s, "
                         "strain per mean free time at T0 {:.3g}\n",
                         g, g * L, g * d.mean_free_time);
        if (rough())
            r += "steady shear (theory.md 12)    : no theory here for rough spheres (the theories are of smooth "
                 "ones; the run's summary names none)\n";
        else if (std::isfinite(d.shear_temperature))
            r += fmt::format("steady shear (theory.md 12)    : T = {:.6g} J (velocity std {:.6g} m/s), eta = {:.6g} Pa s "
                             "[Enskog-Grad (theory.md 12.4), {}]; T = {:.6g} J, eta = {:.6g} Pa s [Enskog Navier-Stokes "
                             "(Garzo-Dufty 1999)]\n",
                             d.shear_temperature, std::sqrt(d.shear_temperature / m), d.shear_viscosity,
                             analysis::usf_enskog_grad_accuracy(), d.shear_temperature_ns, d.shear_viscosity_ns);
        else
            r += "steady shear (theory.md 12)    : none for e = 1 (the elastic sheared gas heats for ever)\n";
    }
    if (is_driven()) {
        const double ts = d.thermostat_temperature, m = particles.mass;
        r += fmt::format("white-noise thermostat         : D = {:.6g} m^2/s^3 ({}); kicks {:.6g} per particle per s "
                         "({:.4g} per collision time at the steady T)\n",
                         d.thermostat_noise, thermostat.noise ? "given" : "for thermostat.velocity_std",
                         d.thermostat_kick_rate,
                         std::isfinite(ts) ? d.thermostat_kick_rate / theory::enskog_rate(box.solid_fraction, sigma, m, ts)
                                           : d.thermostat_kick_rate / d.enskog_rate);
        if (std::isfinite(ts) && is_viscoelastic())
            r += fmt::format("steady state (Enskog rate, e(g) averaged over a Maxwellian, theory.md 10.7): T = {:.6g} "
                             "J, velocity std = {:.6g} m/s, collision rate {:.6g} 1/s per particle\n",
                             ts, std::sqrt(ts / m), theory::enskog_rate(box.solid_fraction, sigma, m, ts));
        else if (std::isfinite(ts) && rough())
            r += fmt::format("steady state (Walton-rule theory, Maxwellian, theory.md 10.6): T_tr = {:.6g} J, velocity "
                             "std = {:.6g} m/s, T_rot/T_tr = {:.4g}, collision rate {:.6g} 1/s per particle\n",
                             ts, std::sqrt(ts / m), d.thermostat_ratio,
                             theory::enskog_rate(box.solid_fraction, sigma, m, ts));
        else if (std::isfinite(ts))
            r += fmt::format("steady state (Enskog, driven a2 = {:.4g}, theory.md 10): T = {:.6g} J, velocity std = "
                             "{:.6g} m/s, collision rate {:.6g} 1/s per particle\n",
                             theory::sonine_a2_driven(contact.restitution), ts, std::sqrt(ts / m),
                             theory::enskog_rate(box.solid_fraction, sigma, m, ts));
        else
            r += fmt::format("steady state                   : none (e = 1: the gas heats at dT/dt = 2 m D = {:.6g} "
                             "J/s, theory.md 10)\n", 2.0 * m * d.thermostat_noise);
    }
    if (is_viscoelastic()) {
        const double v0 = d.reference_speed;
        r += fmt::format("viscoelastic spheres: Hertz rho/m_eff = {:.6g} m^-1/2 s^-2, A = {:.6g} s{}; "
                         "e(v) = e(q), q = A (rho/m_eff)^(2/5) v^(1/5) = {:.6g} (v in m/s)^(1/5) (theory.md 9)\n",
                         d.viscoelastic_rho_over_mass, d.dissipation_time,
                         viscoelastic.dissipation_time ? " (given)"
                                                       : fmt::format(" (from e = {} at {:.4g} m/s)",
                                                                     format_double(viscoelastic.restitution
                                                                                       ? *viscoelastic.restitution
                                                                                       : contact.restitution),
                                                                     v0),
                         d.viscoelastic_beta);
        r += "viscoelastic e(v)             :";
        for (double f : {1e-3, 1e-2, 0.1, 1.0, 10.0})
            r += fmt::format(" e({:.3g} m/s) = {:.5f};", f * v0, restitution_at(f * v0));
        r += "\n";
    }
    if (observers.correlations) {
        const auto m = correlation_mesh();
        r += fmt::format("correlations mesh              : {}^3 cells of {:.4g} diameters ({:.3g} MB)\n", m,
                         d.box_side / sigma / static_cast<double>(m),
                         static_cast<double>(m * m * m) * (4 * 16 + 8) / 1e6);
    }
    if (!is_viscoelastic()) { // the Walton-Braun springs (a viscoelastic scene's contact is printed above)
        r += fmt::format("Hertz at {} m/s: max overlap {:.4g} m ({:.3g} d), contact time {:.4g} s\n",
                         softdem.match_velocity, d.hertz_max_overlap, d.hertz_max_overlap / sigma,
                         d.hertz_contact_time);
        r += fmt::format("Walton-Braun K1 = {:.6g} N/m ({}), K2 = {:.6g} N/m, k_t = {:.6g} N/m\n",
                         d.loading_stiffness,
                         softdem.loading_stiffness ? "given" : "matched to Hertz " + softdem.match,
                         d.unloading_stiffness, d.tangential_stiffness);
    }
    r += fmt::format("contact duration         t_c   = {:.6g} s; t_c * w_E = {:.3g}\n",
                     d.contact_duration, d.collisions_in_contact);
    r += fmt::format("softdem time step        dt    = {:.6g} s ({}; t_c/dt = {:.3g})\n", d.time_step,
                     softdem.dt ? "given" : "t_c/50", d.contact_duration / d.time_step);
    r += fmt::format("stop                           : {}\n", stop_description());
    return r;
}

std::string scene_keys_markdown() {
    std::string out = "| key | type | default | allowed | unit | meaning |\n|---|---|---|---|---|---|\n";
    for (const auto& k : key_table()) {
        std::string type = k.type == Type::Integer ? "integer"
                           : k.type == Type::Float ? "float"
                           : k.type == Type::Boolean ? "bool" : "string";
        out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.name, type,
                           k.fallback ? format_value(*k.fallback) : "derived", range_text(k),
                           k.unit.empty() ? "-" : std::string(k.unit), k.help);
    }
    // The tables of mixtures (read_mixture, expand_polydisperse; docs/scene.md "Mixtures").
    out += "| `species[K].name` | string | s0, s1, ... | unique | - | [[species]] (2-16 tables): the species' name |\n"
           "| `species[K].count` | integer | required | >= 1 | - | [[species]]: number of spheres of the species |\n"
           "| `species[K].diameter` | float | required | > 0 | m | [[species]]: diameter |\n"
           "| `species[K].mass` | float | mass or density | > 0 | kg | [[species]]: mass |\n"
           "| `species[K].density` | float | mass or density | > 0 | kg/m^3 | [[species]]: material density (mass = "
           "density pi d^3/6) |\n"
           "| `species_pairs[K].species` | array of 2 strings | required | species names | - | [[species_pairs]]: the pair |\n"
           "| `species_pairs[K].restitution` | float | contact.restitution | (0, 1] | - | [[species_pairs]]: the pair's "
           "normal restitution |\n"
           "| `species_pairs[K].friction` | float | contact.friction | [0, 10] | - | [[species_pairs]]: the pair's "
           "Coulomb friction |\n"
           "| `polydisperse.count` | integer | required | >= classes | - | [polydisperse]: number of spheres |\n"
           "| `polydisperse.distribution` | string | lognormal | lognormal, uniform | - | [polydisperse]: the size "
           "distribution |\n"
           "| `polydisperse.mean_diameter` | float | required | > 0 | m | [polydisperse]: number-mean diameter |\n"
           "| `polydisperse.width` | float | required | lognormal (0, 2], uniform (0, 0.99] | - | [polydisperse]: "
           "relative std (lognormal) or half-width / mean (uniform) |\n"
           "| `polydisperse.classes` | integer | 8 | [2, 16] | - | [polydisperse]: equal-count species it is split into |\n"
           "| `polydisperse.density` | float | required | > 0 | kg/m^3 | [polydisperse]: material density |\n";
    return out;
}

} // namespace gg
