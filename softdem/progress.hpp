#pragma once
// softdem's progress estimate for a run that stops at a collision count (the driver's ETA).
#include <algorithm>
#include <cmath>

namespace gg::softdem {

/// The fraction of a collision-count run done at time t with c of c_stop contacts and the current
/// contact rate r (per unit time). A cooling gas collides ever more slowly, so the count is not
/// the fraction of the steps: the count is taken to follow Haff's c(t) = A ln(1 + t/tau), whose
/// A and tau follow from c and r at t (c/r = (tau + t) ln(1 + t/tau)), and the fraction is t over
/// the time at which it reaches c_stop; a constant rate (driven, elastic) gives c/c_stop.
inline double collision_stop_fraction(double t, double c, double r, double c_stop) {
    if (!(t > 0 && c > 0 && r > 0) || !std::isfinite(c_stop)) return c / c_stop;
    // x = t/tau solves g(x) = (1 + x) ln(1 + x)/x = c/(r t), g increasing from 1 at x = 0.
    const double target = c / (r * t);
    if (!(target > 1.0 + 1e-9)) return c / c_stop;
    auto g = [](double x) { return (1.0 + x) * std::log1p(x) / x; };
    double lo = 1e-12, hi = 1.0;
    while (g(hi) < target && hi < 1e300) hi *= 2.0;
    for (int k = 0; k < 200 && hi - lo > 1e-12 * hi; ++k) {
        const double mid = 0.5 * (lo + hi);
        (g(mid) < target ? lo : hi) = mid;
    }
    const double x = 0.5 * (lo + hi), tau = t / x, a = r * (tau + t);
    const double t_stop = tau * std::expm1(std::min(c_stop / a, 700.0));
    return t_stop > 0 ? t / t_stop : c / c_stop;
}

} // namespace gg::softdem
