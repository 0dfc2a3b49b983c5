#pragma once
// One binary collision integrated by the engine itself (the same Loop, contact models and
// velocity-Verlet step as a run): the realised normal and tangential restitution against the
// model's values, over impact angle and the phase of first contact within a step
// (docs/theory.md 5.5, `softdem impact`).
#include <vector>

#include "driver.hpp"
#include "scene.hpp"

namespace gg::softdem {

struct ImpactOutcome {
    double restitution = 0;      // -g_n'/g_n of the contact point
    double beta = 0;             // -(g_t' . g_t)/|g_t|^2 of the contact point (-1: no tangential force)
};

/// Two of the scene's spheres meet at relative speed 2 velocity_std with angle `angle` (rad)
/// between the relative velocity and the line of centres at contact; the first contact falls a
/// fraction `phase` in [0, 1) of a step after a step boundary. dt_reduced <= 0: the scene's step.
ImpactOutcome impact(const Scene& scene, double angle, double phase, double dt_reduced = 0);

/// The model's own outcome, the continuous equations (dt -> 0): the engine at 20000 steps per
/// contact. Head on, the restitution is contact.restitution; oblique, the line of centres turns
/// during the contact and the soft model's restitution departs from it (by 0.7 % at 85 degrees
/// for the default scene), a property of the model, not of the step.
ImpactOutcome impact_model(const Scene& scene, double angle);

/// Walton's gross-sliding value beta = -1 + mu (1 + e) (1 + 1/kappa) cot(angle), kappa = 2/5
/// (solid spheres), which the model reaches when the contact slides throughout; -1 when smooth.
/// Viscoelastic spheres: e = e(v_n) at the impact's normal speed.
double sliding_beta(const Scene& scene, double angle);


/// Every angle in `angles_deg` (0 = head on) at `phases` phases of first contact (midpoints of
/// [0, 1)) at the scene's step; errors against impact_model().
std::vector<ImpactRow> impact_table(const Scene& scene, const std::vector<double>& angles_deg, int phases);

} // namespace gg::softdem
