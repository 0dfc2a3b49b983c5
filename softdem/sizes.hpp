#pragma once
// The sizes and masses of the spheres as a policy of the time-stepping loop (engine_impl.hpp),
// as in edmd (edmd/sizes.hpp): EqualSpheres compiles every existing loop as before; Mixture
// (docs/theory.md 11.5) keeps each sphere's radius, inverse mass and species in the loop's
// internal order and the normal model (Walton-Braun, or viscoelastic Hertz) of each pair of species; the internal arrays are
// rebuilt from the species table for any internal-to-user map (renumbering, a checkpoint).
#include <algorithm>
#include <cstdint>
#include <vector>

#include "models/cundall_strack.hpp"
#include "models/hertz_viscoelastic.hpp"
#include "models/walton_braun.hpp"
#include "particle_state.hpp"
#include "species.hpp"

namespace gg::softdem {

struct EqualSpheres {
    static constexpr bool kActive = false;
};

/// Normal: each pair's normal model (Walton-Braun, or the viscoelastic Hertz contact, theory.md 11.7).
template <class Normal> struct MixtureOf {
    static constexpr bool kActive = true;
    SpeciesTable table;                  // each sphere's species (user order) and the species' sizes
    std::vector<Normal> pair_model;      // per unordered pair of species (SpeciesTable::pair_index), reduced
    std::vector<CundallStrack> pair_tangential; // rough mixtures: each pair's k_t and mu (else empty)
    std::vector<double> radius, inv_mass, inv_inertia; // internal order (inv_inertia: rough mixtures)
    std::vector<std::int32_t> species;
    std::vector<std::uint64_t> pair_contacts; // contacts begun, per pair of species
    double reach = 1.0;                       // the largest diameter (reduced)

    MixtureOf() = default;
    MixtureOf(SpeciesTable t, std::vector<Normal> models, std::vector<CundallStrack> tangential = {})
        : table(std::move(t)), pair_model(std::move(models)), pair_tangential(std::move(tangential)) {
        reach = *std::max_element(table.diameter.begin(), table.diameter.end());
        pair_contacts.assign(table.pairs(), 0);
        std::vector<int> identity(table.of.size());
        for (std::size_t i = 0; i < identity.size(); ++i) identity[i] = static_cast<int>(i);
        arrange(identity);
    }
    /// The internal arrays for the internal-to-user map `id`.
    void arrange(const std::vector<int>& id) {
        radius.resize(id.size());
        inv_mass.resize(id.size());
        inv_inertia.resize(pair_tangential.empty() ? 0 : id.size());
        species.resize(id.size());
        for (std::size_t i = 0; i < id.size(); ++i) {
            const auto k = static_cast<std::size_t>(table.of[static_cast<std::size_t>(id[i])]);
            radius[i] = 0.5 * table.diameter[k];
            inv_mass[i] = 1.0 / table.mass[k];
            if (!pair_tangential.empty()) inv_inertia[i] = 1.0 / table.inertia(k);
            species[i] = static_cast<std::int32_t>(k);
        }
    }
    std::size_t pair(int i, int j) const { return table.pair_index(species[i], species[j]); }
    /// Diameter and mass of the sphere with user id u.
    double user_diameter(std::size_t u) const { return table.diameter[static_cast<std::size_t>(table.of[u])]; }
    double user_mass(std::size_t u) const { return table.mass[static_cast<std::size_t>(table.of[u])]; }
};

using Mixture = MixtureOf<WaltonBraun>;
using ViscoelasticMixture = MixtureOf<HertzViscoelastic>;

} // namespace gg::softdem
