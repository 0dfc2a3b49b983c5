#pragma once
// Kinetic theory of a mixture of rough inelastic hard spheres with Walton's rule (docs/theory.md
// 11.6): each species i has a translational temperature T_i = m_i <v_x^2>_i and a rotational one
// Tr_i = I_i <w_x^2>_i (I_i = q m_i (sigma_i/2)^2), and each pair (i, j) a normal restitution e_ij
// and a Coulomb friction mu_ij; beta0 is the tangential restitution of sticking impacts.
// Under molecular chaos with Maxwellian translational and rotational velocities (the
// approximation of Garzo & Dufty 1999 for smooth mixtures, of Huthmann & Zippelius 1997 for
// rough equal spheres, and of Santos, Kremer & Garzo, Prog. Theor. Phys. Suppl. 184, 31 (2010)
// for rough mixtures with constant beta), every species' energy changes at the rate
//   dT_i/dt  = (2/3) sum_j nu_ij <dE_tr,i>_ij,   dTr_i/dt = (2/3) sum_j nu_ij <dE_rot,i>_ij,
// nu_ij = n_j chi_ij sigma_ij^2 sqrt(8 pi v_ij^2), v_ij^2 = T_i/m_i + T_j/m_j (BMCSL chi_ij), with
// the mean changes per collision of theory.md 11.6. With Coulomb sliding, beta depends on each
// impact through |g_n|/|g_t|; the two averages over the impact that this needs are done here in
// closed form over |g_n| and by quadrature over |g_t|. Reduces to Garzo-Dufty for mu = 0 and to
// WaltonCooling (theory.hpp) for one species (both tested). Any consistent units.
// Viscoelastic smooth mixtures (theory.md 11.7): each pair's restitution e(q) of the viscoelastic
// contact, q = beta_ij g_n^{1/5} (analysis::ViscoelasticRestitution), averaged over the colliding
// pairs' normal speeds; then no HCS exists (e -> 1 as the gas cools) and only rates() and
// temperatures() apply.
#include <memory>
#include <vector>

#include "analysis/mixture.hpp"

namespace gg::theory {

class MixtureCooling {
public:
    /// `restitution`, `friction`: per unordered pair of species (mixture_pair order).
    MixtureCooling(std::vector<MixtureSpecies> species, std::vector<double> restitution,
                   std::vector<double> friction, double beta0, double q = 0.4);
    /// Smooth viscoelastic spheres: beta_ij = A (rho_ij/m_ij)^{2/5} per pair (in the units of the
    /// temperatures and masses: q = beta_ij g_n^{1/5}, g_n a speed).
    static MixtureCooling viscoelastic(std::vector<MixtureSpecies> species, std::vector<double> beta);

    struct Temperatures {
        std::vector<double> tr, rot; // per species
    };
    /// dT_i/dt and dTr_i/dt at the temperatures `t`.
    Temperatures rates(const Temperatures& t) const;
    /// The homogeneous cooling state: all temperatures relative to T_0 (tr[0] = 1), and the common
    /// cooling rate zeta = -dlnT/dt at tr[0] = `temperature`. A rotational ratio is infinite where
    /// rotation freezes (small friction: Tr/T grows without bound), and then zeta is that of the
    /// other temperatures.
    struct Hcs {
        Temperatures ratio;
        double cooling_rate = 0;
        bool converged = false;
    };
    Hcs hcs(double temperature) const;
    /// Integrates the rates (RK4, steps of 1 % of the fastest relaxation) from `initial`;
    /// returns the temperatures at `times` (ascending, from 0).
    std::vector<Temperatures> temperatures(const Temperatures& initial, const std::vector<double>& times) const;
    /// Mean changes of species i's translational and rotational energy in one collision with a
    /// sphere of species j, at the temperatures `t` (the terms of rates()).
    std::pair<double, double> energy_changes(int i, int j, const Temperatures& t) const;

    std::size_t size() const { return species_.size(); }

    /// A linear-interpolation table of two functions on a uniform grid (mixture_cooling.cpp):
    /// the impact averages G1/p and G2/p^2 over p = w/(1 + w), or ln B1 and ln B2 over ln kappa from lo.
    struct Table {
        std::vector<double> a, b;
        double lo = 0, step = 0;
    };

private:
    std::vector<MixtureSpecies> species_;
    std::vector<double> e_, mu_, chi_;
    double beta0_, q_;
    std::shared_ptr<const Table> impact_;  // of 1 + beta0, shared between instances
    std::vector<double> ve_beta_;          // viscoelastic: per pair (empty: constant e)
    std::shared_ptr<const Table> deficit_; // viscoelastic: ln <(1 - e) x^2>, ln <(1 - e)^2 x^2> over ln kappa
    std::pair<double, double> normal_means(int pair, double v2) const;
    std::pair<double, double> impact_means(int pair, double s) const;
};

} // namespace gg::theory
