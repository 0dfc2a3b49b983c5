#pragma once
// The sizes and masses of the spheres as a policy of the time-stepping loop (engine_impl.hpp),
// as in edmd (edmd/sizes.hpp): EqualSpheres compiles every existing loop as before; Mixture
// (docs/theory.md 11.5) keeps each sphere's radius, inverse mass and species in the loop's
// internal order and the Walton-Braun spring of each pair of species. `user_*` keep the user's
// order, from which a renumbering or a checkpoint's permutation rebuilds the internal arrays.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "models/walton_braun.hpp"
#include "particle_state.hpp"
#include "species.hpp"

namespace gg::softdem {

struct EqualSpheres {
    static constexpr bool kActive = false;
};

struct Mixture {
    static constexpr bool kActive = true;
    SpeciesTable table;
    std::vector<WaltonBraun> pair_model; // per unordered pair of species (SpeciesTable::pair_index), reduced
    std::vector<double> radius, inv_mass; // internal order
    std::vector<std::int32_t> species;
    std::vector<double> user_radius, user_inv_mass;
    std::vector<std::uint64_t> pair_contacts; // contacts begun, per pair of species
    double reach = 1.0;                       // the largest diameter (reduced)

    Mixture() = default;
    Mixture(SpeciesTable t, std::vector<WaltonBraun> models, const ParticleState& st)
        : table(std::move(t)), pair_model(std::move(models)) {
        user_radius.resize(st.diameter.size());
        user_inv_mass.resize(st.mass.size());
        for (std::size_t i = 0; i < st.diameter.size(); ++i) {
            user_radius[i] = 0.5 * st.diameter[i];
            user_inv_mass[i] = 1.0 / st.mass[i];
        }
        reach = *std::max_element(table.diameter.begin(), table.diameter.end());
        pair_contacts.assign(table.pairs(), 0);
        std::vector<int> identity(user_radius.size());
        for (std::size_t i = 0; i < identity.size(); ++i) identity[i] = static_cast<int>(i);
        arrange(identity);
    }
    /// The internal arrays for the internal-to-user map `id`.
    void arrange(const std::vector<int>& id) {
        radius.resize(id.size());
        inv_mass.resize(id.size());
        species.resize(id.size());
        for (std::size_t i = 0; i < id.size(); ++i) {
            const auto u = static_cast<std::size_t>(id[i]);
            radius[i] = user_radius[u];
            inv_mass[i] = user_inv_mass[u];
            species[i] = table.of[u];
        }
    }
    std::size_t pair(int i, int j) const { return table.pair_index(species[i], species[j]); }
};

} // namespace gg::softdem
