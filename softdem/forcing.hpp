#pragma once
// Forcing policies of the time-stepping loop, its last template parameter (engine_impl.hpp): none
// (free cooling; the loop compiles exactly as without the parameter), or the white-noise
// thermostat (docs/theory.md 10).
//
// White noise: every `every` steps each sphere gets a Gaussian velocity kick of standard deviation
// `sigma` per component, less the mean kick of the step, so momentum is conserved exactly; sigma^2
// = 2 D (every dt) / (1 - 1/N), so that after the mean is removed every velocity component still
// diffuses with D. Kicks far more often than collisions (the scene's thermostat.kicks_per_collision,
// at most one a step) are the white-noise limit; the kicks are drawn in index order from one
// generator, so the trajectory does not depend on the number of threads.
#include <cstdint>
#include <vector>

#include "rng.hpp"
#include "vec3.hpp"

namespace gg::softdem {

struct NoForcing {
    static constexpr bool kActive = false;
};

struct WhiteNoise {
    static constexpr bool kActive = true;
    std::uint64_t every = 1; // steps between kicks
    double sigma = 0;        // reduced velocity: std of each component of a kick, before the mean is removed
    Rng rng{0};
    double injected = 0;     // reduced energy given to the gas (m = 1)
    std::vector<Vec3> draw;  // scratch

    void apply(std::vector<Vec3>& v) {
        const std::size_t n = v.size();
        draw.resize(n);
        Vec3 mean{};
        for (auto& d : draw) {
            const double x = sigma * rng.normal(), y = sigma * rng.normal(), z = sigma * rng.normal();
            d = Vec3{x, y, z};
            mean += d;
        }
        mean *= 1.0 / static_cast<double>(n);
        double gain = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 d = draw[i] - mean;
            gain += dot(v[i], d) + 0.5 * norm2(d);
            v[i] += d;
        }
        injected += gain;
    }
};

} // namespace gg::softdem
