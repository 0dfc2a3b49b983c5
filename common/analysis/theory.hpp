#pragma once
// Kinetic-theory predictions for homogeneous cooling of hard spheres in 3D.
// All formulas and their sources: shared/PHYSICS.md (section numbers below). Arguments are in
// any consistent unit system; T is the granular temperature in energy units, T = m<v_x^2>.
#include <vector>

namespace gg::theory {

/// Carnahan-Starling pair correlation at contact, chi = (1 - nu/2)/(1 - nu)^3 (PHYSICS 1.1).
double chi_cs(double solid_fraction);
/// Carnahan-Starling compressibility Z = p/(nT) = 1 + 4 nu chi (PHYSICS 2.1).
double z_cs(double solid_fraction);
/// Enskog collision frequency per particle, omega_E = (24 nu chi/sqrt(pi)) sqrt(T/m)/sigma (1.2).
double enskog_rate(double solid_fraction, double diameter, double mass, double temperature);
/// Haff time tau = sigma sqrt(pi m/T0) / (4 nu chi (1 - e^2)) (1.4); +inf for e = 1.
double haff_tau(double solid_fraction, double restitution, double diameter, double mass,
                double temperature0);
/// Second Sonine coefficient a2(e) of the homogeneous cooling state (van Noije-Ernst, 1.5).
double sonine_a2(double restitution);
/// Haff tau with the Sonine correction, tau / (1 + 3 a2/16) (1.5).
double haff_tau_sonine(double solid_fraction, double restitution, double diameter, double mass,
                       double temperature0);
/// Haff's law E/E0 = (1 + t/tau)^-2.
double haff_energy_ratio(double t, double tau);
/// Collisions per particle up to t in Haff cooling, C = 6/(1 - e^2) ln(1 + t/tau) (1.4).
double haff_collisions_per_particle(double t, double tau, double restitution);
/// Critical box side for the transverse (shear) instability, L_c = 2 pi / k_perp, from Enskog
/// hydrodynamics with the Garzo-Dufty transport coefficients (PHYSICS 6.1), in diameters.
double critical_box_size(double solid_fraction, double restitution);

/// Rough spheres with constant tangential restitution beta (Huthmann-Zippelius, PHYSICS 3.3).
struct RoughCooling {
    double A, B, C;  // per-collision coefficients
    double ratio;    // asymptotic T_rot/T_tr, R*
    double G_factor; // G sqrt(m) sigma = 32 nu chi / sqrt(pi)
};
RoughCooling rough_cooling(double solid_fraction, double restitution, double beta,
                           double inertia_factor = 0.4);
/// Integrates the Huthmann-Zippelius ODEs in reduced units (sigma = m = 1) with RK4;
/// returns pairs (T_tr, T_rot) at the requested times (ascending).
std::vector<std::pair<double, double>> rough_temperatures(double solid_fraction,
                                                          double restitution, double beta,
                                                          double t_tr0, double t_rot0,
                                                          const std::vector<double>& times,
                                                          double inertia_factor = 0.4);

} // namespace gg::theory
