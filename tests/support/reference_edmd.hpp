#pragma once
// The slow, obviously-correct twin of the edmd engine: every event, all particles are streamed
// to the present and wrapped into the box, and every pair is checked against the 125 periodic
// images within two boxes (in a small dilute box a sphere can fly further than one box before
// its next collision). O(N^2) per event; for tests with a few dozen spheres only. A state with
// per-sphere diameters and masses (a mixture) uses each pair's contact distance and the rule's
// collision of unequal masses. With set_shear(rate), the images are the Lees-Edwards ones: image
// (kx, ky, kz) of j at r_j + (kx L + ky o(t), ky L, kz L) moving with v_j + ky rate L x, o(t) =
// rate L t mod L, and a sphere wrapped through y = 0 or L moves by -+o along x and -+rate L in v_x.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "collision_rule.hpp"
#include "edmd/engine.hpp"
#include "contact_time.hpp"
#include "lees_edwards.hpp"
#include "particle_state.hpp"

namespace gg::test {

template <class Rule> class ReferenceEdmd {
public:
    ReferenceEdmd(ParticleState s, Rule rule) : s_(std::move(s)), rule_(rule), le_{s_.box_side, 0.0} {
        if (Rule::kRotation && s_.angular_velocity.empty()) s_.angular_velocity.assign(s_.size(), Vec3{});
    }
    struct Hit {
        double t;
        int i, j;
        int image = 0; // shear: j's image was this many periods up
    };
    /// Advances to the next collision and performs it.
    Hit step() {
        const double L = s_.box_side;
        Hit best{std::numeric_limits<double>::infinity(), -1, -1};
        Vec3 best_shift{};
        int best_ky = 0;
        const int n = static_cast<int>(s_.size());
        for (int i = 0; i < n; ++i)
            for (int j = i + 1; j < n; ++j)
                for (int k = 0; k < 125; ++k) {
                    const int ky = (k / 5) % 5 - 2;
                    const Vec3 shift{(k % 5 - 2) * L + ky * le_.offset(now_), ky * L, (k / 25 - 2) * L};
                    Vec3 dv = s_.velocity[j] - s_.velocity[i];
                    dv.x += ky * le_.jump();
                    const double sig = s_.diameter.empty() ? 1.0 : 0.5 * (s_.diameter[i] + s_.diameter[j]);
                    const double dt = edmd::contact_time(s_.position[j] + shift - s_.position[i], dv, sig * sig);
                    if (dt < best.t) {
                        best = {dt, i, j};
                        best_shift = shift;
                        best_ky = ky;
                    }
                }
        if (best.i < 0) return best; // nothing approaches: no collision ever
        for (int i = 0; i < n; ++i) s_.position[i] += s_.velocity[i] * best.t;
        const double o_before = le_.offset(now_);
        now_ += best.t;
        best_shift.x += best_ky * (le_.offset(now_) - o_before); // the image slid meanwhile
        best_shift.x -= L * std::nearbyint((s_.position[best.j].x + best_shift.x - s_.position[best.i].x) / L);
        const Vec3 dr = s_.position[best.j] + best_shift - s_.position[best.i];
        s_.velocity[best.j].x += best_ky * le_.jump(); // collide in the image's frame
        const Vec3 nrm = dr * (-1.0 / norm(dr));
        Vec3* wi = Rule::kRotation ? &s_.angular_velocity[best.i] : nullptr;
        Vec3* wj = Rule::kRotation ? &s_.angular_velocity[best.j] : nullptr;
        if (!s_.mass.empty()) {
            // A mixture: the rule's collision of unequal spheres (a rule without one cannot be the
            // reference of a mixture: a compile error, not a silent fallback to equal masses).
            const double e = pair_restitution_.empty() ? rule_.restitution
                                                       : pair_restitution_[species_[best.i] * 2 + species_[best.j]];
            edmd::PairMasses pm = edmd::PairMasses::of(s_.mass[best.i], s_.mass[best.j], e);
            if constexpr (Rule::kRotation)
                pm = edmd::PairMasses::rough(s_.mass[best.i], s_.mass[best.j], 0.5 * s_.diameter[best.i],
                                             0.5 * s_.diameter[best.j], e, rule_.friction, edmd::kSolidSphereQ);
            rule_.collide(s_.velocity[best.i], s_.velocity[best.j], wi, wj, nrm, pm);
        } else {
            rule_.collide(s_.velocity[best.i], s_.velocity[best.j], wi, wj, nrm);
        }
        s_.velocity[best.j].x -= best_ky * le_.jump();
        for (int i = 0; i < n; ++i) {
            Vec3& r = s_.position[i];
            const double ky = std::floor(r.y / L); // periods above the box: back by ky (o, L, 0)
            r.y -= ky * L;
            r.x -= ky * le_.offset(now_);
            s_.velocity[i].x -= ky * le_.jump();
            for (int d = 0; d < 3; ++d) r[d] -= L * std::floor(r[d] / L);
        }
        return {now_, best.i, best.j, best_ky};
    }
    /// Lees-Edwards images at this shear rate (reduced; 0: periodic).
    void set_shear(double rate) { le_ = LeesEdwards{s_.box_side, rate}; }
    const ParticleState& state() const { return s_; }
    /// Binary mixtures: each sphere's species (0 or 1) and the restitution of each ordered pair of
    /// species, e[a * 2 + b] (empty: the rule's restitution for every pair).
    void set_pair_restitution(std::vector<int> species, std::vector<double> e) {
        species_ = std::move(species);
        pair_restitution_ = std::move(e);
    }

private:
    ParticleState s_;
    Rule rule_;
    LeesEdwards le_{1.0, 0.0};
    std::vector<int> species_;
    std::vector<double> pair_restitution_;
    double now_ = 0;
};

/// The engine's collision log against the reference, one collision at a time: the same pair at the
/// same time (to 1e-9 relative), for all `n` collisions (the log must hold n).
template <class Rule> void expect_same_collisions(const std::vector<edmd::CollisionRecord>& log, ReferenceEdmd<Rule>& ref,
                                                  std::size_t n) {
    ASSERT_EQ(log.size(), n);
    for (std::size_t k = 0; k < n; ++k) {
        const auto hit = ref.step();
        ASSERT_EQ(std::min(log[k].i, log[k].j), hit.i) << "collision " << k;
        ASSERT_EQ(std::max(log[k].i, log[k].j), hit.j) << "collision " << k;
        ASSERT_NEAR(log[k].time, hit.t, 1e-9 * (1 + hit.t)) << "collision " << k;
    }
}

} // namespace gg::test
