#pragma once
// What happens when two hard spheres meet (the geometry lives in contact_time.hpp).
//
// A collision rule is a small value type with
//   static constexpr bool kRotation;   // carries angular velocities
//   static constexpr bool kTc;         // wants the TC-model bookkeeping (tc_model.hpp)
//   Outcome collide(Vec3& vi, Vec3& vj, Vec3* wi, Vec3* wj, const Vec3& n) const;
// in reduced units (m = 1, sigma = 1, I = 1/10), with n the unit vector from j to i at contact.
// The engine loop is a template on the rule: a smooth scene compiles without rotation, a scene
// without TC without its bookkeeping. Rules are registered in rules.hpp (one table).
#include "vec3.hpp"

namespace gg::edmd {

/// I/(m a^2) of a solid sphere: the moment of inertia of every rough rule.
inline constexpr double kSolidSphereQ = 0.4;

struct Outcome {
    double energy_loss = 0; // kinetic energy removed by the collision (>= 0)
    double virial = 0;      // impulse on i . (r_i - r_j): the collision virial
    double normal_speed = 0; // |g . n| before the collision
};

/// Masses of an unequal pair, for the rules of mixtures (docs/theory.md 11.4): the fractions
/// m_j/(m_i + m_j) and m_i/(m_i + m_j) of the impulse's velocity change, the reduced mass, and the
/// pair's restitution; for rough spheres (theory.md 11.6) also the radii, the masses, the spin
/// changes per unit tangential velocity change frac/(q a), and the pair's Coulomb friction.
/// A rule that supports mixtures also has
///   Outcome collide(Vec3& vi, Vec3& vj, Vec3* wi, Vec3* wj, const Vec3& n, const PairMasses& m) const;
/// whose virial is per unit contact distance (the engine multiplies by sigma_ij).
struct PairMasses {
    double frac_i, frac_j, reduced;
    double restitution; // the pair's normal restitution ([[species_pairs]])
    std::size_t pair = 0; // the pair of species (SpeciesTable::pair_index): per-pair models look it up
    // Rough spheres only (PairMasses::rough):
    double radius_i = 0.5, radius_j = 0.5, mass_i = 1.0, mass_j = 1.0;
    double spin_i = 0.0, spin_j = 0.0; // |dw| per unit |dv_rel,t| impulse: frac/(q a), with q = I/(m a^2)
    double friction = 0.0;             // the pair's Coulomb friction ([[species_pairs]])
    static PairMasses of(double mi, double mj, double e) {
        return {mj / (mi + mj), mi / (mi + mj), mi * mj / (mi + mj), e, 0};
    }
    static PairMasses rough(double mi, double mj, double ai, double aj, double e, double mu, double q) {
        PairMasses p = of(mi, mj, e);
        p.radius_i = ai;
        p.radius_j = aj;
        p.mass_i = mi;
        p.mass_j = mj;
        p.spin_i = p.frac_i / (q * ai);
        p.spin_j = p.frac_j / (q * aj);
        p.friction = mu;
        return p;
    }
};

/// Kinetic energy of a pair (translation and, where present, rotation), reduced units.
inline double pair_energy(const Vec3& vi, const Vec3& vj, const Vec3* wi, const Vec3* wj) {
    double e = 0.5 * (norm2(vi) + norm2(vj));
    if (wi) e += 0.05 * (norm2(*wi) + norm2(*wj)); // I/2 with I = 1/10
    return e;
}

} // namespace gg::edmd
