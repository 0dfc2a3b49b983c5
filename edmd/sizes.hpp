#pragma once
// The sizes and masses of the spheres, as a policy of the event loop (engine_impl.hpp):
// EqualSpheres (diameter 1, mass 1: every existing loop, compiled as before) or Mixture (each
// sphere's radius, mass and species, docs/theory.md 11.4), so that the monodisperse loops carry
// no per-pair lookups. Arrays are in the engine's internal order (renumbered with the spheres),
// rebuilt from the species table for any internal-to-user map (renumbering, a checkpoint).
#include <algorithm>
#include <cstdint>
#include <vector>

#include "analysis/mixture.hpp"
#include "pair_scan.hpp"
#include "particle_state.hpp"
#include "species.hpp"

namespace gg::edmd {

struct EqualSpheres {
    static constexpr bool kActive = false;
};

struct Mixture {
    static constexpr bool kActive = true;
    SpeciesTable table;                // each sphere's species (user order) and the species' sizes
    std::vector<double> radius, mass;  // internal order
    std::vector<std::int32_t> species;
    std::vector<std::uint64_t> pair_collisions; // per unordered pair of species (table.pair_index)
    double max_diameter = 1.0;
    double rate_coefficient = 0.0; // collisions per particle per unit time at T = 1 (BMCSL Enskog; reduced)
    MixtureKernel kernel = best_mixture_kernel(); // the pair scan with each pair's sigma_ij (AVX2 where the CPU has it)

    Mixture() = default;
    Mixture(const Scene& scene, const ParticleState& st) : table(species_table(scene)) {
        max_diameter = *std::max_element(table.diameter.begin(), table.diameter.end());
        pair_collisions.assign(table.pairs(), 0);
        const double volume = st.box_side * st.box_side * st.box_side;
        std::vector<theory::MixtureSpecies> mix;
        for (std::size_t k = 0; k < table.size(); ++k)
            mix.push_back({static_cast<double>(table.count[k]) / volume, table.diameter[k], table.mass[k]});
        rate_coefficient = theory::mixture_collision_rate(mix, 1.0);
        std::vector<int> identity(table.of.size());
        for (std::size_t i = 0; i < identity.size(); ++i) identity[i] = static_cast<int>(i);
        arrange(identity);
    }
    /// The internal arrays for the internal-to-user map `id`.
    void arrange(const std::vector<int>& id) {
        radius.resize(id.size());
        mass.resize(id.size());
        species.resize(id.size());
        for (std::size_t i = 0; i < id.size(); ++i) {
            const auto k = static_cast<std::size_t>(table.of[static_cast<std::size_t>(id[i])]);
            radius[i] = 0.5 * table.diameter[k];
            mass[i] = table.mass[k];
            species[i] = static_cast<std::int32_t>(k);
        }
    }
    /// Diameter and mass of the sphere with user id u.
    double user_diameter(std::size_t u) const { return table.diameter[static_cast<std::size_t>(table.of[u])]; }
    double user_mass(std::size_t u) const { return table.mass[static_cast<std::size_t>(table.of[u])]; }
};

} // namespace gg::edmd
