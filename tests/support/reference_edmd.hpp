#pragma once
// The slow, obviously-correct twin of the edmd engine: every event, all particles are streamed
// to the present and every pair is checked against all 27 periodic images. O(N^2) per event;
// for tests with a few dozen spheres only.
#include <limits>
#include <vector>

#include "contact_time.hpp"
#include "particle_state.hpp"

namespace gg::test {

template <class Rule> class ReferenceEdmd {
public:
    ReferenceEdmd(ParticleState s, Rule rule) : s_(std::move(s)), rule_(rule) {
        if (Rule::kRotation && s_.angular_velocity.empty()) s_.angular_velocity.assign(s_.size(), Vec3{});
    }
    struct Hit {
        double t;
        int i, j;
    };
    /// Advances to the next collision and performs it.
    Hit step() {
        const double L = s_.box_side;
        Hit best{std::numeric_limits<double>::infinity(), -1, -1};
        Vec3 best_shift{};
        const int n = static_cast<int>(s_.size());
        for (int i = 0; i < n; ++i)
            for (int j = i + 1; j < n; ++j)
                for (int k = 0; k < 27; ++k) {
                    const Vec3 shift{(k % 3 - 1) * L, ((k / 3) % 3 - 1) * L, (k / 9 - 1) * L};
                    const double dt = edmd::contact_time(s_.position[j] + shift - s_.position[i],
                                                         s_.velocity[j] - s_.velocity[i], 1.0);
                    if (dt < best.t) {
                        best = {dt, i, j};
                        best_shift = shift;
                    }
                }
        for (int i = 0; i < n; ++i) s_.position[i] += s_.velocity[i] * best.t;
        now_ += best.t;
        const Vec3 dr = s_.position[best.j] + best_shift - s_.position[best.i];
        const Vec3 nrm = dr * (-1.0 / norm(dr));
        Vec3* wi = Rule::kRotation ? &s_.angular_velocity[best.i] : nullptr;
        Vec3* wj = Rule::kRotation ? &s_.angular_velocity[best.j] : nullptr;
        rule_.collide(s_.velocity[best.i], s_.velocity[best.j], wi, wj, nrm);
        return {now_, best.i, best.j};
    }
    const ParticleState& state() const { return s_; }

private:
    ParticleState s_;
    Rule rule_;
    double now_ = 0;
};

} // namespace gg::test
