#pragma once
// Viscoelastic spheres of a mixture (docs/theory.md 11.7): the wrapped rule of unequal spheres with
// each collision's normal restitution e(q) of the viscoelastic contact, q = beta_ij g_n^{1/5}, where
// beta_ij = A (rho_ij/m_ij)^{2/5} is the pair of species' own (the Hertz contact of radii R_i, R_j,
// reduced mass m_ij, and the material's dissipation time A). The mixture form of viscoelastic.hpp:
// only the mixture loops use it, so the equal-sphere rule stays as it was. Parameters: one beta
// per unordered pair of species (SpeciesTable::pair_index), physical; the engine keeps the internal
// values in step with its velocity rescalings through rescale().
#include <cmath>
#include <vector>

#include "analysis/viscoelastic.hpp"
#include "collision_rule.hpp"

namespace gg::edmd {

template <class Rule> struct ViscoelasticPairs {
    static constexpr bool kRotation = Rule::kRotation;
    static constexpr bool kTc = false;
    Rule rule;
    std::vector<double> beta_reduced; // per pair: beta_ij velocity_std^{1/5} (g in units of velocity_std)
    std::vector<double> beta;         // for the engine's internal velocities (rescale())
    const analysis::ViscoelasticRestitution* table = &analysis::ViscoelasticRestitution::get();

    /// The engine's internal velocities are lambda times the reduced ones.
    void rescale(double lambda) {
        beta.resize(beta_reduced.size());
        const double f = std::pow(lambda, -0.2);
        for (std::size_t p = 0; p < beta.size(); ++p) beta[p] = beta_reduced[p] * f;
    }

    Outcome collide(Vec3& vi, Vec3& vj, Vec3* wi, Vec3* wj, const Vec3& n, const PairMasses& m) const {
        PairMasses pm = m;
        pm.restitution = (*table)(beta[m.pair] * std::pow(std::max(0.0, -dot(vi - vj, n)), 0.2));
        return rule.collide(vi, vj, wi, wj, n, pm);
    }
};

} // namespace gg::edmd
