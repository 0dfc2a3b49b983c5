#include "analysis/theory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "analysis/step_budget.hpp"
#include "analysis/viscoelastic.hpp"
#include "rng.hpp"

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

double sonine_a2_driven(double e) {
    return 16.0 * (1.0 - e) * (1.0 - 2.0 * e * e) / (241.0 - 177.0 * e + 30.0 * e * e * (1.0 - e));
}

namespace {
// The dimensionless cooling rate of the scaled Boltzmann equation, first Sonine order.
double mu2(double e, double a2) { return std::sqrt(2.0 * std::numbers::pi) * (1.0 - e * e) * (1.0 + 3.0 * a2 / 16.0); }
double or_inf(double a) { return std::isfinite(a) && a > 0.0 ? a : std::numeric_limits<double>::infinity(); }
} // namespace

double tail_coefficient_cooling(double e) { return or_inf(3.0 * std::numbers::pi / mu2(e, sonine_a2(e))); }

double tail_coefficient_driven(double e) {
    return or_inf(2.0 / 3.0 * std::sqrt(6.0 * std::numbers::pi / mu2(e, sonine_a2_driven(e))));
}

namespace {
// zeta(T) T = k T^{3/2} for the driven gas: k = 8 nu chi (1 - e^2)(1 + 3 a2/16) / (sqrt(pi m) sigma)
// for smooth spheres, 8 nu chi loss / (sqrt(pi m) sigma) for a given loss per collision (each
// written as it always was, so that the smooth spheres' numbers keep their bits).
double driven_loss_coefficient(double nu, double e, double sigma, double m) {
    return 8.0 * nu * chi_cs(nu) * (1.0 - e * e) * (1.0 + 3.0 * sonine_a2_driven(e) / 16.0) /
           (std::sqrt(std::numbers::pi * m) * sigma);
}
double loss_coefficient(double nu, double loss, double sigma, double m) {
    return 8.0 * nu * chi_cs(nu) * loss / (std::sqrt(std::numbers::pi * m) * sigma);
}
// The balance 2 m D = k T^{3/2} solved for T, or for D.
double steady_temperature(double k, double m, double noise) {
    if (!(k > 0.0)) return std::numeric_limits<double>::infinity();
    return std::pow(2.0 * m * noise / k, 2.0 / 3.0);
}
double steady_noise(double k, double m, double temperature) { return k * std::pow(temperature, 1.5) / (2.0 * m); }
} // namespace

double driven_temperature(double nu, double e, double sigma, double m, double noise) {
    return steady_temperature(driven_loss_coefficient(nu, e, sigma, m), m, noise);
}
double driven_noise(double nu, double e, double sigma, double m, double temperature) {
    return steady_noise(driven_loss_coefficient(nu, e, sigma, m), m, temperature);
}
double driven_temperature_for_loss(double nu, double loss, double sigma, double m, double noise) {
    return steady_temperature(loss_coefficient(nu, loss, sigma, m), m, noise);
}
double driven_noise_for_loss(double nu, double loss, double sigma, double m, double temperature) {
    return steady_noise(loss_coefficient(nu, loss, sigma, m), m, temperature);
}

std::vector<double> driven_temperatures(double nu, double e, double sigma, double m, double noise, double t0,
                                        const std::vector<double>& times) {
    const double k = driven_loss_coefficient(nu, e, sigma, m), gain = 2.0 * m * noise;
    auto f = [&](double T) { return gain - k * std::pow(std::max(T, 0.0), 1.5); };
    std::vector<double> out;
    out.reserve(times.size());
    double t = 0.0, T = t0;
    StepBudget budget;
    for (double target : times) {
        while (t < target && budget.open()) {
            const double rate = std::max(1.5 * k * std::sqrt(std::max(T, 0.0)), gain / std::max(T, 1e-300));
            const double h = std::min(target - t, 0.01 / rate);
            if (!budget.allows(t, h)) {
                T = std::numeric_limits<double>::quiet_NaN(); // not computed from here on (step_budget.hpp)
                break;
            }
            const double k1 = f(T), k2 = f(T + 0.5 * h * k1), k3 = f(T + 0.5 * h * k2), k4 = f(T + h * k3);
            T += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
            t += h;
        }
        out.push_back(T);
    }
    return out;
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
    return critical_box_size_for_rate(nu, e, 1.0 - e * e);
}

double critical_box_size_for_rate(double nu, double e, double loss) {
    if (!(loss > 0.0)) return std::numeric_limits<double>::infinity();
    const double pi = std::numbers::pi;
    const double chi = chi_cs(nu);
    const double a2 = sonine_a2(e);
    const double zeta = 5.0 / 12.0 * chi * loss * (1.0 + 3.0 * a2 / 16.0);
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

namespace {
// RK4 for the pair (T_tr, T_rot): `rhs(tt, tr, dtt, dtr)` gives the derivatives and `rate(tt)`
// the collision frequency that limits the step (a hundredth of a collision time, so the
// integration is accurate on any time scale). Returns the pair at the requested times.
template <class Rhs, class Rate>
std::vector<std::pair<double, double>> integrate_temperatures(Rhs rhs, Rate rate, double tt, double tr,
                                                              const std::vector<double>& times) {
    std::vector<std::pair<double, double>> out;
    double t = 0.0;
    StepBudget budget;
    for (double target : times) {
        while (t < target && tt > 0.0 && budget.open()) {
            const double h = std::min(target - t, 0.01 / rate(tt));
            if (!budget.allows(t, h)) { // not computed from here on (step_budget.hpp)
                tt = tr = std::numeric_limits<double>::quiet_NaN();
                break;
            }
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
} // namespace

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
    auto rate = [&](double tt) { return G * std::sqrt(std::max(tt, 1e-300)) * (c.A + c.C + c.B + 1e-3); };
    return integrate_temperatures(rhs, rate, t_tr0, t_rot0, times);
}

namespace {
// Linear interpolation in a table y[k] at x = k * step (clamped to the table).
double interpolate(const std::vector<double>& y, double step, double x) {
    const double u = std::clamp(x / step, 0.0, static_cast<double>(y.size() - 1));
    const auto k = std::min(static_cast<std::size_t>(u), y.size() - 2);
    const double f = u - static_cast<double>(k);
    return y[k] + f * (y[k + 1] - y[k]);
}
constexpr double kMaxU = 0.999; // the main table: R up to 999
// Beyond R = 999 (Coulomb sliding lets T_rot/T_tr grow for ever) the tables go on over s = 1/sqrt(R)
// from s(999) down to s = 0, R -> infinity: there the tangential impulse of a sliding impact tends to
// mu (1 + e) g_n / 2, a to its finite limit and b/(1 + R) to zero like s, so both are smooth in s
// and kTail points interpolate them linearly to ~1e-5 (second differences in s). s = 0 is evaluated
// at R = 1e200, infinity to double precision (the spins' squares stay below the overflow).
constexpr int kTail = 9;
constexpr double kInfiniteRatio = 1e200;
double tail_ratio(double s) { return s > 0.0 ? 1.0 / (s * s) : kInfiniteRatio; }
// Linear interpolation in a tail table y[k] at s = s_max (1 - k/(kTail - 1)), clamped.
double tail_interpolate(const double* y, double s_max, double s) {
    const double u = std::clamp((1.0 - s / s_max) * (kTail - 1), 0.0, kTail - 1.0);
    const auto k = std::min(static_cast<int>(u), kTail - 2);
    const double f = u - k;
    return y[k] + f * (y[k + 1] - y[k]);
}
// s of a ratio beyond the main table (infinity -> 0).
double tail_s(double ratio) { return std::isfinite(ratio) ? 1.0 / std::sqrt(ratio) : 0.0; }
// The tail's point k: s from s_max (k = 0, the main table's last R) down to 0 (k = kTail - 1).
double tail_point(double s_max, int k) { return s_max * (1.0 - static_cast<double>(k) / (kTail - 1)); }
// s_max: s at the main table's last point u = step (grid - 1).
double tail_start(double step, int grid) {
    const double u = step * (grid - 1);
    return 1.0 / std::sqrt(u / (1.0 - u));
}
// R at the first zero of f(s) on the tail, from s_max (R = 999, where f > 0) toward s = 0 (R ->
// infinity), by bisection between the tail's points; infinity if f stays positive.
template <class F> double tail_zero_ratio(F f, double s_max) {
    for (int k = 1; k < kTail; ++k) {
        if (f(tail_point(s_max, k)) > 0.0) continue;
        double lo = tail_point(s_max, k), hi = tail_point(s_max, k - 1); // f(hi) > 0 >= f(lo)
        for (int it = 0; it < 100; ++it) {
            const double mid = 0.5 * (lo + hi);
            (f(mid) > 0.0 ? hi : lo) = mid;
        }
        return tail_ratio(0.5 * (lo + hi));
    }
    return std::numeric_limits<double>::infinity();
}
} // namespace

namespace {
// An impact of Walton's rule in reduced units m = sigma = 1, T_tr = 1, contact normal n = z.
// For colliding pairs the normal relative speed is weighted by |g_n| (the collision kernel):
// Rayleigh with <g_n^2> = 2 <g_x^2> = 4 T/m; tangential components and spins are Maxwellian.
// Only the sum of the spins W = w_i + w_j enters: g_t depends on W x n, and the rotational
// energy change of the pair is I (dw.W + |dw|^2) for the common change dw. So an impact is
// five numbers: |g_n| (Rayleigh), g_x, g_y, W_x, W_y (normal), drawn as a Halton sequence
// (bases 2, 3, 5, 7, 11; Box-Muller for the normal pairs): the averages converge like 1/N
// rather than 1/sqrt(N), and the same draws serve every R.
struct WaltonDraw {
    double gn, gx, gy, wx, wy;
};
std::vector<WaltonDraw> walton_draws(int samples) {
    auto halton = [](std::uint64_t i, std::uint64_t base) {
        double f = 1.0, r = 0.0;
        for (; i > 0; i /= base) {
            f /= static_cast<double>(base);
            r += f * static_cast<double>(i % base);
        }
        return r;
    };
    const double s = std::sqrt(2.0); // std of each relative-velocity component, sqrt(2 T/m)
    std::vector<WaltonDraw> draws(static_cast<std::size_t>(samples));
    const double two_pi = 2.0 * std::numbers::pi;
    for (int i = 0; i < samples; ++i) {
        const auto k = static_cast<std::uint64_t>(i) + 1;
        WaltonDraw& d = draws[static_cast<std::size_t>(i)];
        d.gn = s * std::sqrt(-2.0 * std::log(1.0 - halton(k, 2)));
        const double r1 = std::sqrt(-2.0 * std::log(1.0 - halton(k, 3))), p1 = two_pi * halton(k, 5);
        const double r2 = std::sqrt(-2.0 * std::log(1.0 - halton(k, 7))), p2 = two_pi * halton(k, 11);
        d.gx = s * r1 * std::cos(p1);
        d.gy = s * r1 * std::sin(p1);
        d.wx = std::sqrt(2.0) * r2 * std::cos(p2); // W = w_i + w_j: variance twice a sphere's
        d.wy = std::sqrt(2.0) * r2 * std::sin(p2);
    }
    return draws;
}

// The means of Walton's rule over the draws at T_rot/T_tr = ratio: -<dE_tr> and <dE_rot> per
// collision in units of T_tr; restitution(i) is draw i's e (constant, or e(g_n)).
// `exact_sliding`: 1 + beta of a sliding impact taken as mu (1 + e)(1 + 1/q) g_n/g_t itself rather
// than 1 + (-1 + that), which rounds to 0 once g_t/g_n passes ~1e16 (R beyond ~1e32): the tail
// tables use it (the main table keeps its form, so that its values stay the same to the bit).
template <class Restitution>
std::pair<double, double> walton_means(const std::vector<WaltonDraw>& draws, double ratio, Restitution restitution,
                                       double mu, double beta0, double q, bool exact_sliding = false) {
    const double a_rad = 0.5, inertia = q * a_rad * a_rad, spin = a_rad / inertia;
    const double wstd = std::sqrt(ratio / inertia); // T_rot = I <w_x^2>
    double d_tr = 0.0, d_rot = 0.0;
    for (std::size_t i = 0; i < draws.size(); ++i) {
        const WaltonDraw& d = draws[i];
        const double e = restitution(i);
        const double Wx = wstd * d.wx, Wy = wstd * d.wy;
        // g = (gx, gy, -gn) approaching along n = z; g_t = g_tr - a W x n, W x z = (W_y, -W_x, 0)
        const double tx = d.gx - a_rad * Wy, ty = d.gy + a_rad * Wx;
        const double gt = std::sqrt(tx * tx + ty * ty);
        double beta = beta0, one_plus_beta = 1.0 + beta0;
        if (gt > 0.0) {
            const double slide = mu * (1.0 + e) * (1.0 + 1.0 / q) * d.gn / gt;
            beta = std::min(beta0, -1.0 + slide);
            one_plus_beta = exact_sliding ? std::min(1.0 + beta0, slide) : 1.0 + beta;
        }
        const double c = -0.5 * q / (1.0 + q) * one_plus_beta;
        const double jx = c * tx, jy = c * ty, jz = 0.5 * (1.0 + e) * d.gn; // impulse on i (m = 1)
        // g' = g + 2J; the pair's translational energy about its centre of mass is |g|^2/4.
        const double gx2 = d.gx + 2 * jx, gy2 = d.gy + 2 * jy, gz2 = -d.gn + 2 * jz;
        d_tr += 0.25 * (gx2 * gx2 + gy2 * gy2 + gz2 * gz2 - d.gx * d.gx - d.gy * d.gy - d.gn * d.gn);
        // dw = -(a/I) n x J_t for both spheres, n x J_t = (-jy, jx, 0)
        const double dwx = spin * jy, dwy = -spin * jx;
        d_rot += inertia * (dwx * Wx + dwy * Wy + dwx * dwx + dwy * dwy);
    }
    const double n = static_cast<double>(draws.size());
    return {-d_tr / n, d_rot / n};
}

// The first root R* of b(R) + R a(R) = (1 + R)(b/(1+R) + u a) on tables of a and b/(1 + R) over
// u = R/(1 + R), by bisection between grid points where it changes sign; infinity if T_rot/T_tr
// grows for ever, 0 if mu = 0.
double asymptotic_ratio_of(const std::vector<double>& a, const std::vector<double>& b, double step);
} // namespace

WaltonCooling::WaltonCooling(double e, double mu, double beta0, double q) {
    constexpr int kSamples = 1 << 16;
    constexpr int kGrid = 97;
    const std::vector<WaltonDraw> draws = walton_draws(kSamples);
    // The table runs over u = R/(1 + R) in [0, kMaxU]: with Coulomb sliding T_rot/T_tr need not
    // settle (rotation freezes while translation cools on), so R can grow by decades. b grows
    // like sqrt(R) there; b/(1 + R) is tabulated, which stays bounded.
    step_ = kMaxU / (kGrid - 1);
    a_.resize(kGrid);
    b_.resize(kGrid);
    auto fill = [&](double ratio, double& a, double& b, bool tail) {
        const auto [loss, gain] = walton_means(draws, ratio, [e](std::size_t) { return e; }, mu, beta0, q, tail);
        a = loss;
        b = gain / (1.0 + ratio);
    };
    for (int k = 0; k < kGrid; ++k) {
        const double u = step_ * k;
        fill(u / (1.0 - u), a_[k], b_[k], false);
    }
    s_max_ = tail_start(step_, kGrid);
    a_tail_.resize(kTail);
    b_tail_.resize(kTail);
    a_tail_[0] = a_[kGrid - 1], b_tail_[0] = b_[kGrid - 1];
    for (int k = 1; k < kTail; ++k) fill(tail_ratio(tail_point(s_max_, k)), a_tail_[k], b_tail_[k], true);
    ratio_star_ = asymptotic_ratio_of(a_, b_, step_);
    if (std::isinf(ratio_star_))
        ratio_star_ = tail_zero_ratio([&](double s) {
            const double r = tail_ratio(s);
            return tail_interpolate(b_tail_.data(), s_max_, s) + r / (1.0 + r) * tail_interpolate(a_tail_.data(), s_max_, s);
        }, s_max_);
}

namespace {
// The ratio R = u/(1 - u) at the first zero of f(u) on the table's grid u = k step (k < grid),
// refined by bisection: 0 if f(0) <= 0, infinity if f stays positive.
template <class F> double first_zero_ratio(F f, int grid, double step) {
    if (f(0.0) <= 0.0) return 0.0;
    for (int k = 1; k < grid; ++k) {
        if (f(step * k) > 0.0) continue;
        double lo = step * (k - 1), hi = step * k;
        for (int it = 0; it < 100; ++it) {
            const double mid = 0.5 * (lo + hi);
            (f(mid) > 0.0 ? lo : hi) = mid;
        }
        const double u = 0.5 * (lo + hi);
        return u / (1.0 - u);
    }
    return std::numeric_limits<double>::infinity();
}

double asymptotic_ratio_of(const std::vector<double>& a, const std::vector<double>& b, double step) {
    return first_zero_ratio([&](double uu) { return interpolate(b, step, uu) + uu * interpolate(a, step, uu); },
                            static_cast<int>(a.size()), step);
}
} // namespace

bool WaltonCooling::in_tail(double ratio) const {
    return std::isinf(ratio) || ratio / (1.0 + ratio) / step_ > static_cast<double>(a_.size() - 1);
}
double WaltonCooling::a(double ratio) const {
    if (in_tail(ratio)) return tail_interpolate(a_tail_.data(), s_max_, tail_s(ratio));
    return interpolate(a_, step_, ratio / (1.0 + ratio));
}
double WaltonCooling::b(double ratio) const {
    if (in_tail(ratio)) // b grows like sqrt(R): infinite at R = infinity, where only b/(1 + R) -> 0 is used
        return std::isinf(ratio) ? std::numeric_limits<double>::infinity()
                                 : (1.0 + ratio) * tail_interpolate(b_tail_.data(), s_max_, tail_s(ratio));
    return (1.0 + ratio) * interpolate(b_, step_, ratio / (1.0 + ratio));
}

namespace {
// Walton-rule cooling from the mean changes per collision a(R, T_tr) and b(R, T_tr) (docs/theory.md
// 3.5): the Haff time 6 / (w_E a) and the two equations dT_tr/dt = -(w/3) a T_tr,
// dT_rot/dt = (w/3) b T_tr, w = enskog_rate(T_tr), integrated by integrate_temperatures.
double walton_haff_tau(double nu, double sigma, double m, double t_tr, double rate) {
    if (!(rate > 0.0)) return std::numeric_limits<double>::infinity();
    return 6.0 / (enskog_rate(nu, sigma, m, t_tr) * rate);
}
template <class A, class B>
std::vector<std::pair<double, double>> walton_temperatures(double nu, double sigma, double m, double tt0, double tr0,
                                                           const std::vector<double>& times, A a, B b,
                                                           double heating = 0.0) {
    auto rhs = [&](double tt, double tr, double& dtt, double& dtr) {
        const double t = std::max(tt, 0.0);
        const double w = enskog_rate(nu, sigma, m, t) / 3.0;
        const double ratio = t > 0.0 ? tr / t : 0.0;
        dtt = -w * a(ratio, t) * t;
        if (heating > 0.0) dtt += heating;
        dtr = w * b(ratio, t) * t;
    };
    // Steps of a hundredth of a collision time, and of the heating's relative rate 2 m D / T.
    auto rate = [&](double tt) {
        const double r = enskog_rate(nu, sigma, m, std::max(tt, 1e-300)) + 1e-300;
        return heating > 0.0 ? std::max(r, heating / std::max(tt, 1e-300)) : r;
    };
    return integrate_temperatures(rhs, rate, tt0, tr0, times);
}
} // namespace

double WaltonCooling::haff_tau(double nu, double sigma, double m, double t_tr0, double ratio) const {
    return walton_haff_tau(nu, sigma, m, t_tr0, a(ratio));
}

std::vector<std::pair<double, double>> WaltonCooling::temperatures(double nu, double sigma, double m, double tt0,
                                                                   double tr0, const std::vector<double>& times,
                                                                   double heating) const {
    return walton_temperatures(nu, sigma, m, tt0, tr0, times, [this](double r, double) { return a(r); },
                               [this](double r, double) { return b(r); }, heating);
}

double WaltonCooling::driven_ratio() const {
    // b/(1 + R) is tabulated on u = R/(1 + R): its first zero, in the main table or its tail.
    const double r = first_zero_ratio([&](double uu) { return interpolate(b_, step_, uu); }, static_cast<int>(b_.size()), step_);
    if (!std::isinf(r)) return r;
    return tail_zero_ratio([&](double s) { return tail_interpolate(b_tail_.data(), s_max_, s); }, s_max_);
}

ViscoelasticWaltonCooling::ViscoelasticWaltonCooling(double beta_ve, double mass, double t_tr0, double mu,
                                                     double beta0, double q)
    : beta_ve_(beta_ve), mass_(mass) {
    constexpr int kSamples = 1 << 14;
    constexpr int kPerDecade = 16;
    grid_ = 97; // WaltonCooling's R grid
    step_ = kMaxU / (grid_ - 1);
    const std::vector<WaltonDraw> draws = walton_draws(kSamples);
    // q of draw i at lambda: lambda (g_n / sqrt(T/m))^{1/5}; the draws' g_n are in units of sqrt(T/m).
    std::vector<double> root(draws.size());
    for (std::size_t i = 0; i < draws.size(); ++i) root[i] = std::pow(draws[i].gn, 0.2);
    dl_ = std::log(10.0) / kPerDecade;
    l0_ = std::log(beta_ve * std::pow(t_tr0 / mass, 0.1)) + 2 * dl_;
    columns_ = 2 * kPerDecade + 3; // lambda from 10^{1/8} lambda_0 down to lambda_0 / 100
    const auto& e_of = analysis::ViscoelasticRestitution::get();
    a_.resize(static_cast<std::size_t>(columns_ * grid_));
    b_.resize(a_.size());
    a_tail_.resize(static_cast<std::size_t>(columns_ * kTail));
    b_tail_.resize(a_tail_.size());
    s_max_ = tail_start(step_, grid_);
    std::vector<double> e(draws.size());
    for (int j = 0; j < columns_; ++j) {
        const double lambda = std::exp(l0_ - j * dl_);
        for (std::size_t i = 0; i < draws.size(); ++i) e[i] = e_of(lambda * root[i]);
        for (int k = 0; k < grid_; ++k) {
            const double u = step_ * k, ratio = u / (1.0 - u);
            const auto [loss, gain] = walton_means(draws, ratio, [&e](std::size_t i) { return e[i]; }, mu, beta0, q);
            a_[static_cast<std::size_t>(j * grid_ + k)] = loss;
            b_[static_cast<std::size_t>(j * grid_ + k)] = gain / (1.0 + ratio);
        }
        // The tail beyond R = 999, as WaltonCooling's.
        const auto t0 = static_cast<std::size_t>(j * kTail);
        a_tail_[t0] = a_[static_cast<std::size_t>(j * grid_ + grid_ - 1)];
        b_tail_[t0] = b_[static_cast<std::size_t>(j * grid_ + grid_ - 1)];
        for (int k = 1; k < kTail; ++k) {
            const double ratio = tail_ratio(tail_point(s_max_, k));
            const auto [loss, gain] = walton_means(draws, ratio, [&e](std::size_t i) { return e[i]; }, mu, beta0, q, true);
            a_tail_[t0 + static_cast<std::size_t>(k)] = loss;
            b_tail_[t0 + static_cast<std::size_t>(k)] = gain / (1.0 + ratio);
        }
    }
}

double ViscoelasticWaltonCooling::at(const std::vector<double>& table, const std::vector<double>& tail, double ratio,
                                     double t_tr) const {
    // Bilinear in (u = R/(1 + R), ln lambda), clamped to the table; beyond R = 999 in (s = 1/sqrt(R),
    // ln lambda) on the tail.
    const double lambda = beta_ve_ * std::pow(std::max(t_tr, 1e-300) / mass_, 0.1);
    const double pos = std::clamp((l0_ - std::log(lambda)) / dl_, 0.0, columns_ - 1.0);
    const auto j = std::min(static_cast<int>(pos), columns_ - 2);
    const double fj = pos - j;
    if (std::isinf(ratio) || ratio / (1.0 + ratio) / step_ > grid_ - 1.0) {
        const double s = tail_s(ratio);
        const double lo = tail_interpolate(&tail[static_cast<std::size_t>(j * kTail)], s_max_, s);
        const double hi = tail_interpolate(&tail[static_cast<std::size_t>((j + 1) * kTail)], s_max_, s);
        return lo + fj * (hi - lo);
    }
    const double u = std::clamp(ratio / (1.0 + ratio) / step_, 0.0, grid_ - 1.0);
    const auto k = std::min(static_cast<int>(u), grid_ - 2);
    const double fk = u - k;
    auto v = [&](int jj, int kk) { return table[static_cast<std::size_t>(jj * grid_ + kk)]; };
    const double lo = v(j, k) + fk * (v(j, k + 1) - v(j, k)), hi = v(j + 1, k) + fk * (v(j + 1, k + 1) - v(j + 1, k));
    return lo + fj * (hi - lo);
}

double ViscoelasticWaltonCooling::a(double ratio, double t_tr) const { return at(a_, a_tail_, ratio, t_tr); }
double ViscoelasticWaltonCooling::b(double ratio, double t_tr) const {
    if (std::isinf(ratio)) return std::numeric_limits<double>::infinity(); // b grows like sqrt(R)
    return (1.0 + ratio) * at(b_, b_tail_, ratio, t_tr);
}

double ViscoelasticWaltonCooling::haff_tau(double nu, double sigma, double t_tr, double ratio) const {
    return walton_haff_tau(nu, sigma, mass_, t_tr, a(ratio, t_tr));
}

std::vector<std::pair<double, double>> ViscoelasticWaltonCooling::temperatures(double nu, double sigma, double tt0,
                                                                               double tr0,
                                                                               const std::vector<double>& times) const {
    return walton_temperatures(nu, sigma, mass_, tt0, tr0, times, [this](double r, double t) { return a(r, t); },
                               [this](double r, double t) { return b(r, t); });
}

} // namespace gg::theory
