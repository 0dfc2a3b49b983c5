#include "analysis/shear_flow.hpp"

#include <cmath>
#include <numbers>

#include "analysis/theory.hpp"

namespace gg::analysis {

namespace {
// T* = T/(m sigma^2 gamma^2) from a* = gamma/nu0, nu0 = (16/5) n sigma^2 sqrt(pi T/m), n sigma^3 = 6 phi/pi.
double scaled_temperature(double phi, double a_star) {
    return 25.0 * std::numbers::pi / (9216.0 * phi * phi * a_star * a_star);
}
// eta sigma/(m gamma) = eta* (5/16) sqrt(T*/pi).
double rate_viscosity(double eta_star, double t_star) { return eta_star * (5.0 / 16.0) * std::sqrt(t_star / std::numbers::pi); }
} // namespace

double enskog_viscosity(double phi, double e) {
    const double chi = theory::chi_cs(phi);
    const double zeta = 5.0 / 12.0 * chi * (1.0 - e * e);
    const double nu_eta = chi * (3.0 - e) * (1.0 + e) / 4.0;
    const double eta_k = (1.0 - 0.4 * (1.0 + e) * (1.0 - 3.0 * e) * phi * chi) / (nu_eta - 0.5 * zeta);
    const double kappa = 128.0 / (5.0 * std::numbers::pi) * phi * phi * chi * (1.0 + e);
    return eta_k * (1.0 + 0.8 * phi * chi * (1.0 + e)) + 0.6 * kappa;
}

ShearState usf_enskog_grad(double phi, double e) {
    // theory.md 12.4, in units of p_k = n T and nu0: the kinetic moments
    //   yy: nu_eta (P_yy - 1) = -zeta - (2/3) a P^c_xy,     xy: nu_eta P_xy = -a (P_yy - c),
    // the collisional transfer P^c_xy = k_c P_xy - (3/5) kappa a, and the energy balance
    // a (P_xy + P^c_xy) = -(3/2) zeta; nu_eta = chi beta, c = (2/5)(1+e)(1-3e) phi chi, k_c =
    // (4/5)(1+e) phi chi, kappa = (128/5 pi) phi^2 chi (1+e). A fixed point in P_yy (it moves by
    // O(a* P^c_xy) per pass and settles in a few dozen).
    const double chi = theory::chi_cs(phi);
    const double zeta = 5.0 / 12.0 * chi * (1.0 - e * e);
    const double nu = chi * (1.0 + e) * (3.0 - e) / 4.0;
    const double c = 0.4 * (1.0 + e) * (1.0 - 3.0 * e) * phi * chi, kc = 0.8 * (1.0 + e) * phi * chi;
    const double kappa = 128.0 / (5.0 * std::numbers::pi) * phi * phi * chi * (1.0 + e);
    double pyy = 1.0, a2 = 0.0, pxy = 0.0, pcxy = 0.0;
    for (int it = 0; it < 500; ++it) {
        a2 = 1.5 * zeta / ((1.0 + kc) * (pyy - c) / nu + 0.6 * kappa);
        const double a = std::sqrt(a2);
        pxy = -a * (pyy - c) / nu;
        pcxy = kc * pxy - 0.6 * kappa * a;
        const double next = 1.0 - (zeta + 2.0 / 3.0 * a * pcxy) / nu;
        const bool done = std::abs(next - pyy) < 1e-15;
        pyy = next;
        if (done) break;
    }
    const double a = std::sqrt(a2);
    ShearState s;
    s.theory = "Enskog-Grad (theory.md 12.4)";
    s.reduced_rate = a;
    s.temperature = scaled_temperature(phi, a);
    s.viscosity = a > 0.0 ? -(pxy + pcxy) / a : enskog_viscosity(phi, 1.0);
    s.viscosity_rate = rate_viscosity(s.viscosity, s.temperature);
    s.pressure = 1.0 + 2.0 * (1.0 + e) * phi * chi;
    s.n1 = (1.0 + kc) * (-2.0 * a * pxy / nu);
    s.n2 = 0.0;
    return s;
}

const char* usf_enskog_grad_accuracy() {
    return "approximate (measured against edmd, theory.md 12.5): T* within 2 % at phi 0.1 and 2-6 % high at phi 0.3 "
           "for e >= 0.9, 9-29 % high at e = 0.5-0.7; eta within 4 % for e >= 0.9, 6-14 % high at e = 0.5-0.7; N1 "
           "15-55 % low; p within 3 % for e >= 0.9, 12-15 % high at e = 0.5; N2 not computed (zero at this order)";
}

ShearState usf_enskog_ns(double phi, double e) {
    const double chi = theory::chi_cs(phi);
    const double zeta = 5.0 / 12.0 * chi * (1.0 - e * e);
    const double eta = enskog_viscosity(phi, e);
    ShearState s;
    s.theory = "Enskog Navier-Stokes (Garzo-Dufty 1999)";
    s.reduced_rate = std::sqrt(1.5 * zeta / eta);
    s.temperature = scaled_temperature(phi, s.reduced_rate);
    s.viscosity = eta;
    s.viscosity_rate = rate_viscosity(eta, s.temperature);
    s.pressure = 1.0 + 2.0 * (1.0 + e) * phi * chi;
    s.n1 = 0.0;
    s.n2 = 0.0;
    return s;
}

ShearState usf_grad_dilute(double phi, double e) {
    const double zeta = 5.0 / 12.0 * (1.0 - e * e);
    const double beta = (1.0 + e) * (3.0 - e) / 4.0;
    ShearState s;
    s.theory = "Boltzmann Grad (Santos-Garzo-Dufty 2004)";
    s.reduced_rate = std::sqrt(1.5 * zeta * beta * beta / (beta - zeta));
    s.temperature = scaled_temperature(phi, s.reduced_rate);
    s.viscosity = (beta - zeta) / (beta * beta);
    s.viscosity_rate = rate_viscosity(s.viscosity, s.temperature);
    s.pressure = 1.0;
    s.n1 = 3.0 * zeta / beta;
    s.n2 = 0.0;
    return s;
}

} // namespace gg::analysis
