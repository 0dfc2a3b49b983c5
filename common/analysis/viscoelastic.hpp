#pragma once
// Viscoelastic spheres (Brilliantov, Spahn, Hertzsch & Poschel, PRE 53, 5382 (1996); docs/theory.md
// 9): the Hertz force with the Kuwabara-Kono dissipative term,
//   F = rho xi^{3/2} + (3/2) A rho xi^{1/2} dxi/dt,   rho = 2 Y sqrt(R_eff) / (3 (1 - nu^2)),
// never attractive (F is cut at 0: the surfaces part when it vanishes, before xi returns to 0,
// as in Schwager & Poschel, PRE 78, 051304 (2008)). With m_eff xi'' = -F, xi(0) = 0,
// xi'(0) = v, the restitution depends on one number only,
//   q = A (rho/m_eff)^{2/5} v^{1/5}        (xi = X x, t = T s with T = (rho/m_eff)^{-2/5} v^{-1/5}):
//   x'' = -x^{3/2} - (3/2) q x^{1/2} x',   x(0) = 0, x'(0) = 1,   e(q) = -x' when F = 0.
// e(q) = 1 - c1 q + O(q^2), c1 = 3 (2/5) B(3/5, 3/2) (5/4)^{3/5} = 1.73017 (the first term of
// Brilliantov et al.: C1 A alpha^{2/5} v^{1/5} with C1 = 1.15344 = c1 / (3/2)).
// This file solves that equation once per process (RK4 with 1250 steps per unit, ~4000 per
// contact, at 60 values of q per decade from 1e-6 to 30) and interpolates: the exact e(q) of the model to ~1e-9, for every material, not a fit.
#include <vector>

namespace gg::analysis {

class ViscoelasticRestitution {
public:
    /// The table, built on first use (~30 ms).
    static const ViscoelasticRestitution& get();
    /// Restitution at q = A (rho/m_eff)^{2/5} v^{1/5} >= 0 (monotonic, 1 at q = 0, -> 0 as q grows).
    double operator()(double q) const;
    /// The q at which the restitution is e, for e in (e(q_max), 1).
    double q_of(double e) const;
    /// Direct solution of the contact equation (no table): the reference the table is checked with.
    static double solve(double q, int steps_per_unit = 1250);
    static constexpr double kC1 = 1.7301732; // the first-order coefficient above
    double q_max() const { return q_max_; }
    double e_min() const { return (*this)(q_max_); }

private:
    ViscoelasticRestitution();
    double lq0_ = 0, dlq_ = 0, q_min_ = 0, q_max_ = 0;
    std::vector<double> f_; // (1 - e)/q on a uniform grid in ln q
};

/// <1 - e(g)^2> over a Maxwellian gas's collisions, weighted by the energy they carry (docs/theory.md
/// 9.2), as a function of kappa = beta (2T/m)^{1/10} (beta = A (rho/m_eff)^{2/5}); tabulated once.
double viscoelastic_collision_loss(double kappa);

/// Smooth viscoelastic spheres driven by white noise D (docs/theory.md 10.7): 2 m D = zeta(T) T with
/// zeta = (w_E/3) <1 - e^2>(kappa(T)), Maxwellian. The noise for a steady T, and the steady T for
/// a noise (bisection in ln T; zeta(T) T grows monotonically with T). SI or any consistent units.
double viscoelastic_driven_noise(double solid_fraction, double diameter, double mass, double beta, double temperature);
double viscoelastic_driven_temperature(double solid_fraction, double diameter, double mass, double beta, double noise);

/// rho / m_eff of two equal spheres of diameter sigma and mass m (R_eff = sigma/4, m_eff = m/2).
double hertz_rho_over_mass(double young, double poisson, double sigma, double mass);

} // namespace gg::analysis
