#pragma once
// A reference for the white-noise driven gas (docs/theory.md 10.1): the homogeneous Boltzmann
// equation of smooth inelastic hard spheres with Gaussian white noise, solved by direct
// simulation Monte Carlo. Velocities only (no positions: molecular chaos exact); each step of dt
// does Bird's no-time-counter collisions with an exact majorant (|g| <= |v_i| + |v_j| <= 2 max|v|)
// and then gives every velocity component the Gaussian increment sqrt(2 D dt) xi, less the step's
// mean (momentum conserved; variance corrected by 1/(1 - 1/N)). Its a2 is the Gaussian-noise
// value that the engines' kick schemes must reproduce; Enskog's chi only rescales the collision
// frequency, so the homogeneous a2 does not depend on density at this level.
//
// Units: m = 1 and n pi sigma^2 = 1, so a pair's collision rate is |g| (per particle, averaged over
// partners). Time step: dt = 0.02 of a mean free time, where the splitting of collisions and noise
// errs by O(dt) ~ 1e-3 of a2's scale (checked: 0.01 gives the same a2 within its error).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "analysis/steady.hpp"
#include "rng.hpp"
#include "vec3.hpp"

namespace gg::test {

struct DsmcResult {
    analysis::SteadyMean a2, temperature;
};

/// The steady a2 and T = <v_x^2> of N velocities driven with noise D, over `mean_free_times` after a
/// transient of 30 (a2 and T are sampled once a mean free time at T = 1).
inline DsmcResult dsmc_white_noise(double e, int n, double mean_free_times, std::uint64_t seed) {
    Rng rng(seed, 7);
    std::vector<Vec3> v(static_cast<std::size_t>(n));
    for (auto& x : v) x = {rng.normal(), rng.normal(), rng.normal()};
    // D for T_s ~ 1: dT/dt = 2 D - zeta T with zeta = (1 - e^2) <|g|>/3 at a Maxwellian (<|g|> = 4 sqrt(T/pi)).
    const double rate = 4.0 / std::sqrt(std::numbers::pi);
    const double noise = 0.5 * (1.0 - e * e) * rate / 3.0;
    const double dt = 0.02 / rate;
    const double nn = static_cast<double>(n);
    const double kick = std::sqrt(2.0 * noise * dt / (1.0 - 1.0 / nn));
    double remainder = 0.0; // NTC's fractional candidate carried over
    std::vector<double> t, a2, temp;
    const auto steps_per_sample = static_cast<long>(std::lround(1.0 / (rate * dt)));
    const auto steps = static_cast<long>(std::lround((mean_free_times + 30.0) / (rate * dt)));
    for (long s = 0; s < steps; ++s) {
        double vmax = 0.0;
        for (const auto& x : v) vmax = std::max(vmax, norm2(x));
        const double gmax = 2.0 * std::sqrt(vmax);
        // Candidates: N gmax dt (accepted with |g.n|/gmax, n uniform on the sphere: <|g.n|> = |g|/2,
        // so the accepted rate per particle is |g|).
        const double want = nn * gmax * dt + remainder;
        const auto cand = static_cast<long>(want);
        remainder = want - static_cast<double>(cand);
        for (long c = 0; c < cand; ++c) {
            const auto i = static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(n)));
            auto j = static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(n - 1)));
            if (j >= i) ++j;
            const double z = rng.uniform(-1.0, 1.0), phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
            const double r = std::sqrt(1.0 - z * z);
            const Vec3 u{r * std::cos(phi), r * std::sin(phi), z};
            const double gn = dot(v[i] - v[j], u);
            if (rng.uniform() * gmax >= std::abs(gn)) continue;
            const Vec3 dv = 0.5 * (1.0 + e) * gn * u;
            v[i] -= dv;
            v[j] += dv;
        }
        Vec3 mean{};
        std::vector<Vec3> d(v.size());
        for (auto& x : d) {
            x = {kick * rng.normal(), kick * rng.normal(), kick * rng.normal()};
            mean += x;
        }
        mean *= 1.0 / nn;
        for (std::size_t k = 0; k < v.size(); ++k) v[k] += d[k] - mean;
        if ((s + 1) % steps_per_sample == 0) {
            double s2 = 0, s4 = 0;
            for (const auto& x : v) {
                const double q = norm2(x);
                s2 += q;
                s4 += q * q;
            }
            t.push_back(static_cast<double>(s + 1) * dt * rate);
            temp.push_back(s2 / (3.0 * nn));
            a2.push_back(0.6 * (s4 / nn) / ((s2 / nn) * (s2 / nn)) - 1.0);
        }
    }
    return {analysis::steady_mean(t, a2, 30.0), analysis::steady_mean(t, temp, 30.0)};
}

} // namespace gg::test
