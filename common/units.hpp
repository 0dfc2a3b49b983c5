#pragma once
// The one place where SI and the engines' reduced units meet.
//
// Reduced units: length = particle diameter sigma [m], mass = particle mass m [kg],
// velocity = initial velocity_std v0 [m/s] (so the initial granular temperature T0 = m v0^2 is 1),
// time = sigma / v0 [s], energy = m v0^2 [J], pressure = m v0^2 / sigma^3 [Pa],
// angular velocity = v0 / sigma [rad/s], stiffness = m v0^2 / sigma^2 [N/m].
namespace gg {

struct Units {
    double length = 1.0;   // m
    double mass = 1.0;     // kg
    double velocity = 1.0; // m/s

    double time() const { return length / velocity; }
    double energy() const { return mass * velocity * velocity; }
    double momentum() const { return mass * velocity; }
    double angular_velocity() const { return velocity / length; }
    double force() const { return energy() / length; }
    double stiffness() const { return energy() / (length * length); }
    double pressure() const { return energy() / (length * length * length); }

    double to_si_time(double t) const { return t * time(); }
    double to_reduced_time(double t) const { return t / time(); }
};

} // namespace gg
