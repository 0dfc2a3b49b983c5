#include "analysis/fits.hpp"

#include <cmath>
#include <limits>

namespace gg::analysis {

PowerLawFit fit_power_law(const std::vector<double>& t, const std::vector<double>& e, double t_lo,
                          double t_hi) {
    PowerLawFit f;
    f.t_lo = t_lo;
    f.t_hi = t_hi;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    std::vector<double> xs, ys;
    for (std::size_t k = 0; k < t.size() && k < e.size(); ++k) {
        if (t[k] <= 0 || t[k] < t_lo || t[k] > t_hi || !(e[k] > 0)) continue;
        const double x = std::log(t[k]), y = std::log(e[k]);
        xs.push_back(x);
        ys.push_back(y);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    f.points = xs.size();
    if (f.points < 2) return f;
    const double n = static_cast<double>(f.points);
    const double den = n * sxx - sx * sx;
    if (den <= 0) {
        f.points = 0;
        return f;
    }
    const double slope = (n * sxy - sx * sy) / den;
    const double icpt = (sy - slope * sx) / n;
    f.exponent = -slope;
    f.prefactor = std::exp(icpt);
    double r2 = 0;
    for (std::size_t k = 0; k < xs.size(); ++k) {
        const double r = ys[k] - (icpt + slope * xs[k]);
        r2 += r * r;
    }
    f.rms_log_residual = std::sqrt(r2 / n);
    return f;
}

std::vector<double> local_exponent(const std::vector<double>& t, const std::vector<double>& e) {
    const std::size_t n = std::min(t.size(), e.size());
    std::vector<double> out(n, 0.0);
    auto ok = [&](std::size_t k) { return t[k] > 0 && e[k] > 0; };
    for (std::size_t k = 0; k < n; ++k) {
        std::size_t a = k > 0 ? k - 1 : k, b = k + 1 < n ? k + 1 : k;
        if (!ok(a)) a = k;
        if (!ok(b)) b = k;
        if (a == b || !ok(a) || !ok(b)) continue;
        out[k] = -(std::log(e[b]) - std::log(e[a])) / (std::log(t[b]) - std::log(t[a]));
    }
    return out;
}

namespace {
double haff_cost(const std::vector<double>& t, const std::vector<double>& r, double t_hi, double tau,
                 std::size_t* points = nullptr) {
    double c = 0;
    std::size_t p = 0;
    for (std::size_t k = 0; k < t.size() && k < r.size(); ++k) {
        if (t[k] <= 0 || t[k] > t_hi || !(r[k] > 0)) continue;
        const double d = std::log(r[k]) + 2.0 * std::log1p(t[k] / tau);
        c += d * d;
        ++p;
    }
    if (points) *points = p;
    return c;
}
} // namespace

HaffFit fit_haff(const std::vector<double>& t, const std::vector<double>& r, double t_hi) {
    HaffFit f;
    double tmin = std::numeric_limits<double>::infinity(), tmax = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] > 0 && t[k] <= t_hi) {
            tmin = std::min(tmin, t[k]);
            tmax = std::max(tmax, t[k]);
        }
    if (!(tmax > 0)) return f;
    // Coarse scan of ln tau over a wide range, then golden section around the best point.
    const double lo = std::log(tmin) - 10, hi = std::log(tmax) + 10;
    const int steps = 400;
    double best = lo, best_c = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= steps; ++s) {
        const double x = lo + (hi - lo) * s / steps;
        const double c = haff_cost(t, r, t_hi, std::exp(x));
        if (c < best_c) {
            best_c = c;
            best = x;
        }
    }
    double a = best - (hi - lo) / steps, b = best + (hi - lo) / steps;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = haff_cost(t, r, t_hi, std::exp(x1)), f2 = haff_cost(t, r, t_hi, std::exp(x2));
    for (int it = 0; it < 200 && b - a > 1e-12; ++it) {
        if (f1 < f2) {
            b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = haff_cost(t, r, t_hi, std::exp(x1));
        } else {
            a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = haff_cost(t, r, t_hi, std::exp(x2));
        }
    }
    f.tau = std::exp(0.5 * (a + b));
    const double c = haff_cost(t, r, t_hi, f.tau, &f.points);
    f.rms_log_residual = f.points ? std::sqrt(c / static_cast<double>(f.points)) : 0;
    f.no_cooling = f.tau > 100.0 * tmax;
    return f;
}

} // namespace gg::analysis
