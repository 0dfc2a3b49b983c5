#pragma once
// The cooling theory that applies to a scene, in one place, so that every number printed next
// to a measurement (run's result line, summary, `check`, plots, H5MD) is the theory for that
// scene and says which it is (docs/theory.md):
//   smooth spheres (contact.friction = 0): Haff's law with the Enskog cooling rate;
//   rough spheres (friction > 0): the Walton-rule kinetic theory of T_tr and T_rot
//   (theory::WaltonCooling), integrated from the scene's initial T_rot/T_tr.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "analysis/theory.hpp"
#include "scene.hpp"

namespace gg::analysis {

struct CoolingTheory {
    std::string name;          // which theory, for every line that prints one of its numbers
    bool rough = false;
    double tau = 0;            // s, Haff time of T_tr at the start (initial T_rot/T_tr)
    double tau_asymptotic = 0; // s, at the asymptotic ratio (smooth: = tau; inf if none)
    double ratio_initial = 0, ratio_asymptotic = 0; // T_rot/T_tr (asymptotic: inf if it grows)
    /// Critical box side of the shear instability (m), with the scene's largest translational
    /// cooling rate over the run (rough: at the initial ratio; the shear viscosity stays the
    /// smooth-sphere Enskog one, docs/theory.md).
    double critical_box_size = 0;
    /// Predicted translational and rotational kinetic energies of the whole gas (J) at times (s).
    std::vector<std::pair<double, double>> energies(const std::vector<double>& times) const;

    // internals for energies()
    double nu = 0, sigma = 0, mass = 0, t_tr0 = 0, t_rot0 = 0, count = 0;
    std::shared_ptr<const theory::WaltonCooling> walton; // rough scenes
};

/// The theory of a scene. Rough scenes cost a quadrature of ~0.1 s (check and the end of a run
/// only; scene parsing never calls this).
CoolingTheory cooling_theory(const Scene& scene);

} // namespace gg::analysis
