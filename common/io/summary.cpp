#include "io/summary.hpp"

#include <cmath>
#include <fmt/format.h>

namespace gg {
namespace {
std::string quote(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\t': out += "\\t"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) out += fmt::format("\\u{:04x}", c);
            else out += c;
        }
    }
    return out + "\"";
}
std::string num(double x) { return std::isfinite(x) ? fmt::format("{}", x) : "null"; }
std::string fit_json(const analysis::PowerLawFit& f) {
    return fmt::format("{{\"n\": {}, \"t_lo\": {}, \"t_hi\": {}, \"points\": {}, \"rms_log_residual\": {}}}",
                       f.ok() ? num(f.exponent) : "null", num(f.t_lo), num(f.t_hi), f.points,
                       num(f.rms_log_residual));
}
} // namespace

std::string RunSummary::to_json() const {
    std::string j = "{\n";
    auto field = [&](const char* k, const std::string& v, bool last = false) {
        j += fmt::format("  \"{}\": {}{}\n", k, v, last ? "" : ",");
    };
    field("engine", quote(engine));
    field("status", quote(status));
    field("message", quote(message));
    field("particles", fmt::format("{}", particles));
    field("solid_fraction", num(solid_fraction));
    field("restitution", num(restitution));
    field("friction", num(friction));
    field("t_end", num(t_end));
    field("events", fmt::format("{}", events));
    field("collisions", fmt::format("{}", collisions));
    field("collisions_per_particle", num(collisions_per_particle));
    field("collisions_per_particle_theory", num(collisions_per_particle_theory));
    field("steps", fmt::format("{}", steps));
    field("rescalings", fmt::format("{}", rescalings));
    field("checkpoints", fmt::format("{}", checkpoints));
    field("wall_seconds", num(wall_seconds));
    field("sampling_seconds", num(sampling_seconds));
    field("energy_initial", num(energy_initial));
    field("energy_final", num(energy_final));
    field("translational_energy_final", num(translational_energy_final));
    field("rotational_energy_final", num(rotational_energy_final));
    field("theory", quote(theory));
    field("haff_tau_theory", num(haff_tau_theory));
    field("haff_tau_theory_initial", num(haff_tau_theory_initial));
    field("haff_tau_sonine", num(haff_tau_sonine));
    field("cooling_exponent_theory", num(cooling_exponent_theory));
    field("haff_tau_fit", haff_fit.ok() ? num(haff_fit.tau) : "null");
    field("haff_fit_note", quote(haff_fit.ok()           ? "E_tr/E0 = (1 + t/tau)^-2 over the whole run"
                                 : haff_fit.no_cooling ? "no cooling over the run: no Haff time"
                                                       : "too few samples"));
    field("cooling_exponent", fit_json(cooling_exponent));
    field("cooling_exponent_translational", fit_json(cooling_exponent_translational));
    std::string w = "[";
    for (std::size_t k = 0; k < warnings.size(); ++k) w += (k ? ", " : "") + quote(warnings[k]);
    field("warnings", w + "]");
    if (steady) {
        auto value = [&](const SteadyValue& v) {
            return fmt::format("{{\"mean\": {}, \"error\": {}, \"theory\": {}}}", num(v.mean), num(v.error),
                               num(v.theory));
        };
        field("steady", fmt::format("{{\"from\": {}, \"from_detected\": {}, \"samples\": {}, \"temperature\": {}, "
                                    "\"sonine_a2\": {}, \"sonine_a3\": {}, \"collision_rate\": {}, \"pressure\": {}{}}}",
                                    num(steady_from), steady_from_detected ? "true" : "false", steady_samples,
                                    value(steady_temperature), value(steady_a2), value(steady_a3),
                                    value(steady_collision_rate), value(steady_pressure),
                                    steady_rough ? ", \"temperature_ratio\": " + value(steady_ratio) : std::string()));
    }
    if (sheared) {
        auto value = [&](const SteadyValue& v) {
            return fmt::format("{{\"mean\": {}, \"error\": {}, \"theory\": {}}}", num(v.mean), num(v.error),
                               num(v.theory));
        };
        field("shear", fmt::format(
                           "{{\"from\": {}, \"from_detected\": {}, \"samples\": {}, \"theory\": {}, \"theory_accuracy\": {}, \"temperature\": {}, "
                           "\"viscosity\": {}, \"temperature_scaled\": {}, \"viscosity_scaled\": {}, "
                           "\"normal_stress_difference_1\": {}, \"normal_stress_difference_2\": {}, \"pressure\": {}, "
                           "\"profile_chi2\": {}, \"navier_stokes\": {{\"theory\": {}, \"temperature\": {}, \"viscosity\": {}, "
                           "\"temperature_scaled\": {}, \"viscosity_scaled\": {}}}}}",
                           num(steady_from), steady_from_detected ? "true" : "false", steady_samples, quote(shear_theory),
                           quote(shear_theory_accuracy), value(shear_temperature), value(shear_viscosity), value(shear_temperature_scaled),
                           value(shear_viscosity_scaled), value(shear_n1), value(shear_n2), value(shear_pressure),
                           value(shear_profile_chi2), quote(shear_theory_ns), num(shear_temperature_ns),
                           num(shear_viscosity_ns), num(shear_temperature_scaled_ns), num(shear_viscosity_scaled_ns)));
    }
    if (tails)
        field("tails", tail_power > 0 ? fmt::format("{{\"form\": \"{}\", \"A_theory\": {}, \"theory\": "
                                                    "\"van Noije & Ernst 1998, c = |v - u|/sqrt(2T/m) (docs/theory.md 10.5)\"}}",
                                                    tail_power == 1.0 ? "exp(-A c)" : "exp(-A c^(3/2))", num(tail_coefficient))
                                      : std::string("{\"form\": null, \"A_theory\": null, \"theory\": \"none for rough or "
                                                    "viscoelastic spheres\"}"));
    if (mixture)
        field("mixture", fmt::format("{{\"ratio\": {}, \"temperature_ratio\": {}, \"sd\": {}, \"samples\": {}, \"from\": {}, "
                                     "\"theory\": {}, \"theory_name\": {}, \"homogeneous\": {}, \"note\": {}}}",
                                     quote(species_ratio_name), num(mixture_ratio), num(mixture_ratio_sd), mixture_samples,
                                     num(kMixtureFrom), num(mixture_ratio_theory), quote(mixture_theory),
                                     homogeneity.empty() ? "true" : "false", quote(mixture_note)));
    field("output", quote(output), true);
    return j + "}";
}

} // namespace gg
