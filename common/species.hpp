#pragma once
// The species of a mixture in the engines' reduced units (units.hpp: the reference species 0
// has diameter 1 and mass 1), and which species each sphere is. Sphere ids are given out in
// species order, so species k holds the ids from the sum of the earlier counts on. One table for
// the initial state, the engines and the observers (docs/theory.md 11, decisions.md 40).
#include <cstdint>
#include <string>
#include <vector>

#include "scene.hpp"

namespace gg {

struct SpeciesTable {
    std::vector<std::string> names;
    std::vector<double> diameter, mass; // per species, reduced
    std::vector<std::int64_t> count;
    std::vector<std::int32_t> of;       // per sphere (user id): its species
    std::vector<double> restitution;    // per unordered pair (pair_index)
    std::vector<double> friction;       // per unordered pair: Coulomb friction (rough mixtures)

    std::size_t size() const { return names.size(); }
    bool empty() const { return names.empty(); }
    /// Index of the unordered pair (i <= j) among the size() (size() + 1)/2 pairs: (0,0), (0,1), ..., (1,1), ...
    std::size_t pair_index(int i, int j) const {
        if (i > j) std::swap(i, j);
        const auto k = static_cast<int>(size());
        return static_cast<std::size_t>(i * k - i * (i - 1) / 2 + (j - i));
    }
    std::size_t pairs() const { return size() * (size() + 1) / 2; }
    /// Moment of inertia of species k, I = m d^2/10 (a solid sphere), reduced.
    double inertia(std::size_t k) const { return 0.1 * mass[k] * diameter[k] * diameter[k]; }
};

/// The scene's species table; empty for equal spheres.
inline SpeciesTable species_table(const Scene& s) {
    SpeciesTable t;
    if (!s.is_mixture()) return t;
    const Units u = s.units();
    for (std::size_t k = 0; k < s.species.size(); ++k) {
        const Species& sp = s.species[k];
        t.names.push_back(sp.name);
        t.diameter.push_back(sp.diameter / u.length);
        t.mass.push_back(sp.mass / u.mass);
        t.count.push_back(sp.count);
        t.of.insert(t.of.end(), static_cast<std::size_t>(sp.count), static_cast<std::int32_t>(k));
    }
    t.restitution = s.pair_restitution;
    t.friction = s.pair_friction;
    return t;
}

} // namespace gg
