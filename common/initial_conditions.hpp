#pragma once
// Initial states that work at any solid fraction up to the FCC limit.
//
// Positions: the spheres are put on a random subset of the sites of a cubic lattice that fills
// the cube (FCC; BCC or simple cubic when they space the sites wider and FCC's are closer than
// a diameter for this N), then melted by
// `initial.melt_sweeps` sweeps of hard-sphere Monte Carlo (trial displacements rejected on
// overlap, step adapted towards 40 % acceptance). Random sequential addition is not used: it
// jams near 0.38. Above the freezing density (~0.494) the melted state stays partly crystalline.
// Velocities: Gaussian components with zero total momentum; with `initial.exact_energy` they
// are rescaled so that E0 = (3/2) N m velocity_std^2 exactly.
#include "particle_state.hpp"
#include "scene.hpp"

namespace gg {

/// Builds the initial state of a scene in reduced units.
ParticleState make_initial_state(const Scene& scene);

/// Above this solid fraction the Monte Carlo growth from a lattice whose sites are closer than a
/// diameter does not reach one diameter (measured: docs/decisions.md 28).
inline constexpr double kMaxGrowthFraction = 0.6;
/// Mixtures: the overlap relaxation of the lattice start is not tried above this solid fraction.
inline constexpr double kMaxMixtureFraction = 0.6;
/// Refuses (ConfigError) a solid fraction that placement cannot reach for this count: called by
/// `check` and `run` before anything runs, so that a hopeless placement is not tried for seconds.
void validate_placement(const Scene& scene);

/// Smallest pair distance (reduced units), by cell list; for overlap tests. Mixtures (per-sphere
/// diameters): the smallest r_ij / sigma_ij, sigma_ij = (d_i + d_j)/2.
double minimum_pair_distance(const ParticleState& state);

} // namespace gg
