#include "analysis/viscoelastic.hpp"

#include <limits>

#include "analysis/theory.hpp"

#include <algorithm>
#include <cmath>

namespace gg::analysis {

namespace {
// The right-hand side without the cut at F = 0: the steps stop where the force's sign changes,
// and integrating the smooth equation up to there keeps RK4's order (a cut inside the last step
// would cost it, ~1e-7 in e).
inline double accel(double x, double u, double q) { return -std::sqrt(std::max(x, 0.0)) * (x + 1.5 * q * u); }
} // namespace

double ViscoelasticRestitution::solve(double q, int steps_per_unit) {
    if (q <= 0.0) return 1.0;
    // Start off the singular point x = 0 by the series x = s - (2/5) q s^{5/2}, x' = 1 - q s^{3/2}
    // (error O(s^4)), with steps that grow with s up to 1/steps_per_unit: the x^{1/2} terms would
    // cost RK4 its order near 0 (a fixed step from 0 leaves ~1e-7 in e).
    const double s0 = 1e-9;
    double x = s0 - 0.4 * q * std::pow(s0, 2.5), u = 1.0 - q * std::pow(s0, 1.5), s = s0;
    const double h_max = 1.0 / steps_per_unit;
    // The elastic contact lasts 3.218 units; damped ones longer.
    for (long k = 0; k < 400L * steps_per_unit; ++k) {
        const double h = std::min(h_max, 0.01 * s);
        s += h;
        const double k1x = u, k1u = accel(x, u, q);
        const double k2x = u + 0.5 * h * k1u, k2u = accel(x + 0.5 * h * k1x, u + 0.5 * h * k1u, q);
        const double k3x = u + 0.5 * h * k2u, k3u = accel(x + 0.5 * h * k2x, u + 0.5 * h * k2u, q);
        const double k4x = u + h * k3u, k4u = accel(x + h * k3x, u + h * k3u, q);
        const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
        const double un = u + h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
        // The contact ends where g = x + (3/2) q x' (the force's sign) falls through 0 (or x
        // through 0 when q is tiny).
        const double g1 = xn + 1.5 * q * un;
        if (u < 0.0 && (g1 <= 0.0 || xn <= 0.0)) {
            // Bisection on the cubic Hermite interpolant of x(s) over the step for the zero of g
            // (or of x), and x' there from the same cubic (error O(h^3)).
            auto xs = [&](double t) {
                const double t2 = t * t, t3 = t2 * t;
                return (2 * t3 - 3 * t2 + 1) * x + (t3 - 2 * t2 + t) * h * u + (-2 * t3 + 3 * t2) * xn + (t3 - t2) * h * un;
            };
            auto us = [&](double t) {
                const double t2 = t * t;
                return ((6 * t2 - 6 * t) * x + (3 * t2 - 4 * t + 1) * h * u + (-6 * t2 + 6 * t) * xn +
                        (3 * t2 - 2 * t) * h * un) / h;
            };
            const bool by_force = g1 <= 0.0;
            auto gs = [&](double t) { return by_force ? xs(t) + 1.5 * q * us(t) : xs(t); };
            double lo = 0.0, hi = 1.0;
            for (int it = 0; it < 60; ++it) {
                const double mid = 0.5 * (lo + hi);
                (gs(mid) > 0.0 ? lo : hi) = mid;
            }
            return -us(0.5 * (lo + hi));
        }
        x = xn;
        u = un;
    }
    return 0.0; // still in contact after 400 units: fully damped
}

ViscoelasticRestitution::ViscoelasticRestitution() {
    // ln q from ln 1e-4 to ln 30 (e(30) = 0.0023), 100 points per decade. Below 1e-4 the series
    // 1 - e = c1 q - c2 q^2 (c2 from the first point) is exact to 1e-12, where the direct
    // solution's ~1e-10 absolute error would be a large part of 1 - e.
    q_min_ = 1e-4;
    q_max_ = 30.0;
    const int per_decade = 100;
    const int n = static_cast<int>(std::lround(std::log10(q_max_ / q_min_) * per_decade)) + 1;
    lq0_ = std::log(q_min_);
    dlq_ = (std::log(q_max_) - lq0_) / (n - 1);
    f_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const double q = std::exp(lq0_ + i * dlq_);
        f_[static_cast<std::size_t>(i)] = (1.0 - solve(q)) / q;
    }
}

const ViscoelasticRestitution& ViscoelasticRestitution::get() {
    static const ViscoelasticRestitution table;
    return table;
}

double ViscoelasticRestitution::operator()(double q) const {
    if (!(q > 0.0)) return 1.0;
    // (1 - e)/q -> c1 linearly in q below the table.
    if (q <= q_min_) return 1.0 - q * (kC1 + (f_[0] - kC1) * q / q_min_);
    const double pos = std::min((std::log(q) - lq0_) / dlq_, static_cast<double>(f_.size() - 1) - 1e-12);
    const auto i = static_cast<std::size_t>(pos);
    const double t = pos - static_cast<double>(i);
    // Four-point Lagrange interpolation in ln q (error O(h^4)), extrapolated linearly at the ends.
    const std::size_t n = f_.size();
    const double p1 = f_[i], p2 = f_[std::min(i + 1, n - 1)];
    const double p0 = i > 0 ? f_[i - 1] : 2 * p1 - p2;
    const double p3 = i + 2 < n ? f_[i + 2] : 2 * p2 - p1;
    const double f = -p0 * t * (t - 1) * (t - 2) / 6 + p1 * (t + 1) * (t - 1) * (t - 2) / 2 -
                     p2 * (t + 1) * t * (t - 2) / 2 + p3 * (t + 1) * t * (t - 1) / 6;
    return std::max(0.0, 1.0 - q * f);
}

double ViscoelasticRestitution::q_of(double e) const {
    if (e >= 1.0) return 0.0;
    double lo = 0.0, hi = q_max_;
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        ((*this)(mid) > e ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

double hertz_rho_over_mass(double young, double poisson, double sigma, double mass) {
    const double r_eff = 0.25 * sigma, m_eff = 0.5 * mass;
    return 2.0 * young * std::sqrt(r_eff) / (3.0 * (1.0 - poisson * poisson)) / m_eff;
}

namespace {
// <1 - e(g)^2> over the collisions weighted by the energy they carry: g^2 times the normal-speed
// distribution of colliding pairs p(g) = (g/s^2) exp(-g^2/(2 s^2)), s^2 = 2T/m. With y = g^2/(2 s^2)
// the weight is y exp(-y) dy, and e depends on kappa = beta s^{1/5} alone: L = F(kappa) with
// F(kappa) = int (1 - e(kappa (2y)^{1/10})^2) y exp(-y) dy, tabulated once on ln kappa (midpoint
// rule in u = y^{1/2} on [0, 8], 2000 points: 1e-9 against 8000).
class LossTable {
public:
    static const LossTable& get() {
        static const LossTable t;
        return t;
    }
    double operator()(double kappa) const {
        if (!(kappa > 0.0)) return 0.0;
        if (kappa <= k_min_) return kappa * f_[0]; // linear in kappa below: first order in q
        const double pos = std::min((std::log(kappa) - lk0_) / dlk_, static_cast<double>(f_.size() - 1) - 1e-12);
        const auto i = static_cast<std::size_t>(pos);
        const double t = pos - static_cast<double>(i);
        return kappa * ((1.0 - t) * f_[i] + t * f_[i + 1]) ; // F/kappa varies slowly: linear is 1e-6
    }

private:
    LossTable() {
        k_min_ = 1e-8;
        const double k_max = ViscoelasticRestitution::get().q_max() / 2.0;
        const int n = static_cast<int>(std::log10(k_max / k_min_) * 200) + 2;
        lk0_ = std::log(k_min_);
        dlk_ = (std::log(k_max) - lk0_) / (n - 1);
        f_.resize(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
            const double kappa = std::exp(lk0_ + i * dlk_);
            f_[static_cast<std::size_t>(i)] = integral(kappa) / kappa;
        }
    }
    static double integral(double kappa) {
        const auto& e_of = ViscoelasticRestitution::get();
        const int n = 2000;
        const double du = 8.0 / n;
        double sum = 0.0;
        for (int i = 0; i < n; ++i) {
            const double u = (i + 0.5) * du, y = u * u;
            const double e = e_of(kappa * std::pow(2.0 * y, 0.1));
            sum += (1.0 - e * e) * y * std::exp(-y) * 2.0 * u * du;
        }
        return sum;
    }
    double k_min_ = 0, lk0_ = 0, dlk_ = 0;
    std::vector<double> f_;
};
} // namespace

double viscoelastic_collision_loss(double kappa) { return LossTable::get()(kappa); }

double viscoelastic_driven_noise(double nu, double sigma, double m, double beta, double temperature) {
    const double zeta = theory::enskog_rate(nu, sigma, m, temperature) *
                        viscoelastic_collision_loss(beta * std::pow(2.0 * temperature / m, 0.1)) / 3.0;
    return zeta * temperature / (2.0 * m);
}

double viscoelastic_driven_temperature(double nu, double sigma, double m, double beta, double noise) {
    if (!(noise > 0.0)) return 0.0;
    // ln T in [-700, 700] (any double-precision temperature), bisected to double precision.
    double lo = -700.0, hi = 700.0;
    auto excess = [&](double lt) { return viscoelastic_driven_noise(nu, sigma, m, beta, std::exp(lt)) - noise; };
    if (excess(hi) < 0.0) return std::numeric_limits<double>::infinity();
    if (excess(lo) > 0.0) return 0.0;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, std::fabs(lo)); ++it) {
        const double mid = 0.5 * (lo + hi);
        (excess(mid) > 0.0 ? hi : lo) = mid;
    }
    return std::exp(0.5 * (lo + hi));
}

} // namespace gg::analysis
