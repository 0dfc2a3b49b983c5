#pragma once
// Periodic cube [0, L)^3 with the minimum-image convention.
#include <cmath>

#include "vec3.hpp"

namespace gg {

struct PeriodicBox {
    double side = 1.0;

    double volume() const { return side * side * side; }
    /// Minimum-image displacement (valid for |components| < 1.5 L, which wrapped positions give).
    Vec3 minimum_image(Vec3 d) const {
        for (int k = 0; k < 3; ++k) {
            if (d[k] > 0.5 * side) d[k] -= side;
            else if (d[k] < -0.5 * side) d[k] += side;
        }
        return d;
    }
    /// Wraps a coordinate into [0, L); returns the number of box lengths removed.
    int wrap(double& x) const {
        const double shift = std::floor(x / side);
        x -= shift * side;
        if (x >= side) x -= side; // round-off at the upper face
        if (x < 0.0) x = 0.0;
        return static_cast<int>(shift);
    }
};

} // namespace gg
