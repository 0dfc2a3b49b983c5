#pragma once
// The sizes and masses of the spheres, as a policy of the event loop (engine_impl.hpp):
// EqualSpheres (diameter 1, mass 1: every existing loop, compiled as before) or Mixture (each
// sphere's radius, mass and species, docs/theory.md 11.4), so that the monodisperse loops carry
// no per-pair lookups. Arrays are in the engine's internal order (renumbered with the spheres);
// `user_*` keep the user's order, from which a checkpoint's permutation rebuilds them.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "analysis/mixture.hpp"
#include "particle_state.hpp"
#include "species.hpp"

namespace gg::edmd {

struct EqualSpheres {
    static constexpr bool kActive = false;
};

struct Mixture {
    static constexpr bool kActive = true;
    SpeciesTable table;
    std::vector<double> radius, mass; // internal order
    std::vector<std::int32_t> species;
    std::vector<double> user_radius, user_mass;
    std::vector<std::uint64_t> pair_collisions; // per unordered pair of species (table.pair_index)
    double max_diameter = 1.0;
    double rate_coefficient = 0.0; // collisions per particle per unit time at T = 1 (BMCSL Enskog; reduced)

    Mixture() = default;
    Mixture(const Scene& scene, const ParticleState& st) : table(species_table(scene)) {
        user_mass = st.mass;
        user_radius.resize(st.diameter.size());
        for (std::size_t i = 0; i < st.diameter.size(); ++i) user_radius[i] = 0.5 * st.diameter[i];
        max_diameter = 0.0;
        for (double d : table.diameter) max_diameter = std::max(max_diameter, d);
        pair_collisions.assign(table.pairs(), 0);
        const double volume = st.box_side * st.box_side * st.box_side;
        std::vector<theory::MixtureSpecies> mix;
        for (std::size_t k = 0; k < table.size(); ++k)
            mix.push_back({static_cast<double>(table.count[k]) / volume, table.diameter[k], table.mass[k]});
        rate_coefficient = theory::mixture_collision_rate(mix, 1.0);
        std::vector<int> identity(user_mass.size());
        for (std::size_t i = 0; i < identity.size(); ++i) identity[i] = static_cast<int>(i);
        arrange(identity);
    }
    /// The internal arrays for the internal-to-user map `id`.
    void arrange(const std::vector<int>& id) {
        radius.resize(id.size());
        mass.resize(id.size());
        species.resize(id.size());
        for (std::size_t i = 0; i < id.size(); ++i) {
            const auto u = static_cast<std::size_t>(id[i]);
            radius[i] = user_radius[u];
            mass[i] = user_mass[u];
            species[i] = table.of[u];
        }
    }
};

} // namespace gg::edmd
