#pragma once
// The cooling theory that applies to a scene, in one place, so that every number printed next
// to a measurement (run's result line, summary, `check`, plots, H5MD) is the theory for that
// scene and says which it is (docs/theory.md):
//   smooth spheres (contact.friction = 0): Haff's law with the Enskog cooling rate;
//   rough spheres (friction > 0): the Walton-rule kinetic theory of T_tr and T_rot
//   (theory::WaltonCooling), integrated from the scene's initial T_rot/T_tr;
//   smooth viscoelastic spheres: the Enskog cooling rate with e(g) averaged over the collisions
//   of a Maxwellian gas, integrated in T (docs/theory.md 9.3);
//   rough viscoelastic spheres: the Walton-rule theory with each impact's e(g_n)
//   (theory::ViscoelasticWaltonCooling, docs/theory.md 9.5); at late times e -> 1 and the gas
//   follows the Walton-rule theory of e = 1 (Haff's t^-2 from the tangential loss alone);
//   mixtures ([[species]]): Haff's law with the Garzo-Dufty HCS cooling rate (docs/theory.md 11.3);
//   smooth spheres driven by the white-noise thermostat: dT/dt = 2 m D - zeta(T) T with the
//   Enskog rate and the driven Sonine a2 (docs/theory.md 10).
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "analysis/mixture_cooling.hpp"
#include "analysis/theory.hpp"
#include "scene.hpp"

namespace gg::analysis {

struct CoolingTheory {
    std::string name;          // which theory, for every line that prints one of its numbers
    bool rough = false;
    bool viscoelastic = false;
    bool driven = false;           // white-noise thermostat (docs/theory.md 10)
    double noise = 0;              // m^2/s^3, D
    double temperature_steady = 0; // J, the steady T (inf for e = 1)
    // Driven: the steady state's driven Sonine a2 (van Noije & Ernst), collision rate
    // w_E(T_s)(1 - a2/16) (1/s), Enskog pressure n T_s (1 + 2 (1 + e) nu chi) (Pa), and the
    // temperature's correlation time T_s/(3 m D) (s, the linearised balance) (docs/theory.md 10.2).
    double a2_steady = 0, collision_rate_steady = 0, pressure_steady = 0, correlation_time = 0;
    /// Smooth constant-e spheres: the tail f(c) ~ exp(-A c^p) of the scaled speed distribution,
    /// c = |v|/sqrt(2T/m) (docs/theory.md 10.5): p = 1 cooling, 3/2 driven (0 where no theory).
    double tail_power = 0, tail_coefficient = 0;
    double tau = 0;            // s, Haff time of T_tr at the start (initial T_rot/T_tr)
    double tau_asymptotic = 0; // s, at the asymptotic ratio (smooth: = tau; inf if none)
    double ratio_initial = 0, ratio_asymptotic = 0; // T_rot/T_tr (asymptotic: inf if it grows)
    /// Critical box side of the shear instability (m), with the scene's largest translational
    /// cooling rate over the run (rough: at the initial ratio; the shear viscosity stays the
    /// smooth-sphere Enskog one, docs/theory.md).
    double critical_box_size = 0;
    /// Viscoelastic: the first-order law T = T0 (1 + t/tau_ve)^{-5/3} (theory.md 9; smooth only,
    /// NaN for rough), and the collision-averaged loss 1 - e^2 at the start (rough: the mean loss
    /// a of the pair's translational energy per collision, in units of T_tr).
    double tau_viscoelastic = 0, loss_initial = 0;
    /// Collisions per particle per second at temperature T (J): Enskog's, or a mixture's (BMCSL).
    double collision_rate(double temperature) const;
    /// Mixtures: collision_rate(T) = rate_coefficient sqrt(T) (0 for equal spheres).
    double rate_coefficient = 0;
    /// Viscoelastic: the cooling rate zeta(T) = -dlnT/dt (1/s) at temperature T (J).
    double viscoelastic_rate(double temperature) const;
    /// Predicted translational and rotational kinetic energies of the whole gas (J) at times (s).
    std::vector<std::pair<double, double>> energies(const std::vector<double>& times) const;
    /// Predicted collisions per particle up to each of `times` (s, ascending): the Enskog rate at
    /// the theory's T_tr(t), integrated (docs/theory.md 9.3; for smooth constant-e spheres it is
    /// Haff's C = 6/(1 - e^2) ln(1 + t/tau)).
    std::vector<double> collisions_per_particle(const std::vector<double>& times) const;
    /// Rough and viscoelastic mixtures of two species: the theory's T_tr,1/T_tr,0 at `times` (s,
    /// ascending); empty otherwise.
    std::vector<double> species_ratio(const std::vector<double>& times) const;

    // internals for energies()
    double nu = 0, sigma = 0, mass = 0, t_tr0 = 0, t_rot0 = 0, count = 0, beta = 0, restitution = 0;
    std::shared_ptr<const theory::WaltonCooling> walton; // rough scenes (viscoelastic: the late, e = 1 theory)
    std::shared_ptr<const theory::ViscoelasticWaltonCooling> walton_viscoelastic; // rough viscoelastic scenes
    // Rough and viscoelastic mixtures (theory.md 11.6-11.7): the per-species theory, each species'
    // count and initial temperatures (J).
    std::shared_ptr<const theory::MixtureCooling> mixture;
    std::vector<double> species_count, species_t_tr0, species_t_rot0;
};

/// The theory of a scene. Rough scenes cost a quadrature of ~0.1 s, rough viscoelastic ones ~0.5 s
/// (check and the end of a run only; scene parsing never calls this).
CoolingTheory cooling_theory(const Scene& scene);

} // namespace gg::analysis
