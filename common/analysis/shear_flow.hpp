#pragma once
// The steady uniform shear flow (USF) of smooth inelastic hard spheres (docs/theory.md 12): the
// state where viscous heating, -P_xy gamma, balances collisional cooling, (3/2) n T zeta. Three
// levels of kinetic theory, each named where its numbers are printed:
//
//  - "Enskog-Grad (theory.md 12.4)": Grad's closure of the Enskog moment equations of USF, the
//    kinetic pressure tensor's collision moment linear in its anisotropy (the Boltzmann Grad
//    moment times chi), the collisional transfer to first order in a* and in the anisotropy with
//    the Garzo-Dufty (1999) coefficients, and the streaming terms exact (nonlinear in a*); solved
//    by iteration. It reduces to the Boltzmann Grad solution below as phi -> 0 and to the Enskog
//    viscosity of Garzo-Dufty at e -> 1; the default theory of sheared runs. Its accuracy is
//    measured in studies/shear (theory.md 12.4 quotes it).
//  - "Enskog Navier-Stokes (Garzo-Dufty 1999)": the Enskog shear viscosity and cooling rate of
//    Garzo & Dufty, Phys. Rev. E 59, 5895 (1999), first Sonine order with a Maxwellian (a2 = 0),
//    in the energy balance eta gamma^2 = (3/2) n T zeta. Newtonian (no normal-stress differences,
//    no shear thinning), and its eta_k carries the -zeta/2 of a cooling reference state: it
//    overestimates the viscosity of the steady sheared gas increasingly as e falls (by ~80 % at
//    e = 0.5 in the dilute limit against the Grad solution). Printed for reference.
//  - "Boltzmann Grad (Santos-Garzo-Dufty 2004)": Grad's 13-moment solution of the Boltzmann
//    equation (dilute, chi = 1), non-Newtonian: P*_yy = P*_zz = 1 - zeta*/beta, eta* = (beta -
//    zeta*)/beta^2, a*^2 = (3/2) zeta* beta^2/(beta - zeta*), N1* = 3 zeta*/beta, with beta =
//    (1+e)(3-e)/4 and zeta* = (5/12)(1-e^2) (Santos, Garzo & Dufty, Phys. Rev. E 69, 061303
//    (2004), dilute limit; Brey, Ruiz-Montero & Moreno, Phys. Rev. E 55, 2846 (1997): within a few
//    % of DSMC of the Boltzmann equation for e >= 0.5). Only the dilute limit.
//
// Reduced quantities: nu0 = p/eta0 = (16/5) n sigma^2 sqrt(pi T/m) (eta0 = (5/16 sigma^2)
// sqrt(m T/pi), the elastic dilute viscosity), a* = gamma/nu0; the shear-rate scaled T* = T/(m
// sigma^2 gamma^2) = 25 pi/(9216 phi^2 a*^2) and eta_gamma = eta sigma/(m gamma).
#include <string>

namespace gg::analysis {

struct ShearState {
    std::string theory;     // which level
    double reduced_rate;    // a* = gamma/nu0 at the steady temperature
    double temperature;     // T* = T/(m sigma^2 gamma^2)
    double viscosity;       // eta/eta0(T), eta0 the elastic dilute viscosity at T
    double viscosity_rate;  // eta sigma/(m gamma)
    double pressure;        // p/(n T), p = tr P / 3
    double n1, n2;          // (P_xx - P_yy)/(n T), (P_yy - P_zz)/(n T)
};

/// Enskog-Grad steady USF (theory.md 12.4) at solid fraction phi, restitution e < 1.
ShearState usf_enskog_grad(double solid_fraction, double restitution);
/// How far the Enskog-Grad closure was measured off the engines (theory.md 12.5): one line for the
/// summary and `check`, beside its numbers.
const char* usf_enskog_grad_accuracy();
/// Enskog Navier-Stokes (Garzo-Dufty 1999) steady USF at solid fraction phi, restitution e < 1.
ShearState usf_enskog_ns(double solid_fraction, double restitution);
/// Boltzmann Grad (dilute) steady USF; phi only converts a* into T* (chi = 1).
ShearState usf_grad_dilute(double solid_fraction, double restitution);
/// The Garzo-Dufty (first Sonine, a2 = 0) Enskog shear viscosity eta/eta0 at phi and e; at e = 1
/// the Enskog viscosity of elastic spheres, 1/chi + 3.2 phi + 12.34 phi^2 chi (first Sonine).
double enskog_viscosity(double solid_fraction, double restitution);

} // namespace gg::analysis
