#pragma once
// Kinetic-theory predictions for homogeneous cooling of hard spheres in 3D.
// All formulas and their sources: docs/theory.md (section numbers below). Arguments are in
// any consistent unit system; T is the granular temperature in energy units, T = m<v_x^2>.
#include <utility>
#include <vector>

namespace gg::theory {

/// Carnahan-Starling pair correlation at contact, chi = (1 - nu/2)/(1 - nu)^3 (theory.md 1.1).
double chi_cs(double solid_fraction);
/// Carnahan-Starling compressibility Z = p/(nT) = 1 + 4 nu chi (theory.md 2.1).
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
/// White-noise driving (docs/theory.md 10): every velocity component diffuses, gaining variance
/// 2 D per unit time (D in m^2/s^3), so the injected power per particle is 3 m D and dT/dt = 2 m D.
/// Second Sonine coefficient of the driven steady state (van Noije & Ernst, Granular Matter 1, 57
/// (1998)): a2 = 16 (1 - e)(1 - 2 e^2) / (241 - 177 e + 30 e^2 (1 - e)).
double sonine_a2_driven(double restitution);
/// Steady temperature T = m <v_x^2> of smooth spheres driven with noise D: 2 m D = zeta(T) T with
/// zeta = (w_E/3)(1 - e^2)(1 + 3 a2/16), the Enskog cooling rate with the driven a2;
/// T = [sqrt(pi) m^{3/2} D sigma / (4 nu chi (1 - e^2)(1 + 3 a2/16))]^{2/3}. +inf for e = 1.
double driven_temperature(double solid_fraction, double restitution, double diameter, double mass, double noise);
/// The noise D whose steady temperature is T (the inverse of driven_temperature).
double driven_noise(double solid_fraction, double restitution, double diameter, double mass, double temperature);
/// The same balance for any mean loss of translational energy per collision, `loss` in units of T
/// (zeta = w_E loss / 3; smooth spheres: (1 - e^2)(1 + 3 a2/16); rough ones: WaltonCooling::a at
/// the driven ratio, docs/theory.md 10.6): T_s and the noise for a given T_s.
double driven_temperature_for_loss(double solid_fraction, double loss, double diameter, double mass, double noise);
double driven_noise_for_loss(double solid_fraction, double loss, double diameter, double mass, double temperature);
/// T(t) of the driven gas from T0: dT/dt = 2 m D - zeta(T) T (RK4, steps of 1 % of the fastest
/// relative change), at the requested times (ascending).
std::vector<double> driven_temperatures(double solid_fraction, double restitution, double diameter, double mass,
                                        double noise, double t0, const std::vector<double>& times);
/// High-speed tails of the scaled distribution f(c), c = |v|/sqrt(2T/m) (theory.md 10.5; van Noije &
/// Ernst, Granular Matter 1, 57 (1998)). At large c the Boltzmann-Enskog loss term, -pi c f per
/// unit of the cooling rate's scale, dominates the collision integral; mu2 = sqrt(2 pi)(1 - e^2)
/// (1 + 3 a2/16) is the cooling rate in the same units. Cooling state: the loss balances the
/// drift of the scaled variable, f ~ exp(-A c) with A = 3 pi / mu2 (HCS a2). White-noise driving:
/// it balances velocity diffusion, f ~ exp(-A c^{3/2}) with A = (2/3) sqrt(6 pi / mu2) (driven
/// a2). Both are +inf at e = 1 (no tail: the gas is Maxwellian).
double tail_coefficient_cooling(double restitution);
double tail_coefficient_driven(double restitution);
/// Haff's law E/E0 = (1 + t/tau)^-2.
double haff_energy_ratio(double t, double tau);
/// Collisions per particle up to t in Haff cooling, C = 6/(1 - e^2) ln(1 + t/tau) (1.4).
double haff_collisions_per_particle(double t, double tau, double restitution);
/// Critical box side for the transverse (shear) instability, L_c = 2 pi / k_perp, from Enskog
/// hydrodynamics with the Garzo-Dufty transport coefficients (theory.md 6.1), in diameters.
double critical_box_size(double solid_fraction, double restitution);
/// The same with the translational cooling coefficient `loss` in place of 1 - e^2 (the mean
/// loss of a pair's translational energy per collision in units of T_tr: rough spheres'
/// WaltonCooling::a); the transport coefficients stay the smooth-sphere ones.
double critical_box_size_for_rate(double solid_fraction, double restitution, double loss);

/// Rough spheres with constant tangential restitution beta (Huthmann-Zippelius, theory.md 3.3).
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

/// Rough spheres with Walton's rule (docs/theory.md, "Rough spheres with Coulomb friction"):
/// sliding contacts with Coulomb friction mu, sticking ones with tangential restitution beta0,
/// beta = min(beta0, -1 + mu (1 + e)(1 + 1/q)|g_n|/|g_t|), the rule edmd applies. Kinetic theory
/// under molecular chaos with Maxwellian translational and rotational velocities gives
///   dT_tr/dt = -(w_E(T_tr)/3) a(R) T_tr,   dT_rot/dt = (w_E(T_tr)/3) b(R) T_tr,   R = T_rot/T_tr,
/// with w_E the Enskog collision frequency and a, b the mean changes of the pair's translational
/// and rotational energy per collision in units of T_tr. For beta independent of the impact
/// (mu -> infinity) a = 4 (A - B R), b = 4 (B - C R) in Huthmann-Zippelius' coefficients; with
/// Coulomb sliding a and b have no closed form and are computed here by averaging the rule over
/// the impact geometry: 2^16 impacts of a Halton sequence (the same for every R, so a and b
/// are smooth in R; quadrature error ~0.1 %), tabulated for R from 0 to 999.
class WaltonCooling {
public:
    WaltonCooling(double restitution, double friction, double beta0, double q = 0.4);
    double a(double ratio) const; // -<dE_tr>/T_tr per collision
    double b(double ratio) const; // <dE_rot>/T_tr per collision
    /// The ratio R* = T_rot/T_tr that the cooling approaches: b(R*) + R* a(R*) = 0; infinity
    /// where T_rot/T_tr grows without bound (small Coulomb friction: rotation freezes).
    double asymptotic_ratio() const { return ratio_star_; }
    /// The ratio of a gas driven by white noise on the translations only (docs/theory.md 10.6): T_rot
    /// is steady where the collisions neither feed nor drain it, b(R) = 0; infinity if b > 0 at every R.
    double driven_ratio() const;
    /// Haff time of T_tr, T_tr = T0 / (1 + t/tau)^2 at fixed R: tau = 6 / (w_E(T0) a(R)).
    double haff_tau(double solid_fraction, double diameter, double mass, double t_tr0, double ratio) const;
    /// Integrates the two equations (RK4, steps a hundredth of a collision time); returns
    /// (T_tr, T_rot) at the requested times (ascending), in the units of the arguments.
    /// `heating`: a source 2 m D added to dT_tr/dt (white noise on the translations; 0 = cooling).
    std::vector<std::pair<double, double>> temperatures(double solid_fraction, double diameter, double mass,
                                                        double t_tr0, double t_rot0,
                                                        const std::vector<double>& times, double heating = 0.0) const;

private:
    bool in_tail(double ratio) const;
    double step_ = 0.0, ratio_star_ = 0.0, s_max_ = 0.0;
    std::vector<double> a_, b_;           // over u = R/(1 + R) up to R = 999; b / (1 + R)
    std::vector<double> a_tail_, b_tail_; // over s = 1/sqrt(R) from R = 999 to infinity
};

/// Walton's rule for viscoelastic spheres (docs/theory.md 9.5): the averages of WaltonCooling with
/// each impact's restitution e(q) of the viscoelastic contact (analysis::ViscoelasticRestitution),
/// q = beta_ve g_n^{1/5}, beta_ve = A (rho/m_eff)^{2/5} (SI). The means a and b then depend on T_tr
/// as well, through lambda = beta_ve (T_tr/m)^{1/10}: they are tabulated over R (the grid of
/// WaltonCooling) and ln lambda (16 points per decade, from lambda at 18 T0 down to 1e-20 T0;
/// colder gases use the last column, whose normal loss is then overestimated), with 2^14 impacts
/// per point (quadrature error ~0.3 %, tested against WaltonCooling's 2^16).
class ViscoelasticWaltonCooling {
public:
    ViscoelasticWaltonCooling(double beta_ve, double mass, double t_tr0, double friction, double beta0, double q = 0.4);
    double a(double ratio, double t_tr) const; // -<dE_tr>/T_tr per collision at T_tr
    double b(double ratio, double t_tr) const; // <dE_rot>/T_tr per collision at T_tr
    /// Haff time of T_tr at (T_tr, R): tau = 6 / (w_E(T_tr) a).
    double haff_tau(double solid_fraction, double diameter, double t_tr, double ratio) const;
    /// Integrates the two equations as WaltonCooling::temperatures does.
    std::vector<std::pair<double, double>> temperatures(double solid_fraction, double diameter, double t_tr0,
                                                        double t_rot0, const std::vector<double>& times) const;

private:
    double at(const std::vector<double>& table, const std::vector<double>& tail, double ratio, double t_tr) const;
    double beta_ve_ = 0, mass_ = 0, l0_ = 0, dl_ = 0, step_ = 0, s_max_ = 0;
    int columns_ = 0, grid_ = 0;
    std::vector<double> a_, b_;           // [column * grid_ + k]; b / (1 + R)
    std::vector<double> a_tail_, b_tail_; // [column * 9 + k] over s = 1/sqrt(R) beyond R = 999
};

} // namespace gg::theory
