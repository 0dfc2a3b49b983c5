#pragma once
// Particle state as a structure of arrays, in the engines' reduced units (diameter, mass,
// initial velocity_std; see units.hpp). Positions are wrapped into the box; `image` counts the
// box lengths removed so that unwrapped positions are position + image * L. Angular velocity is
// allocated only for scenes that need rotation.
#include <array>
#include <cstdint>
#include <vector>

#include "vec3.hpp"

namespace gg {

struct ParticleState {
    std::vector<Vec3> position;
    std::vector<Vec3> velocity;
    std::vector<Vec3> angular_velocity; // empty unless the scene needs rotation
    std::vector<std::array<std::int32_t, 3>> image;
    // Mixtures (species.hpp): each sphere's diameter and mass, reduced; empty for equal spheres.
    std::vector<double> diameter, mass;
    double box_side = 0.0; // reduced (diameters)

    std::size_t size() const { return position.size(); }
    bool has_rotation() const { return !angular_velocity.empty(); }

    /// Translational and rotational kinetic energy (reduced units, m = 1, I = 1/10).
    double translational_energy() const {
        double e = 0.0;
        for (const auto& v : velocity) e += norm2(v);
        return 0.5 * e;
    }
    double rotational_energy() const {
        double e = 0.0;
        for (const auto& w : angular_velocity) e += norm2(w);
        return 0.5 * kInertia * e;
    }
    /// Moment of inertia of a solid sphere of unit mass and unit diameter, (2/5) m (d/2)^2.
    static constexpr double kInertia = 0.1;
};

} // namespace gg
