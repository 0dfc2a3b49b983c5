#pragma once
// Kinetic theory of hard-sphere mixtures (docs/theory.md 11): the BMCSL contact values and
// equation of state of the elastic mixture, Enskog collision rates per pair of species, and the
// cooling rates and temperature ratio of the inelastic mixture's homogeneous cooling state in
// the Maxwellian approximation of Garzo & Dufty, PRE 60, 5706 (1999). Any consistent units;
// T is a temperature in energy units, T_i = m_i <v_x^2>_i.
#include <cstddef>
#include <utility>
#include <vector>

namespace gg::theory {

struct MixtureSpecies {
    double number_density; // n_i
    double diameter;       // sigma_i
    double mass;           // m_i
};

/// Solid fraction xi_3 = (pi/6) sum n_i sigma_i^3.
double mixture_solid_fraction(const std::vector<MixtureSpecies>& s);
/// BMCSL contact value of the pair (i, j) (Boublik 1970; Mansoori et al. 1971; theory.md 11.1):
/// chi_ij = 1/(1 - xi3) + 3 xi2 D_ij/(1 - xi3)^2 + 2 xi2^2 D_ij^2/(1 - xi3)^3, D_ij = s_i s_j/(s_i + s_j),
/// xi_k = (pi/6) sum n_l sigma_l^k. Equal spheres: Carnahan-Starling.
double bmcsl_contact(const std::vector<MixtureSpecies>& s, int i, int j);
/// Pressure of the elastic mixture at temperature T (virial route with the BMCSL contact values):
/// p = n T + (2 pi/3) T sum_ij n_i n_j sigma_ij^3 chi_ij (theory.md 11.1).
double bmcsl_pressure(const std::vector<MixtureSpecies>& s, double temperature);
/// Collisions per unit volume and time between species i and j (i != j), or among species i
/// (i == j, each pair once), of Maxwellians at temperatures t_i, t_j with contact value chi:
/// n_i n_j chi sigma_ij^2 sqrt(8 pi (T_i/m_i + T_j/m_j)), halved for i == j (theory.md 11.2).
double pair_collision_rate(const std::vector<MixtureSpecies>& s, int i, int j, double chi, double t_i, double t_j);
/// Cooling rate zeta_i (dT_i/dt = -zeta_i T_i from collisions) of species i with Maxwellians at
/// the temperatures `t`, all pairs with restitution e and BMCSL contact values (Garzo & Dufty
/// 1999, Maxwellian approximation; theory.md 11.3):
/// zeta_i = (8 sqrt(pi)/3) sum_j n_j mu_ji chi_ij sigma_ij^2 (2 T_i/m_i + 2 T_j/m_j)^{1/2} (1 + e)
///          [1 - (mu_ji/2)(1 + e)(1 + m_i T_j/(m_j T_i))],   mu_ji = m_j/(m_i + m_j).
double mixture_cooling_rate(const std::vector<MixtureSpecies>& s, int i, const std::vector<double>& t, double e);
/// The same with a restitution e_ij per unordered pair of species, `e` in the pair order (0,0), (0,1),
/// ..., (1,1), ... (species.hpp).
double mixture_cooling_rate(const std::vector<MixtureSpecies>& s, int i, const std::vector<double>& t,
                            const std::vector<double>& e);
/// HCS temperature ratio T_1/T_0 of a binary mixture (two species) with restitution e (or e_ij per
/// pair): the root of zeta_0 = zeta_1 (theory.md 11.3); 1 for e = 1.
double hcs_temperature_ratio(const std::vector<MixtureSpecies>& s, double e);
double hcs_temperature_ratio(const std::vector<MixtureSpecies>& s, const std::vector<double>& e);
/// The mixture's HCS cooling rate at mixture temperature T = x_0 T_0 + x_1 T_1 with the HCS ratio
/// (binary), or with equal temperatures (more species: the ratios are not solved for).
double mixture_hcs_cooling_rate(const std::vector<MixtureSpecies>& s, double e, double temperature);
double mixture_hcs_cooling_rate(const std::vector<MixtureSpecies>& s, const std::vector<double>& e, double temperature);
/// Index of the unordered pair (i, j) of k species in the pair order above.
inline std::size_t mixture_pair(int i, int j, int k) {
    if (i > j) std::swap(i, j);
    return static_cast<std::size_t>(i * k - i * (i - 1) / 2 + (j - i));
}
/// Collisions per particle per unit time at a common temperature T (BMCSL contact values).
double mixture_collision_rate(const std::vector<MixtureSpecies>& s, double temperature);

} // namespace gg::theory
