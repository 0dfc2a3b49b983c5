#pragma once
// When two hard spheres meet: geometry and kinematics only, no collision law.
//
// For relative position dr = r_j - r_i and velocity dv = v_j - v_i, contact at distance sigma
// solves |dr + dv t|^2 = sigma^2. With b = dr.dv, c = |dr|^2 - sigma^2, a = |dv|^2 the earlier
// root is t = c / (-b + sqrt(b^2 - a c)), the form without cancellation for b < 0.
// Robustness rules (Bannerman et al. 2014): receding or parallel pairs (b >= 0) never collide;
// a pair found overlapping by round-off (c < 0) and approaching collides at once (t = 0), so it
// can never tunnel through its partner.
#include <algorithm>
#include <cmath>
#include <limits>

#include "vec3.hpp"

namespace gg::edmd {

inline constexpr double kNever = std::numeric_limits<double>::infinity();

/// The earlier root for an approaching pair (b < 0) whose paths meet (disc = b^2 - a c > 0):
/// touching or overlapping (c <= 0) means now.
inline double contact_root(double b, double c, double disc) { return c <= 0.0 ? 0.0 : c / (-b + std::sqrt(disc)); }

/// Time from now until contact at distance sigma (squared: sigma2), or kNever.
inline double contact_time(const Vec3& dr, const Vec3& dv, double sigma2) {
    const double b = dot(dr, dv);
    if (b >= 0.0) return kNever;
    const double c = norm2(dr) - sigma2;
    if (c <= 0.0) return 0.0;
    const double a = norm2(dv);
    const double disc = b * b - a * c;
    if (disc <= 0.0) return kNever;
    return contact_root(b, c, disc);
}

/// Time until the coordinate x (velocity v) leaves [lo, hi], and through which face (+1/-1;
/// 0 and kNever at rest). Written without branches: the sign of v is a coin toss per dimension,
/// so branches on it would be mispredicted half the time.
inline double face_time(double x, double v, double lo, double hi, int& dir) {
    // (Selections by index: compilers turn conditional expressions on doubles into branches.)
    const int up = v > 0.0, moving = v != 0.0;
    dir = up - (v < 0.0);
    const double wall[2] = {lo, hi}, divisor[2] = {1.0, v};
    const double t[2] = {kNever, std::max(0.0, (wall[up] - x) / divisor[moving])};
    return t[moving];
}

} // namespace gg::edmd
