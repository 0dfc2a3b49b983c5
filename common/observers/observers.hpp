#pragma once
// The shared observers. Each header comment states what it measures; all write SI values.
#include <memory>

#include "observer.hpp"

namespace gg::observers {

/// Kinetic energies (translational, rotational), temperatures T = m<|v - u|^2>/3 and
/// T_rot = I<|w|^2>/3, cumulative dissipated energy, the energy balance E_kin + E_diss and the
/// Sonine coefficient a2 = (3/5)<v^4>/<v^2>^2 - 1 (theory.md 1.5).
std::unique_ptr<Observer> make_energy(const Scene& scene);
/// Cumulative collisions, collisions per particle C = 2 n_coll / N, the collision rate per
/// particle over the last interval and its ratio to the Enskog rate at the current temperature.
std::unique_ptr<Observer> make_collisions(const Scene& scene);
/// Pressure p = (sum m v^2 + W/dt) / (3V) from the virial W over the sample interval, and
/// Z = p/(n T) (theory.md 2.1). The kinetic part uses the state at the sample time.
std::unique_ptr<Observer> make_pressure(const Scene& scene);
/// Histograms of velocity components (in units of sqrt(T/m)) and speeds (sqrt(T/m)),
/// normalised as probability densities, averaged over blocks of observers.every samples (the
/// block ends at the sample it is written at; velocity_distribution_block gives its length).
std::unique_ptr<Observer> make_velocity_distribution(const Scene& scene);
/// Pair distribution g(r) up to min(pair_range, L/2), normalised by the ideal-gas shell count.
std::unique_ptr<Observer> make_pair_correlation(const Scene& scene);
/// Homogeneity: variance/mean of the counts in cells of about 2 diameters (1 for an ideal gas),
/// S(k_min) averaged over the three axes, and the transverse and longitudinal velocity modes at
/// k_min = 2 pi/L normalised by N T/m (both ~1 in a homogeneous gas; growth of the transverse
/// mode signals the shear instability, theory.md 6.1).
std::unique_ptr<Observer> make_structure(const Scene& scene);
/// Structure on every scale from a nearest-grid-point mesh of M^3 cells (observers.correlation_mesh),
/// at every observers.every-th sample: the structure factor S(k) = <|rho_k|^2>/N averaged over
/// shells |k| = s 2 pi/L (s = 1..M/2; 1 for an ideal gas), the density pair correlation
/// h(r) = g(r) - 1 and the velocity pair correlation C_v(r) = <v_i . v_j>/<v^2> over pairs at mesh
/// distance r (shells r = s L/M, s = 0..M/2; exact pair sums, the self terms removed), and two
/// lengths: where h(r) first falls through 0 and where C_v(r) falls to half its same-cell value
/// (theory.md 6.4). Cost: O(N + M^3 log M) per sample, 72 M^3 bytes.
std::unique_ptr<Observer> make_correlations(const Scene& scene);
/// The high-speed tails of the speed distribution (theory.md 10.5): every sample, and each of
/// the observers.tallies_per_sample - 1 tallies between two samples, from observers.tails_from on,
/// adds each sphere's c = |v - u|/v_T, v_T = sqrt(2T/m) at that instant, to one histogram over
/// [0, observers.tail_range]. Every observers.every-th sample and the last one write its running
/// totals (tail_counts), the density f(c) = counts/(tallied speeds x shell volume), normalised to
/// 1 over all of velocity space (so a Maxwellian is pi^{-3/2} exp(-c^2)), and tail_tallies.
std::unique_ptr<Observer> make_velocity_tails(const Scene& scene);

/// The pressure's two series, for both pressure observers: p = (sum m v^2 + W/dt)/(3V) and
/// Z = p V/(n T), T = sum m |v - u|^2/(3 n) (sum_mu2; equal spheres pass sum m v^2 again).
/// The pair observers' r grid: writes the bin centres (m) once as pair_distribution_r (written: the
/// observer's flag).
void write_pair_r_grid(ObservableSink& sink, std::size_t bins, double width, double length_unit, bool& written);
/// The volume of the shell of r bin b (width in diameters), the ideal-gas count's factor of g(r).
double pair_shell_volume(std::size_t bin, double width);
void write_pressure(const SampleContext& c, ObservableSink& sink, const Units& units, double sum_mv2, double sum_mu2,
                    double n);
/// Mixtures ([[species]], docs/theory.md 11; chosen by make_energy, make_collisions and
/// make_pressure): the same series with each sphere's mass (T is the mixture's, from the
/// centre-of-mass velocity), plus temperature_species (T_k per species), temperature_ratio
/// (T_1/T_0, two species), collisions_species_pairs (cumulative, per unordered pair (0,0), (0,1),
/// ..., (1,1), ...) and contact_value_species_pairs (chi_ij implied by the interval's collisions,
/// theory.md 11.2). No sonine_a2: one Sonine coefficient of several species means nothing.
std::unique_ptr<Observer> make_mixture_energy(const Scene& scene);
std::unique_ptr<Observer> make_mixture_collisions(const Scene& scene);
std::unique_ptr<Observer> make_mixture_pressure(const Scene& scene);
/// Mixtures (chosen by make_pair_correlation): the total g(r) and each pair of species' partial
/// g_ab(r), `pair_distribution_species` (rows in pair order over the r grid pair_distribution_r).
std::unique_ptr<Observer> make_mixture_pair_correlation(const Scene& scene);
/// Mixtures (chosen by make_velocity_distribution): per species, the velocity-component and speed
/// densities scaled by sqrt(T_k/m_k) (`velocity_component_distribution_species`,
/// `speed_distribution_species`, one row per species) and each species' a2 (`sonine_a2_species`).
std::unique_ptr<Observer> make_mixture_velocity_distribution(const Scene& scene);

/// Sheared runs (shear.rate > 0, docs/theory.md 12.3): pressure_tensor (kinetic + collisional,
/// xx yy zz xy xz yz), pressure_tensor_kinetic, shear_stress (-P_xy), shear_viscosity (-P_xy/gamma),
/// normal_stress_difference_1 (P_xx - P_yy) and _2 (P_yy - P_zz), the shear-rate scaled
/// temperature_scaled and viscosity_scaled, velocity_profile (mean peculiar v_x per layer of y, at
/// velocity_profile_y), profile_chi2 and boundary_work.
std::unique_ptr<Observer> make_shear(const Scene& scene);
/// Sheared runs (chosen by make_pair_correlation): g(r) with the sheared minimum image.
std::unique_ptr<Observer> make_sheared_pair_correlation(const Scene& scene);

} // namespace gg::observers
