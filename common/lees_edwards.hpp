#pragma once
// Boundary policies of both engines' loops (their last template parameter): the periodic cube
// (nothing: the loops compile exactly as without the parameter), or the Lees-Edwards sliding
// brick of uniform shear flow (docs/theory.md 12).
//
// Lees-Edwards (Lees & Edwards, J. Phys. C 5, 1921 (1972)): flow along x, gradient along y,
// u_x(y) = rate (y - L/2). The periodic image of the box one period up (y + L) moves along x
// with the velocity jump J = rate L and is displaced by offset(t) = J t mod L; x and z stay
// plainly periodic. A sphere leaving through y = L re-enters at y = 0 with x - offset and
// v_x - J (its velocity relative to the local flow, its peculiar velocity, is kept); an image k
// periods up sits at r + k (offset, L, 0) and moves with v + k J x. Everything here is in the
// engines' reduced units.
#include <cmath>

#include "vec3.hpp"

namespace gg {

struct Periodic {
    static constexpr bool kActive = false;
};

struct LeesEdwards {
    static constexpr bool kActive = true;
    double side = 1.0; // L
    double rate = 0.0; // shear rate du_x/dy

    /// The velocity of the image one period up relative to the box: J = rate L.
    double jump() const { return rate * side; }
    /// The x displacement of the image one period up at time t, in [0, L).
    double offset(double t) const {
        double o = std::fmod(jump() * t, side);
        if (o < 0.0) o += side;
        if (o >= side) o -= side;
        return o;
    }
    /// The sheared minimum image of d = r_j - r_i (wrapped positions) at image offset o: d is
    /// replaced by the displacement to j's nearest image; returns how many periods up that image
    /// is (-1, 0 or 1), so that its velocity is v_j + k J x.
    int minimum_image(Vec3& d, double o) const {
        int k = 0;
        if (d.y > 0.5 * side) {
            d.y -= side;
            d.x -= o;
            k = -1;
        } else if (d.y < -0.5 * side) {
            d.y += side;
            d.x += o;
            k = 1;
        }
        d.x -= side * std::nearbyint(d.x / side);
        if (d.z > 0.5 * side) d.z -= side;
        else if (d.z < -0.5 * side) d.z += side;
        return k;
    }
    /// Brings a sphere that has left through y = 0 or y = L back into the box (x by the image
    /// offset o, v_x by J; x rewrapped): returns the periods it moved up (+1 through y = 0, -1
    /// through y = L, 0 if inside). img counts the periods crossed per dimension.
    template <class Image> int wrap_y(Vec3& r, Vec3& v, double o, Image& img) const {
        int k = 0;
        if (r.y >= side) {
            r.y -= side;
            if (r.y >= side) r.y = 0.0;
            k = -1;
        } else if (r.y < 0.0) {
            r.y += side;
            if (r.y >= side) r.y = 0.0; // round-off at the upper face
            k = 1;
        }
        if (k != 0) move_along(r, v, k, o, img);
        return k;
    }
    /// The x and v_x of a sphere taken k periods up or down through y (its y moved by the caller):
    /// x by k o, rewrapped into [0, L), v_x by k J, and the image counts.
    template <class Image> void move_along(Vec3& r, Vec3& v, int k, double o, Image& img) const {
        r.x += k * o;
        v.x += k * jump();
        img[1] -= k;
        if (r.x < 0.0) {
            r.x += side;
            --img[0];
        } else if (r.x >= side) {
            r.x -= side;
            ++img[0];
        }
        if (r.x >= side || r.x < 0.0) r.x = 0.0;
    }
    /// The imposed flow velocity at height y (box coordinates).
    double flow(double y) const { return rate * (y - 0.5 * side); }
};

} // namespace gg
