#pragma once
// The run summary (`--summary`): one JSON object, energies in J, times in s.
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/fits.hpp"

namespace gg {

struct RunSummary {
    std::string engine, status = "ok", message, output;
    std::int64_t particles = 0;
    double solid_fraction = 0, restitution = 0, friction = 0, t_end = 0;
    std::uint64_t events = 0, collisions = 0, steps = 0, rescalings = 0, checkpoints = 0; // checkpoints written by this run
    double collisions_per_particle = 0, wall_seconds = 0;
    double sampling_seconds = 0; // the part of wall_seconds spent taking samples
    double energy_initial = 0, energy_final = 0, translational_energy_final = 0,
           rotational_energy_final = 0;
    // The theory of this scene (analysis/cooling_theory.hpp), named in `theory`:
    // haff_tau_theory is the same Haff fit as haff_tau_fit applied to the theory's E_tr(t) at the
    // run's sample times (so the two compare like for like); haff_tau_theory_initial is the
    // theory's Haff time at the start; haff_tau_sonine only for smooth spheres (NaN: null).
    std::string theory;
    double haff_tau_theory = 0, haff_tau_theory_initial = 0, haff_tau_sonine = 0;
    double cooling_exponent_theory = 0; // the paper's fit applied to the theory's E_total(t)
    double collisions_per_particle_theory = 0; // the theory's collisions per particle up to t_end
    analysis::HaffFit haff_fit;
    analysis::PowerLawFit cooling_exponent, cooling_exponent_translational;
    std::vector<std::string> warnings; // what the numbers above should be read with
    // Driven scenes (thermostat): steady-state means over [steady_from, t_end] with block-averaging
    // errors (analysis/steady.hpp), each beside its theory value (docs/theory.md 10).
    struct SteadyValue {
        double mean = 0, error = 0, theory = 0;
    };
    bool steady = false;
    double steady_from = 0;       // s
    bool steady_from_detected = false; // MSER (else thermostat.average_from)
    std::size_t steady_samples = 0;
    SteadyValue steady_temperature, steady_a2, steady_a3, steady_collision_rate, steady_pressure;
    bool steady_rough = false; // rough spheres: T_rot/T_tr too (its theory: the driven ratio, theory.md 10.6)
    SteadyValue steady_ratio;
    // Sheared scenes (shear.rate > 0): the same steady-state means (steady_from, steady_samples) of
    // the rheology, beside the Enskog-Grad theory (shear_theory; docs/theory.md 12.4) and, for the
    // temperature and viscosity, the Enskog Navier-Stokes one (shear_theory_ns). SI, and the
    // shear-rate scaled T/(m sigma^2 gamma^2) and eta sigma/(m gamma); profile_chi2 against 1
    // (a linear velocity profile with thermal noise).
    bool sheared = false;
    std::string shear_theory, shear_theory_ns;
    std::string shear_theory_accuracy; // how far the closure was measured off (theory.md 12.5)
    SteadyValue shear_temperature, shear_viscosity, shear_temperature_scaled, shear_viscosity_scaled, shear_n1,
        shear_n2, shear_pressure, shear_profile_chi2;
    double shear_temperature_ns = 0, shear_viscosity_ns = 0, shear_temperature_scaled_ns = 0,
           shear_viscosity_scaled_ns = 0;
    // observers.velocity_tails: the predicted tail f(c) ~ exp(-A c^p) (p = 0: no theory for this scene).
    bool tails = false;
    double tail_power = 0, tail_coefficient = 0;
    // Mixtures of two species: T_1/T_0 averaged over the samples from kMixtureFrom collisions per
    // particle on (the ratio relaxes from equipartition within ~20), beside Garzo & Dufty's HCS value
    // (docs/theory.md 11.3; NaN where there are no such samples).
    bool mixture = false;
    std::string species_ratio_name; // e.g. "T_large/T_small"
    double mixture_ratio = 0, mixture_ratio_theory = 0, mixture_ratio_sd = 0;
    std::string mixture_theory; // the theory of mixture_ratio_theory, by name
    std::string homogeneity;    // cooling runs: why the homogeneous theory may not hold (empty if it does)
    std::string mixture_note;   // beside a mixture's ratio: lost or marginal homogeneity (empty: none)
    std::size_t mixture_samples = 0;
    static constexpr double kMixtureFrom = 20.0;

    std::string to_json() const;
};

} // namespace gg
