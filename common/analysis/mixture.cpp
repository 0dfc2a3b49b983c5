#include "analysis/mixture.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gg::theory {
namespace {
double xi(const std::vector<MixtureSpecies>& s, int k) {
    double x = 0.0;
    for (const auto& a : s) x += a.number_density * std::pow(a.diameter, k);
    return std::numbers::pi / 6.0 * x;
}
double sigma_ij(const std::vector<MixtureSpecies>& s, int i, int j) {
    return 0.5 * (s[i].diameter + s[j].diameter);
}
} // namespace

double mixture_solid_fraction(const std::vector<MixtureSpecies>& s) { return xi(s, 3); }

double bmcsl_contact(const std::vector<MixtureSpecies>& s, int i, int j) {
    const double x2 = xi(s, 2), x3 = xi(s, 3), w = 1.0 - x3;
    const double d = s[i].diameter * s[j].diameter / (s[i].diameter + s[j].diameter);
    return 1.0 / w + 3.0 * x2 * d / (w * w) + 2.0 * x2 * x2 * d * d / (w * w * w);
}

double bmcsl_pressure(const std::vector<MixtureSpecies>& s, double t) {
    double n = 0.0, sum = 0.0;
    const int k = static_cast<int>(s.size());
    for (int i = 0; i < k; ++i) {
        n += s[i].number_density;
        for (int j = 0; j < k; ++j) {
            const double sij = sigma_ij(s, i, j);
            sum += s[i].number_density * s[j].number_density * sij * sij * sij * bmcsl_contact(s, i, j);
        }
    }
    return n * t + 2.0 * std::numbers::pi / 3.0 * t * sum;
}

double pair_collision_rate(const std::vector<MixtureSpecies>& s, int i, int j, double chi, double t_i, double t_j) {
    const double sij = sigma_ij(s, i, j);
    const double r = s[i].number_density * s[j].number_density * chi * sij * sij *
                     std::sqrt(8.0 * std::numbers::pi * (t_i / s[i].mass + t_j / s[j].mass));
    return i == j ? 0.5 * r : r;
}

double mixture_cooling_rate(const std::vector<MixtureSpecies>& s, int i, const std::vector<double>& t,
                            const std::vector<double>& e_pairs) {
    double z = 0.0;
    const double mi = s[i].mass;
    const int k = static_cast<int>(s.size());
    for (int j = 0; j < k; ++j) {
        const double e = e_pairs[mixture_pair(i, j, k)];
        const double mj = s[j].mass, mu_ji = mj / (mi + mj), sij = sigma_ij(s, i, j);
        const double g = std::sqrt(2.0 * t[i] / mi + 2.0 * t[j] / mj);
        z += s[j].number_density * mu_ji * bmcsl_contact(s, i, j) * sij * sij * g * (1.0 + e) *
             (1.0 - 0.5 * mu_ji * (1.0 + e) * (1.0 + mi * t[j] / (mj * t[i])));
    }
    return 8.0 * std::sqrt(std::numbers::pi) / 3.0 * z;
}
double mixture_cooling_rate(const std::vector<MixtureSpecies>& s, int i, const std::vector<double>& t, double e) {
    return mixture_cooling_rate(s, i, t, std::vector<double>(s.size() * (s.size() + 1) / 2, e));
}

double hcs_temperature_ratio(const std::vector<MixtureSpecies>& s, const std::vector<double>& e) {
    if (s.size() != 2) throw std::invalid_argument("hcs_temperature_ratio: a binary mixture is needed");
    bool elastic = true;
    for (double x : e) elastic = elastic && x >= 1.0;
    if (elastic) return 1.0;
    // f(g) = zeta_0 - zeta_1 at T_0 = 1, T_1 = g: as g -> 0 the cold species 1 is heated by the
    // hot one (zeta_1 -> -inf, f > 0), as g -> inf it heats species 0 (zeta_0 < 0 < zeta_1, f < 0);
    // bisection in log g.
    auto f = [&](double g) {
        const std::vector<double> t{1.0, g};
        return mixture_cooling_rate(s, 0, t, e) - mixture_cooling_rate(s, 1, t, e);
    };
    double lo = 1e-6, hi = 1e6;
    if (!(f(lo) > 0.0 && f(hi) < 0.0)) throw std::runtime_error("hcs_temperature_ratio: no root in [1e-6, 1e6]");
    for (int k = 0; k < 200; ++k) {
        const double mid = std::sqrt(lo * hi);
        (f(mid) > 0.0 ? lo : hi) = mid;
        if (hi / lo - 1.0 < 1e-14) break;
    }
    return std::sqrt(lo * hi);
}
double hcs_temperature_ratio(const std::vector<MixtureSpecies>& s, double e) {
    return hcs_temperature_ratio(s, std::vector<double>(s.size() * (s.size() + 1) / 2, e));
}

double mixture_hcs_cooling_rate(const std::vector<MixtureSpecies>& s, const std::vector<double>& e, double temperature) {
    double n = 0.0;
    for (const auto& a : s) n += a.number_density;
    std::vector<double> t(s.size(), temperature);
    if (s.size() == 2) {
        const double g = hcs_temperature_ratio(s, e);
        const double x0 = s[0].number_density / n, x1 = s[1].number_density / n;
        t[0] = temperature / (x0 + x1 * g);
        t[1] = g * t[0];
    }
    // All zeta_i are equal in the HCS (binary); otherwise the mixture's is the x-weighted
    // temperature loss: zeta = sum x_i zeta_i T_i / T.
    double z = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        z += s[i].number_density / n * mixture_cooling_rate(s, static_cast<int>(i), t, e) * t[i] / temperature;
    return z;
}
double mixture_hcs_cooling_rate(const std::vector<MixtureSpecies>& s, double e, double temperature) {
    return mixture_hcs_cooling_rate(s, std::vector<double>(s.size() * (s.size() + 1) / 2, e), temperature);
}

double mixture_collision_rate(const std::vector<MixtureSpecies>& s, double temperature) {
    double n = 0.0, r = 0.0;
    const int k = static_cast<int>(s.size());
    for (int i = 0; i < k; ++i) {
        n += s[i].number_density;
        for (int j = i; j < k; ++j) r += pair_collision_rate(s, i, j, bmcsl_contact(s, i, j), temperature, temperature);
    }
    return 2.0 * r / n;
}

} // namespace gg::theory
