#include "analysis/theory.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace gg::theory {

double chi_cs(double nu) { return (1.0 - 0.5 * nu) / std::pow(1.0 - nu, 3); }

double z_cs(double nu) { return 1.0 + 4.0 * nu * chi_cs(nu); }

double enskog_rate(double nu, double sigma, double m, double T) {
    return 24.0 * nu * chi_cs(nu) / std::sqrt(std::numbers::pi) * std::sqrt(T / m) / sigma;
}

double haff_tau(double nu, double e, double sigma, double m, double T0) {
    const double loss = 1.0 - e * e;
    if (loss <= 0.0) return std::numeric_limits<double>::infinity();
    return sigma * std::sqrt(std::numbers::pi * m / T0) / (4.0 * nu * chi_cs(nu) * loss);
}

double sonine_a2(double e) {
    return 16.0 * (1.0 - e) * (1.0 - 2.0 * e * e) /
           (81.0 - 17.0 * e + 30.0 * e * e * (1.0 - e));
}

double haff_tau_sonine(double nu, double e, double sigma, double m, double T0) {
    return haff_tau(nu, e, sigma, m, T0) / (1.0 + 3.0 * sonine_a2(e) / 16.0);
}

double haff_energy_ratio(double t, double tau) {
    const double x = 1.0 + t / tau;
    return 1.0 / (x * x);
}

double haff_collisions_per_particle(double t, double tau, double e) {
    return 6.0 / (1.0 - e * e) * std::log1p(t / tau);
}

double critical_box_size(double nu, double e) {
    if (e >= 1.0) return std::numeric_limits<double>::infinity();
    const double pi = std::numbers::pi;
    const double chi = chi_cs(nu);
    const double a2 = sonine_a2(e);
    const double zeta = 5.0 / 12.0 * chi * (1.0 - e * e) * (1.0 + 3.0 * a2 / 16.0);
    const double nu_eta = chi * (1.0 - 0.25 * (1.0 - e) * (1.0 - e)) * (1.0 - a2 / 32.0);
    const double eta_k =
        (1.0 - 0.4 * (1.0 + e) * (1.0 - 3.0 * e) * nu * chi) / (nu_eta - 0.5 * zeta);
    const double gamma = 128.0 / (5.0 * pi) * nu * nu * chi * (1.0 + e) * (1.0 - a2 / 16.0);
    const double eta = eta_k * (1.0 + 0.8 * nu * chi * (1.0 + e)) + 0.6 * gamma;
    const double k_perp = 96.0 / (5.0 * std::sqrt(pi)) * nu * std::sqrt(zeta / (2.0 * eta));
    return 2.0 * pi / k_perp;
}

RoughCooling rough_cooling(double nu, double e, double beta, double q) {
    RoughCooling r{};
    const double eta = q * (1.0 + beta) / (2.0 * (1.0 + q));
    r.A = (1.0 - e * e) / 4.0 + eta * (1.0 - eta);
    r.B = eta * eta / q;
    r.C = eta / q * (1.0 - eta / q);
    if (r.B > 0.0) {
        const double h = (r.A - r.C) / (2.0 * r.B);
        r.ratio = h + std::sqrt(h * h + 1.0);
    } else {
        r.ratio = 0.0;
    }
    r.G_factor = 32.0 * nu * chi_cs(nu) / std::sqrt(std::numbers::pi);
    return r;
}

std::vector<std::pair<double, double>> rough_temperatures(double nu, double e, double beta,
                                                          double t_tr0, double t_rot0,
                                                          const std::vector<double>& times,
                                                          double q) {
    const RoughCooling c = rough_cooling(nu, e, beta, q);
    const double G = c.G_factor; // reduced units sigma = m = 1
    auto rhs = [&](double tt, double tr, double& dtt, double& dtr) {
        const double s = G * std::sqrt(std::max(tt, 0.0));
        dtt = s * (-c.A * tt + c.B * tr);
        dtr = s * (c.B * tt - c.C * tr);
    };
    std::vector<std::pair<double, double>> out;
    double t = 0.0, tt = t_tr0, tr = t_rot0;
    for (double target : times) {
        while (t < target) {
            // Step limited by the current collision time so RK4 stays accurate on any scale.
            const double rate = G * std::sqrt(std::max(tt, 1e-300)) * (c.A + c.C + c.B + 1e-3);
            const double h = std::min(target - t, 0.01 / rate);
            double k1t, k1r, k2t, k2r, k3t, k3r, k4t, k4r;
            rhs(tt, tr, k1t, k1r);
            rhs(tt + 0.5 * h * k1t, tr + 0.5 * h * k1r, k2t, k2r);
            rhs(tt + 0.5 * h * k2t, tr + 0.5 * h * k2r, k3t, k3r);
            rhs(tt + h * k3t, tr + h * k3r, k4t, k4r);
            tt += h / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t);
            tr += h / 6.0 * (k1r + 2 * k2r + 2 * k3r + k4r);
            t += h;
        }
        out.emplace_back(tt, tr);
    }
    return out;
}

} // namespace gg::theory
