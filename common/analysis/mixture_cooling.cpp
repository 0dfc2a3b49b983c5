#include "analysis/mixture_cooling.hpp"
#include "analysis/step_budget.hpp"

#include "analysis/viscoelastic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>

namespace gg::theory {
namespace {

// The impact averages (theory.md 11.6). In units of v_ij, the normal speed x = |g_n|/v of a
// colliding pair is Rayleigh distributed (density x e^{-x^2/2}: a Gaussian weighted by |g_n|),
// the contact point's tangential speed y = |g_t|/v Rayleigh with scale sqrt(1 + s), s = u^2/v^2,
// independent of x; Walton's rule gives 1 + beta = min(b, c x/y), b = 1 + beta0,
// c = mu (1 + e)(1 + 1/q). Then
//   M1 = <(1 + beta) y^2> = (1 + s) G1(w),  M2 = <(1 + beta)^2 y^2> = (1 + s) G2(w),  w = c/sqrt(1 + s),
//   Gk(w) = int_0^inf z^3 e^{-z^2/2} Fk(w/z) dz,
// with the x-average of min(b, k x) and of its square in closed form (x0 = b/k):
//   F1(k) = k [sqrt(pi/2) erf(x0/sqrt 2) - x0 e^{-x0^2/2}] + b e^{-x0^2/2},
//   F2(k) = k^2 [2 - (x0^2 + 2) e^{-x0^2/2}] + b^2 e^{-x0^2/2}.
std::pair<double, double> impact_g(double w, double b) {
    if (w <= 0.0 || b <= 0.0) return {0.0, 0.0};
    constexpr int kPoints = 800;
    constexpr double kTop = 14.0; // z^3 e^{-z^2/2} < 1e-39 beyond
    const double h = kTop / kPoints;
    double g1 = 0.0, g2 = 0.0;
    for (int m = 0; m < kPoints; ++m) {
        const double z = (m + 0.5) * h;
        const double weight = z * z * z * std::exp(-0.5 * z * z);
        const double k = w / z, x0 = b / k, y = 0.5 * x0 * x0, ey = std::exp(-y);
        const double f1 = k * (std::sqrt(0.5 * std::numbers::pi) * std::erf(x0 / std::numbers::sqrt2) - x0 * ey) + b * ey;
        // 2 - (x0^2 + 2) e^{-y} = 2 (-expm1(-y) - y e^{-y}): without the cancellation of 2 - 2.
        const double f2 = k * k * 2.0 * (-std::expm1(-y) - y * ey) + b * b * ey;
        g1 += weight * f1;
        g2 += weight * f2;
    }
    return {g1 * h, g2 * h};
}

constexpr int kTable = 2048; // intervals over p = w/(1 + w) in [0, 1]: linear interpolation error ~1e-7

// The impact table of b = 1 + beta0, built once per b and shared (scene parsing, `check`, the cooling
// theory and the tests all ask for the same one; ~50 ms to build).
// Tabulated as G1/p and G2/p^2, smooth at p = 0 (G1 ~ (pi/2) w, G2 ~ 2 w^2 as w -> 0, where every
// impact slides), so that interpolation keeps M1 ~ sqrt(s) and M2 bounded as s -> infinity (a
// table of G2 itself would let M2 grow like sqrt(s) there: heating from frozen spins).
std::shared_ptr<const MixtureCooling::Table> impact_table(double b) {
    static std::mutex guard;
    static std::map<double, std::shared_ptr<const MixtureCooling::Table>> cache;
    const std::lock_guard<std::mutex> lock(guard);
    auto& slot = cache[b];
    if (slot) return slot;
    auto t = std::make_shared<MixtureCooling::Table>();
    t->step = 1.0 / kTable;
    t->a.resize(kTable + 1);
    t->b.resize(kTable + 1);
    for (int m = 1; m < kTable; ++m) {
        const double p = m * t->step;
        const auto [g1, g2] = impact_g(p / (1.0 - p), b);
        t->a[m] = g1 / p;
        t->b[m] = g2 / (p * p);
    }
    const bool rough = b > 0.0;
    t->a[0] = rough ? 0.5 * std::numbers::pi : 0.0;
    t->b[0] = rough ? 2.0 : 0.0;
    t->a[kTable] = 2.0 * b; // w -> infinity: beta = beta0 at every impact, <y^2> = 2
    t->b[kTable] = 2.0 * b * b;
    slot = std::move(t);
    return slot;
}

// The deficits B1 = <(1 - e) x^2> and B2 = <(1 - e)^2 x^2> over x with the density x e^{-x^2/2}
// (the normal speeds of colliding pairs in units of v), e = e(kappa x^{1/5}), kappa = beta
// v^{1/5}; then <(1 + e) x^2> = 4 - B1 and <(1 + e)^2 x^2> = 8 - 4 B1 + B2, and the losses (which
// are B's, e.g. -2 B1 + B2 for equal spheres) keep their relative accuracy however small. ln B is
// tabulated on ln kappa (16 points per unit, from kappa = 1e-14, where 1 - e < 1e-11, to the
// restitution table's q_max; B ~ kappa at small kappa, so ln B is nearly linear there), midpoint
// rule in x on [0, 12] with 1200 points. One table for every scene (it depends on kappa alone).
std::shared_ptr<const MixtureCooling::Table> deficit_table() {
    static const std::shared_ptr<const MixtureCooling::Table> table = [] {
        const auto& e_of = analysis::ViscoelasticRestitution::get();
        auto t = std::make_shared<MixtureCooling::Table>();
        t->lo = std::log(1e-14);
        t->step = 1.0 / 16;
        const double hi = std::log(e_of.q_max());
        const int n = static_cast<int>((hi - t->lo) / t->step) + 2;
        t->a.resize(n);
        t->b.resize(n);
        for (int k = 0; k < n; ++k) {
            const double kappa = std::exp(t->lo + k * t->step);
            double b1 = 0.0, b2 = 0.0;
            const int m = 1200;
            const double h = 12.0 / m;
            for (int i = 0; i < m; ++i) {
                const double x = (i + 0.5) * h, w = x * x * x * std::exp(-0.5 * x * x) * h;
                const double d = 1.0 - e_of(std::min(kappa * std::pow(x, 0.2), e_of.q_max()));
                b1 += w * d;
                b2 += w * d * d;
            }
            t->a[k] = std::log(std::max(b1, 1e-300));
            t->b[k] = std::log(std::max(b2, 1e-300));
        }
        return std::shared_ptr<const MixtureCooling::Table>(std::move(t));
    }();
    return table;
}

} // namespace

MixtureCooling::MixtureCooling(std::vector<MixtureSpecies> species, std::vector<double> restitution,
                               std::vector<double> friction, double beta0, double q)
    : species_(std::move(species)), e_(std::move(restitution)), mu_(std::move(friction)), beta0_(beta0), q_(q) {
    const int k = static_cast<int>(species_.size());
    const std::size_t pairs = species_.size() * (species_.size() + 1) / 2;
    if (k < 1 || e_.size() != pairs || mu_.size() != pairs)
        throw std::invalid_argument("MixtureCooling: one restitution and friction per pair of species");
    chi_.resize(pairs);
    for (int i = 0; i < k; ++i)
        for (int j = i; j < k; ++j) chi_[mixture_pair(i, j, k)] = bmcsl_contact(species_, i, j);
    impact_ = impact_table(1.0 + beta0_);
}

MixtureCooling MixtureCooling::viscoelastic(std::vector<MixtureSpecies> species, std::vector<double> beta) {
    const std::size_t pairs = species.size() * (species.size() + 1) / 2;
    if (beta.size() != pairs) throw std::invalid_argument("MixtureCooling::viscoelastic: one beta per pair of species");
    MixtureCooling c(std::move(species), std::vector<double>(pairs, 1.0), std::vector<double>(pairs, 0.0), -1.0);
    c.ve_beta_ = std::move(beta);
    c.deficit_ = deficit_table();
    return c;
}

// <(1 + e) x^2> and <(1 + e)^2 x^2> of the pair at relative-velocity variance v2: 2 (1 + e) and
// 2 (1 + e)^2 for constant e, the tabulated averages for viscoelastic spheres.
std::pair<double, double> MixtureCooling::normal_means(int pair, double v2) const {
    const double e = e_[static_cast<std::size_t>(pair)];
    if (ve_beta_.empty()) return {2.0 * (1.0 + e), 2.0 * (1.0 + e) * (1.0 + e)};
    const Table& t = *deficit_;
    const double kappa = ve_beta_[static_cast<std::size_t>(pair)] * std::pow(v2, 0.1);
    const double x = kappa > 0.0 ? (std::log(kappa) - t.lo) / t.step : -1.0;
    if (x <= 0.0) return {4.0, 8.0}; // e = 1 to 1e-11
    const int k = std::min(static_cast<int>(x), static_cast<int>(t.a.size()) - 2);
    const double f = std::min(x - k, 1.0);
    const double b1 = std::exp(t.a[k] + f * (t.a[k + 1] - t.a[k]));
    const double b2 = std::exp(t.b[k] + f * (t.b[k + 1] - t.b[k]));
    return {4.0 - b1, 8.0 - 4.0 * b1 + b2};
}

std::pair<double, double> MixtureCooling::impact_means(int pair, double s) const {
    const double mu = mu_[static_cast<std::size_t>(pair)];
    if (mu <= 0.0) return {0.0, 0.0};
    const double c = mu * (1.0 + e_[static_cast<std::size_t>(pair)]) * (1.0 + 1.0 / q_);
    const double w = c / std::sqrt(1.0 + s);
    const Table& t = *impact_;
    const double p = w / (1.0 + w), x = p / t.step;
    const int m = std::min(static_cast<int>(x), kTable - 1);
    const double f = x - m;
    const double g1 = p * (t.a[m] + f * (t.a[m + 1] - t.a[m]));
    const double g2 = p * p * (t.b[m] + f * (t.b[m + 1] - t.b[m]));
    return {(1.0 + s) * g1, (1.0 + s) * g2};
}

// Per collision of an i sphere with a j sphere (theory.md 11.6): with mu the reduced mass,
// K = q/(1 + q), v^2 = T_i/m_i + T_j/m_j, u^2 = (Tr_i/m_i + Tr_j/m_j)/q, s = u^2/v^2,
//   <dE_tr,i>  = -(mu T_i/m_i) [2 (1 + e) + K M1/(1 + s)] + (mu^2 v^2/(2 m_i)) [2 (1 + e)^2 + K^2 M2],
//   <dE_rot,i> = -(mu K Tr_i/(q m_i)) M1/(1 + s) + mu^2 K^2 v^2 M2/(2 q m_i).
std::pair<double, double> MixtureCooling::energy_changes(int i, int j, const Temperatures& t) const {
    const int k = static_cast<int>(species_.size());
    const int pair = static_cast<int>(mixture_pair(i, j, k));
    const double mi = species_[i].mass, mj = species_[j].mass, mu = mi * mj / (mi + mj);
    const double kk = q_ / (1.0 + q_);
    const double v2 = t.tr[i] / mi + t.tr[j] / mj;
    if (!(v2 > 0.0)) return {0.0, 0.0};
    const double u2 = (t.rot[i] / mi + t.rot[j] / mj) / q_;
    const double s = u2 / v2;
    const auto [m1, m2] = impact_means(pair, s);
    const auto [n1, n2] = normal_means(pair, v2);
    const double tr = -(mu * t.tr[i] / mi) * (n1 + kk * m1 / (1.0 + s)) + mu * mu * v2 / (2.0 * mi) * (n2 + kk * kk * m2);
    const double rot = -(mu * kk * t.rot[i] / (q_ * mi)) * m1 / (1.0 + s) + mu * mu * kk * kk * v2 * m2 / (2.0 * q_ * mi);
    return {tr, rot};
}

MixtureCooling::Temperatures MixtureCooling::rates(const Temperatures& t) const {
    const int k = static_cast<int>(species_.size());
    Temperatures r{std::vector<double>(species_.size(), 0.0), std::vector<double>(species_.size(), 0.0)};
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
            const double v2 = t.tr[i] / species_[i].mass + t.tr[j] / species_[j].mass;
            const double sij = 0.5 * (species_[i].diameter + species_[j].diameter);
            const double nu = species_[j].number_density * chi_[mixture_pair(i, j, k)] * sij * sij *
                              std::sqrt(8.0 * std::numbers::pi * v2);
            const auto [tr, rot] = energy_changes(i, j, t);
            r.tr[i] += 2.0 / 3.0 * nu * tr;
            r.rot[i] += 2.0 / 3.0 * nu * rot;
        }
    return r;
}

MixtureCooling::Hcs MixtureCooling::hcs(double temperature) const {
    // The ratios relax to the HCS: d ln y_a / d tau = r_a/y_a - r_0/y_0 (y_0 = T_0 kept at 1), with
    // steps of a tenth of the fastest relative rate. A rotational ratio past 1e12 has frozen (its
    // relative rate tends to 0 while the others cool on) and is set to infinity.
    const std::size_t k = species_.size();
    constexpr double kFrozen = 1e12;
    Temperatures y{std::vector<double>(k, 1.0), std::vector<double>(k, 1.0)};
    Hcs out;
    std::vector<char> frozen(k, 0);
    for (int it = 0; it < 200000; ++it) {
        const Temperatures r = rates(y);
        const double ref = r.tr[0] / y.tr[0];
        double fastest = std::abs(ref), change = 0.0;
        for (std::size_t a = 0; a < k; ++a) {
            fastest = std::max(fastest, std::abs(r.tr[a] / y.tr[a]));
            change = std::max(change, std::abs(r.tr[a] / y.tr[a] - ref));
            if (!frozen[a]) {
                fastest = std::max(fastest, std::abs(r.rot[a] / y.rot[a]));
                change = std::max(change, std::abs(r.rot[a] / y.rot[a] - ref));
            }
        }
        if (!(fastest > 0.0)) break; // elastic and smooth: nothing changes
        if (change < 1e-12 * fastest) {
            out.converged = true;
            break;
        }
        const double h = 0.1 / fastest;
        for (std::size_t a = 0; a < k; ++a) {
            y.tr[a] *= std::exp(h * (r.tr[a] / y.tr[a] - ref));
            if (!frozen[a]) {
                y.rot[a] *= std::exp(h * (r.rot[a] / y.rot[a] - ref));
                if (y.rot[a] > kFrozen) frozen[a] = 1;
            }
        }
    }
    const double scale = 1.0 / y.tr[0];
    for (std::size_t a = 0; a < k; ++a) {
        y.tr[a] *= scale;
        y.rot[a] = frozen[a] ? std::numeric_limits<double>::infinity() : y.rot[a] * scale;
    }
    out.ratio = y;
    // zeta at T_0 = temperature: the rates are homogeneous of degree 3/2 in the temperatures.
    Temperatures at = y;
    for (std::size_t a = 0; a < k; ++a) {
        at.tr[a] *= temperature;
        at.rot[a] = frozen[a] ? kFrozen * temperature : at.rot[a] * temperature;
    }
    out.cooling_rate = -rates(at).tr[0] / temperature;
    return out;
}

std::vector<MixtureCooling::Temperatures> MixtureCooling::temperatures(const Temperatures& initial,
                                                                                 const std::vector<double>& times) const {
    const std::size_t k = species_.size();
    // The fastest scale: the largest collision frequency at the current temperatures.
    auto frequency = [&](const Temperatures& t) {
        double f = 0.0;
        for (std::size_t i = 0; i < k; ++i) {
            double sum = 0.0;
            for (std::size_t j = 0; j < k; ++j) {
                const double v2 = t.tr[i] / species_[i].mass + t.tr[j] / species_[j].mass;
                const double sij = 0.5 * (species_[i].diameter + species_[j].diameter);
                sum += species_[j].number_density * chi_[mixture_pair(static_cast<int>(i), static_cast<int>(j),
                                                                      static_cast<int>(k))] *
                       sij * sij * std::sqrt(8.0 * std::numbers::pi * std::max(v2, 0.0));
            }
            f = std::max(f, sum);
        }
        return f;
    };
    auto axpy = [&](const Temperatures& a, const Temperatures& d, double h) {
        Temperatures o = a;
        for (std::size_t i = 0; i < k; ++i) {
            o.tr[i] = std::max(0.0, a.tr[i] + h * d.tr[i]);
            o.rot[i] = std::max(0.0, a.rot[i] + h * d.rot[i]);
        }
        return o;
    };
    std::vector<Temperatures> out;
    out.reserve(times.size());
    Temperatures y = initial;
    double t = 0.0;
    StepBudget budget;
    for (double target : times) {
        while (t < target && budget.open()) {
            const double f = frequency(y);
            const double h = f > 0.0 ? std::min(target - t, 0.01 / f) : target - t;
            if (!budget.allows(t, h)) { // not computed from here on (step_budget.hpp)
                for (std::size_t i = 0; i < k; ++i) y.tr[i] = y.rot[i] = std::numeric_limits<double>::quiet_NaN();
                break;
            }
            const Temperatures k1 = rates(y), k2 = rates(axpy(y, k1, 0.5 * h)), k3 = rates(axpy(y, k2, 0.5 * h)),
                               k4 = rates(axpy(y, k3, h));
            for (std::size_t i = 0; i < k; ++i) {
                y.tr[i] = std::max(0.0, y.tr[i] + h / 6.0 * (k1.tr[i] + 2.0 * k2.tr[i] + 2.0 * k3.tr[i] + k4.tr[i]));
                y.rot[i] = std::max(0.0, y.rot[i] + h / 6.0 * (k1.rot[i] + 2.0 * k2.rot[i] + 2.0 * k3.rot[i] + k4.rot[i]));
            }
            t += h;
            if (f <= 0.0) break;
        }
        out.push_back(y);
    }
    return out;
}

} // namespace gg::theory
