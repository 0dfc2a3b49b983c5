#pragma once
// Scene: the parsed, validated run description (SI units, defaults filled) and the quantities
// derived from it once. Validation happens here and only here; engines trust a Scene.
// The key table in scene.cpp is the single source of truth for names, types, defaults, ranges
// and units; docs/scene.md documents the same table (`edmd keys` prints it).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "units.hpp"

namespace gg {

/// Quantities derived once from the scene (SI unless stated).
struct DerivedQuantities {
    double box_side = 0;             // m
    double number_density = 0;       // m^-3
    double temperature0 = 0;         // J, T0 = m v0^2
    double chi = 0;                  // Carnahan-Starling g(sigma+)
    double enskog_rate = 0;          // 1/s, per particle at T0
    double mean_free_time = 0;       // s, 1/enskog_rate
    double haff_tau = 0;             // s, smooth spheres, Maxwellian (theory.md 1.4)
    double haff_tau_sonine = 0;      // s, with the a2 correction
    double sonine_a2 = 0;            // HCS a2(e)
    double critical_box_size = 0;    // m, shear-mode L_c (theory.md 6.1)
    double loading_stiffness = 0;    // N/m, Walton-Braun K1
    double unloading_stiffness = 0;  // N/m, K2 = K1/e^2
    double tangential_stiffness = 0; // N/m, k_t
    double hertz_max_overlap = 0;    // m, Hertz delta_max at match_velocity
    double hertz_contact_time = 0;   // s, Hertz contact time at match_velocity
    double contact_duration = 0;     // s, Walton-Braun (pi/2)(1+e) sqrt(m*/K1)
    double time_step = 0;            // s, softdem dt (given or contact_duration/50)
    double collisions_in_contact = 0; // contact_duration * enskog_rate (hard-sphere equivalence)
    // Viscoelastic spheres (contact.model = "viscoelastic"; theory.md 9): e(v) = e(q),
    // q = viscoelastic_beta v^{1/5} (v in m/s).
    double viscoelastic_rho_over_mass = 0; // 1/(m^{1/2} s^2), Hertz rho / m_eff
    double dissipation_time = 0;           // s, A
    double viscoelastic_beta = 0;          // (s/m)^{1/5}, A (rho/m_eff)^{2/5}
    double reference_speed = 0;            // m/s
    // White-noise thermostat (thermostat.kind = "white_noise"; theory.md 10).
    double thermostat_noise = 0;       // m^2/s^3, D: each velocity component gains variance 2 D per second
    double thermostat_temperature = 0; // J, the theory's steady T = m <v_x^2> (inf for e = 1)
    double thermostat_kick_rate = 0;   // 1/s, kicks per particle per second
    double thermostat_ratio = 0;       // rough spheres: the theory's steady T_rot/T_tr (theory.md 10.6)
    // Uniform shear flow (shear.rate > 0; theory.md 12): the steady temperature (J) and shear viscosity
    // (Pa s) of the Enskog-Grad theory (theory.md 12.4) and of the Enskog Navier-Stokes one (Garzo-Dufty
    // 1999); inf for e = 1 (the elastic sheared gas heats for ever); NaN for rough spheres (no theory).
    double shear_temperature = 0, shear_viscosity = 0;
    double shear_temperature_ns = 0, shear_viscosity_ns = 0;
    // Mixtures ([[species]]; theory.md 11): the Garzo-Dufty HCS temperature ratio T_1/T_0 of a
    // binary mixture (0 with more species; rough mixtures: that of theory.md 11.6), and the largest
    // diameter (m). Rough mixtures: each species' HCS ratio T_rot,k/T_tr,k (theory.md 11.6; inf
    // where rotation freezes).
    double temperature_ratio = 0;
    std::vector<double> rotation_ratio;
    double max_diameter = 0;
    // Mixtures in softdem (theory.md 11.5): each unordered pair of species' Walton-Braun K1 (N/m,
    // matched to Hertz for that pair as for equal spheres) and contact duration (s), in the order
    // of SpeciesTable::pair_index; contact_duration and time_step above are then the shortest pair's.
    std::vector<double> pair_loading_stiffness, pair_contact_duration;
    // Viscoelastic mixtures (theory.md 11.7): each pair's beta_ij = A (rho_ij/m_ij)^{2/5} ((s/m)^{1/5}),
    // the Hertz contact of that pair's R* and m* with the material's A (derived from the reference pair).
    std::vector<double> pair_viscoelastic_beta;
    std::vector<double> pair_viscoelastic_rho_over_mass; // rho_ij/m_ij (1/(m^{1/2} s^2)), softdem's pair contacts
};

/// One species of a mixture ([[species]] in the scene file; theory.md 11).
struct Species {
    std::string name;
    std::int64_t count;
    double diameter, mass; // m, kg
};

struct Scene {
    struct Particles {
        std::int64_t count;
        double diameter, mass;
    } particles;
    struct Box {
        double solid_fraction;
    } box;
    struct Initial {
        std::uint64_t seed;
        double velocity_std, angular_velocity_std;
        bool exact_energy;
        std::int64_t melt_sweeps;
    } initial;
    struct Contact {
        double restitution, friction, tangential_restitution;
        std::string model; // "constant" or "viscoelastic"
    } contact;
    struct Viscoelastic {
        double young_modulus, poisson_ratio;
        std::optional<double> dissipation_time; // s, A; absent = from restitution at reference_speed
        std::optional<double> restitution;      // at reference_speed; absent = contact.restitution
        std::optional<double> reference_speed;  // m/s; absent = sqrt(pi) initial.velocity_std
    } viscoelastic;
    struct Thermostat {
        std::string kind;                           // "none" or "white_noise"
        std::optional<double> noise;                // m^2/s^3, D
        std::optional<double> velocity_std;         // m/s, the steady velocity std D is chosen for
        std::optional<double> kicks_per_collision;  // kicks per particle per collision time at the steady T
        std::optional<double> average_from;         // s, start of the steady-state averages; absent = detected
    } thermostat;
    struct Shear {
        double rate;                        // 1/s, du_x/dy of the Lees-Edwards boundaries; 0 = no shear
        std::optional<double> average_from; // s, start of the steady-state averages; absent = detected
        std::int64_t profile_bins;          // layers across y of the velocity-profile observer
    } shear;
    struct Edmd {
        double tc;                 // s
        double rescale_threshold;  // rescale velocities when E drops by this factor
        double collapse_rate_ratio;
        double elastic_below;      // m/s; collisions approaching slower are elastic (0 = off)
    } edmd;
    struct Softdem {
        double young_modulus, poisson_ratio, match_velocity;
        std::optional<double> loading_stiffness;
        std::string match;
        double tangential_stiffness_ratio;
        std::optional<double> dt;
        bool coarse_step; // accept a step below kMinStepsPerContact or beyond kMaxRestitutionBias (softdem/engine.hpp)
        double max_overlap;
        std::optional<double> skin; // absent = adaptive
    } softdem;
    struct Run {
        double duration, collisions_per_particle, energy_ratio;
    } run;
    struct Output {
        std::string file;
        std::int64_t energy_samples;
        std::string sampling;
        double first_sample; // s; 0 = derived (mean free time / 100)
        std::int64_t snapshots;
        bool mdanalysis;     // the snapshots' positions again in nm, for MDAnalysis
        std::string author;  // /h5md/author/@name; empty = from the environment
    } output;
    struct Observers {
        bool velocity_distribution, pair_correlation, structure, pressure, correlations;
        std::int64_t every;            // distributions every k-th sample
        std::int64_t correlation_mesh; // cells per side of the correlations mesh; 0 = derived
        std::int64_t velocity_bins, pair_bins;
        double pair_range;             // diameters
        bool velocity_tails;           // the accumulated f(c) of the tails (theory.md 10.5)
        double tail_range;             // largest c = |v - u|/sqrt(2T/m)
        std::int64_t tail_bins;
        double tails_from;             // s
        std::int64_t tallies_per_sample;
    } observers;

    /// [[species]]: two or more species; empty for equal spheres (particles.*). Sphere ids are
    /// given out in species order (the first species' count, then the next's); species 0 is the
    /// reference of the reduced units (particles.diameter and particles.mass are its values).
    std::vector<Species> species;
    /// Mixtures: the normal restitution of each unordered pair of species, in the pair order (0,0),
    /// (0,1), ..., (1,1), ... (SpeciesTable::pair_index): [[species_pairs]], else contact.restitution.
    std::vector<double> pair_restitution;
    /// Mixtures: the Coulomb friction of each pair, in the same order: [[species_pairs]], else
    /// contact.friction. A mixture is rough where any pair has friction.
    std::vector<double> pair_friction;

    DerivedQuantities derived;
    std::string source_path;
    std::string source_text; // the scene file verbatim
    std::vector<std::pair<std::string, std::string>> overrides; // --set KEY=VALUE, in order

    bool rough() const {
        if (contact.friction > 0.0) return true;
        for (double mu : pair_friction)
            if (mu > 0.0) return true;
        return false;
    }
    bool is_mixture() const { return !species.empty(); }
    bool is_viscoelastic() const { return contact.model == "viscoelastic"; }
    /// Driven by the white-noise thermostat (theory.md 10).
    bool is_driven() const { return thermostat.kind != "none"; }
    /// Uniform shear flow between Lees-Edwards boundaries (theory.md 12).
    bool is_sheared() const { return shear.rate > 0.0; }
    /// Normal restitution at impact speed v (m/s): contact.restitution, or the viscoelastic e(v).
    double restitution_at(double v) const;
    bool has_rotation() const { return rough() || initial.angular_velocity_std > 0.0; }
    /// Cells per side of the correlations observer's mesh: observers.correlation_mesh, or the
    /// largest power of two whose cells are at least a diameter wide (4 to 128).
    std::int64_t correlation_mesh() const;
    /// Units of the engines' reduced system (sigma, m, v0).
    Units units() const { return {particles.diameter, particles.mass, initial.velocity_std}; }
    /// Every key with its resolved value, as TOML.
    std::string resolved_toml() const;
    /// The derived quantities, human readable (for `check`).
    std::string derived_report() const;
    /// Which stop condition ends the run, in words.
    std::string stop_description() const;
};

/// Parses and validates a scene from TOML text. Throws ConfigError naming the key, the value and
/// the allowed range.
Scene parse_scene(std::string_view toml_text, std::string_view source_path,
                  const std::vector<std::string>& overrides = {});
/// Reads the file (ConfigError if missing) and parses it.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});
/// Markdown table of every key (name, type, default, range, unit, meaning).
std::string scene_keys_markdown();

} // namespace gg
