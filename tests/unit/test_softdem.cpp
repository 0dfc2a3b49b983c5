// softdem: contact models on binary collisions, the Verlet list against its twin, history
// across rebuilds and wrapping, energy drift order, and the stability guard.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <fmt/format.h>

#include "analysis/viscoelastic.hpp"
#include "softdem/engine.hpp"
#include "softdem/impact.hpp"
#include "softdem/progress.hpp"
#include "error.hpp"
#include "initial_conditions.hpp"
#include "models/mindlin.hpp"
#include "models/walton_braun.hpp"
#include "neighbor_list.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {

// Two spheres in a large box, approaching along x (offset b along y), reduced units.
ParticleState two_spheres(double side, double speed, double b, Vec3 spin = {}) {
    ParticleState s;
    s.box_side = side;
    const double c = 0.5 * side;
    s.position = {{c - 0.55, c - 0.5 * b, c}, {c + 0.55, c + 0.5 * b, c}};
    s.velocity = {{0.5 * speed, 0, 0}, {-0.5 * speed, 0, 0}};
    s.angular_velocity = {spin, {}};
    s.image.assign(2, {0, 0, 0});
    return s;
}

Scene two_body_scene(double e, double mu) {
    // Solid fraction 1e-4 with 2 spheres: box of ~22 diameters; K1 matched to Hertz at 1 m/s.
    return test::scene("[particles]\ncount = 2\n[box]\nsolid_fraction = 1e-4\n[contact]\nrestitution = " +
                       std::to_string(e) + "\nfriction = " + std::to_string(mu) + "\n");
}

struct Collision {
    double restitution, duration, beta;
    Vec3 l0, l1;
};

// Runs one binary collision to separation; measures e, the time with non-zero force and beta.
Collision collide(double e, double mu, double speed, double b, double steps_per_contact, Vec3 spin = {}) {
    const Scene sc = two_body_scene(e, mu);
    const double tc = sc.derived.contact_duration / sc.units().time();
    softdem::Options o;
    o.dt = tc / steps_per_contact;
    o.max_overlap = 0.5;
    auto sim = softdem::make_simulation(sc, two_spheres(sc.derived.box_side / sc.particles.diameter, speed, b, spin), o);
    auto angular = [](const ParticleState& s) {
        Vec3 l{};
        for (std::size_t i = 0; i < 2; ++i) {
            const Vec3 r = s.position[i] + Vec3{s.image[i][0] * s.box_side, s.image[i][1] * s.box_side, s.image[i][2] * s.box_side};
            l += cross(r, s.velocity[i]);
            if (!s.angular_velocity.empty()) l += s.angular_velocity[i] * 0.1;
        }
        return l;
    };
    const auto s0 = sim->state();
    // Normal and tangential contact velocity about the normal n (from 2 to 1).
    auto contact_velocity = [&](const ParticleState& s, const Vec3& nn) {
        Vec3 g = s.velocity[0] - s.velocity[1];
        if (!s.angular_velocity.empty()) g -= cross((s.angular_velocity[0] + s.angular_velocity[1]) * 0.5, nn);
        return std::pair{dot(g, nn), g - nn * dot(g, nn)};
    };
    // The spheres fly along x, so they meet with the normal (-sqrt(1 - b^2), -b, 0).
    const auto [gn0, gt0] = contact_velocity(s0, Vec3{-std::sqrt(1 - b * b), -b, 0});
    int with_force = 0;
    double max_overlap = 0;
    bool touched = false;
    for (int k = 0; k < 10000000; ++k) {
        sim->advance_steps(1);
        const auto s = sim->state();
        const double overlap = 1.0 - norm(s.position[1] - s.position[0]);
        if (overlap > 0) {
            touched = true;
            max_overlap = std::max(max_overlap, overlap);
            if (overlap > max_overlap * (1 - e * e) + 1e-15) ++with_force;
        } else if (touched) {
            break;
        }
    }
    const auto s1 = sim->state();
    const Vec3 d1 = s1.position[0] - s1.position[1];
    const auto [gn1, gt1] = contact_velocity(s1, d1 * (1.0 / norm(d1)));
    return {-gn1 / gn0, with_force * o.dt / tc, norm(gt0) > 0 ? -dot(gt1, gt0) / norm2(gt0) : 0.0, angular(s0), angular(s1)};
}

} // namespace

TEST(WaltonBraun, LoadingUnloadingReloading) {
    const double k1 = 2.0, e = 0.5;
    const softdem::WaltonBraun wb{k1, k1 / (e * e), 1 - e * e};
    double hist = 0;
    EXPECT_DOUBLE_EQ(wb.force(0.1, hist).force, 0.2); // loading K1
    EXPECT_DOUBLE_EQ(hist, 0.1);
    const double delta0 = 0.1 * (1 - e * e);
    EXPECT_DOUBLE_EQ(wb.force(0.09, hist).force, 8.0 * (0.09 - delta0)); // unloading K2
    EXPECT_DOUBLE_EQ(wb.force(0.095, hist).force, 8.0 * (0.095 - delta0)); // reloading on K2
    EXPECT_DOUBLE_EQ(hist, 0.1);
    EXPECT_DOUBLE_EQ(wb.force(0.05, hist).force, 0.0); // below the permanent overlap
    EXPECT_DOUBLE_EQ(wb.force(0.12, hist).force, 0.24); // beyond the old maximum: K1 line again
    EXPECT_DOUBLE_EQ(hist, 0.12);
    // Lost + recoverable = loading work.
    double h2 = 0;
    const double lost = wb.force(0.1, h2).dissipated;
    EXPECT_NEAR(lost + wb.recoverable(0.1, h2), 0.5 * k1 * 0.01, 1e-15);
}

TEST(SoftdemBinary, RestitutionAndDurationAtAllSpeeds) {
    // 200 steps per contact: velocity Verlet's error on the restitution is O((pi/200)^2) ~ 2e-4.
    for (double e : {0.3, 0.49, 0.85, 0.97, 1.0})
        for (double v : {0.01, 0.1, 1.0, 10.0}) {
            const auto c = collide(e, 0.0, v, 0.0, 200);
            EXPECT_NEAR(c.restitution, e, 1e-3) << "e " << e << " v " << v;
            // Duration counted in whole steps: resolution 1/200 = 0.5 %; 1 % tolerance.
            EXPECT_NEAR(c.duration, 1.0, 0.01) << "e " << e << " v " << v;
        }
}

TEST(SoftdemBinary, ObliqueStickingAndSliding) {
    // Large mu, k_t/K1 = 2/7: beta0 = -cos((pi/2)(1 + e)) (docs/theory.md 5.3); the end of contact
    // (F_n -> 0) forces some sliding, so we allow 0.03.
    for (double e : {0.49, 0.85}) {
        const auto c = collide(e, 10.0, 1.0, 0.5, 400);
        EXPECT_NEAR(c.beta, -std::cos(0.5 * std::numbers::pi * (1 + e)), 0.03) << "e " << e;
        for (int d = 0; d < 3; ++d) EXPECT_NEAR(c.l1[d], c.l0[d], 1e-12);
    }
    // Small mu: the contact slides; the tangential impulse is capped at mu times the normal one,
    // so beta stays far below the sticking value and angular momentum is still conserved.
    const auto s = collide(0.85, 0.05, 1.0, 0.8, 400, {0, 0, 3.0});
    EXPECT_LT(s.beta, 0.0);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(s.l1[d], s.l0[d], 1e-12);
}

TEST(SoftdemNeighborList, MatchesBruteForce) {
    // Many cells per side, exactly 3 (each neighbour cell reached once through the periodic
    // boundary), and fewer than 3 (all pairs with the minimum image); then a rebuild with
    // another cutoff on the same object.
    struct Case {
        long n;
        double cutoff;
    };
    for (const Case c : {Case{500, 1.3}, Case{60, 1.3}, Case{60, 2.0}}) {
        const auto sc = test::gas(c.n, 0.3, 0.9);
        const auto st = make_initial_state(sc);
        softdem::NeighborList<int> list(st.box_side, c.cutoff, st.size());
        for (const double cutoff : {c.cutoff, 1.05}) {
            list.build(st.position, cutoff);
            std::vector<std::pair<int, int>> pairs;
            for (std::size_t i = 0; i < st.size(); ++i)
                for (int k = list.start()[i]; k < list.start()[i + 1]; ++k) {
                    pairs.emplace_back(static_cast<int>(i), list.partner(k));
                    ASSERT_EQ(list.owners()[k], static_cast<int>(i));
                }
            EXPECT_EQ(pairs, softdem::all_pairs_within(st.position, st.box_side, cutoff))
                << "N " << c.n << " cutoff " << cutoff << " side " << st.box_side;
        }
    }
}

TEST(SoftdemNeighborList, SkinDoesNotChangeTheTrajectory) {
    // Contact history must survive list rebuilds and periodic wrapping: two skins rebuild at
    // different steps, yet the force sums visit pairs in the same order, so the results agree
    // bit for bit.
    const auto sc = test::gas(300, 0.3, 0.7, 0.3);
    const auto init = make_initial_state(sc);
    softdem::Options a, b;
    a.skin = 0.05;
    b.skin = 0.6;
    auto sa = softdem::make_simulation(sc, init, a), sb = softdem::make_simulation(sc, init, b);
    sa->advance_steps(20000);
    sb->advance_steps(20000);
    EXPECT_GT(sa->stats().rebuilds, 5 * sb->stats().rebuilds);
    EXPECT_GT(sa->stats().contacts, 300u);
    const auto x = sa->state(), y = sb->state();
    for (std::size_t i = 0; i < x.size(); ++i)
        for (int d = 0; d < 3; ++d) {
            ASSERT_EQ(x.position[i][d], y.position[i][d]);
            ASSERT_EQ(x.angular_velocity[i][d], y.angular_velocity[i][d]);
        }
}

TEST(SoftdemNeighborList, AdaptiveSkinKeepsTheTrajectoryAndShrinksAsTheGasCools) {
    // The adaptive skin (the default) changes at every rebuild; the trajectory must still equal
    // that of a fixed skin bit for bit, and the skin must shrink as the gas slows down (the
    // cost model trades list pairs against rebuilds, which get rarer as speeds fall).
    const auto sc = test::gas(300, 0.3, 0.7, 0.3);
    const auto init = make_initial_state(sc);
    softdem::Options fixed;
    fixed.skin = 0.3;
    auto sa = softdem::make_simulation(sc, init), sb = softdem::make_simulation(sc, init, fixed);
    sa->advance_steps(2000);
    const double hot_skin = sa->stats().skin;
    sa->advance_steps(18000);
    sb->advance_steps(20000);
    EXPECT_GT(sa->stats().contacts, 300u);
    EXPECT_LT(sa->stats().skin, 0.7 * hot_skin) << "hot " << hot_skin;
    EXPECT_NE(sa->stats().rebuilds, sb->stats().rebuilds);
    const auto x = sa->state(), y = sb->state();
    for (std::size_t i = 0; i < x.size(); ++i)
        for (int d = 0; d < 3; ++d) {
            ASSERT_EQ(x.position[i][d], y.position[i][d]);
            ASSERT_EQ(x.velocity[i][d], y.velocity[i][d]);
            ASSERT_EQ(x.angular_velocity[i][d], y.angular_velocity[i][d]);
        }
}

TEST(SoftdemThreads, AnyThreadCountGivesTheSameBits) {
    // The threaded force loop only finds the pairs in contact in parallel and evaluates them in
    // list order on one thread; the drift loop's only reduction is a maximum. So 1, 2 and 3
    // threads must agree bit for bit, with and without friction, and with renumbering (N >=
    // 20000). Without OpenMP the threads argument is ignored and the test still holds.
    struct Case {
        long n;
        double mu;
        int steps;
    };
    for (const Case c : {Case{500, 0.3, 4000}, Case{500, 0.0, 4000}, Case{21000, 0.2, 300}}) {
        const auto sc = test::gas(c.n, 0.35, 0.7, c.mu);
        const auto init = make_initial_state(sc);
        std::vector<ParticleState> finals;
        std::vector<softdem::Stats> stats;
        for (const int threads : {1, 2, 3}) {
            softdem::Options o;
            o.threads = threads;
            auto sim = softdem::make_simulation(sc, init, o);
            sim->advance_steps(static_cast<std::uint64_t>(c.steps));
            finals.push_back(sim->state());
            stats.push_back(sim->stats());
        }
        EXPECT_GT(stats[0].contacts, 100u);
        for (std::size_t t = 1; t < finals.size(); ++t) {
            EXPECT_EQ(stats[t].contacts, stats[0].contacts);
            EXPECT_EQ(stats[t].dissipated, stats[0].dissipated);
            EXPECT_EQ(stats[t].virial_total, stats[0].virial_total);
            for (std::size_t i = 0; i < finals[0].size(); ++i)
                for (int d = 0; d < 3; ++d) {
                    ASSERT_EQ(finals[t].position[i][d], finals[0].position[i][d]) << "threads " << t + 1;
                    ASSERT_EQ(finals[t].velocity[i][d], finals[0].velocity[i][d]);
                    if (!finals[0].angular_velocity.empty()) {
                        ASSERT_EQ(finals[t].angular_velocity[i][d], finals[0].angular_velocity[i][d]);
                    }
                }
        }
    }
}

TEST(SoftdemElasticGas, EnergyDriftIsSecondOrder) {
    // e = 1, mu = 0: velocity Verlet conserves E_kin + E_contact up to O(dt^2). Over a short run
    // (0.3 reduced time units, ~100 contacts, before chaos separates the trajectories of
    // different dt) the largest deviation must fall with a least-squares order in [1.7, 2.5]
    // over 20 to 160 steps per contact.
    const auto sc = test::gas(200, 0.2, 1.0);
    const auto init = make_initial_state(sc);
    const double tc = sc.derived.contact_duration / sc.units().time();
    std::vector<double> x, y;
    for (double spc : {20.0, 40.0, 80.0, 160.0}) {
        softdem::Options o;
        o.dt = tc / spc;
        auto sim = softdem::make_simulation(sc, init, o);
        const double e0 = sim->state().translational_energy();
        double worst = 0;
        const auto steps = static_cast<std::uint64_t>(0.3 / o.dt);
        for (std::uint64_t k = 0; k < steps; ++k) {
            sim->advance_steps(1);
            worst = std::max(worst, std::abs(sim->state().translational_energy() + sim->stats().contact_energy - e0) / e0);
        }
        EXPECT_GT(sim->stats().contacts, 50u);
        x.push_back(std::log(o.dt));
        y.push_back(std::log(worst));
    }
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        mx += x[k] / x.size();
        my += y[k] / y.size();
    }
    double sxy = 0, sxx = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        sxy += (x[k] - mx) * (y[k] - my);
        sxx += (x[k] - mx) * (x[k] - mx);
    }
    const double order = sxy / sxx;
    EXPECT_GT(order, 1.7);
    EXPECT_LT(order, 2.5);
}

TEST(SoftdemStability, TooLargeTimeStepIsRefused) {
    // dt = 1e-4 s is 32 contact durations: past velocity Verlet's stability limit 2 sqrt(m*/K2).
    try {
        softdem::validate(test::scene("[particles]\ncount = 500\n[box]\nsolid_fraction = 0.3\n[softdem]\ndt = 1e-4\n"));
        FAIL() << "dt = 1e-4 s accepted";
    } catch (const ConfigError& err) {
        const std::string msg = err.what();
        EXPECT_NE(msg.find("softdem.dt"), std::string::npos) << msg;
        EXPECT_NE(msg.find("stability limit"), std::string::npos) << msg;
    }
    // A step that would jump a fast sphere past the overlap guard, and springs too soft for a
    // typical impact, are refused too.
    EXPECT_THROW(softdem::validate(test::scene("[softdem]\ndt = 1e-5\nloading_stiffness = 1e3\n")), ConfigError);
    EXPECT_THROW(softdem::validate(test::scene("[softdem]\nloading_stiffness = 1e-6\ndt = 1e-7\n")), ConfigError);
}

TEST(SoftdemStability, TooLargeTimeStepStops) {
    // The run-time guard behind the validation: the step is forced past the limit (Options.dt).
    const auto sc = test::scene("[particles]\ncount = 500\n[box]\nsolid_fraction = 0.3\n");
    softdem::Options o;
    o.dt = 1e-4 / sc.units().time();
    auto sim = softdem::make_simulation(sc, make_initial_state(sc), o);
    try {
        sim->advance_steps(100000);
        FAIL() << "no instability detected";
    } catch (const PhysicsError& err) {
        const std::string msg = err.what();
        EXPECT_NE(msg.find("overlap"), std::string::npos) << msg;
        EXPECT_NE(msg.find("t_c"), std::string::npos) << msg;
    }
}

TEST(SoftdemStability, TinyBoxIsRefused) {
    EXPECT_THROW(softdem::validate(test::scene("[particles]\ncount = 2\n[box]\nsolid_fraction = 0.5\n")), ConfigError);
}

// ------------------------------------------------------------------ softdem::impact (the engine)
//
// Head-on Walton-Braun collision under velocity Verlet (docs/theory.md 5.5). The force is
// continuous but its slope jumps where the contact begins (0 -> K1), at the turning point
// (K1 -> K2, detected at the sampled maximum overlap) and where it ends (K2 -> 0). Away from
// those the scheme is exact up to its shadow energy, which returns the same speed at zero force.
// Each jump within a step misplaces at most K dt^2 v / 8 of impulse (trapezoid against the exact
// integral of a ramp starting a fraction phi into the step: phi (1 - phi) / 2 <= 1/8):
//   entry      (w1 dt)^2 / 8
//   exit       e (w2 dt)^2 / 8 = (w1 dt)^2 / (8 e)
//   turning    the sampled maximum is short by <= delta_max (w1 dt)^2 / 8, which raises the
//              permanent overlap and returns (1 - e^2)/e^2 of that fraction: (w1 dt)^2 (1 - e^2) / (8 e^2)
// so |e_dt - e| <= B = (w1 dt)^2 / 8 (1 + 1/e + (1 - e^2)/e^2), w1 = sqrt(K1/m*).
TEST(SoftdemImpact, HeadOnRestitutionWithinTheVerletBound) {
    for (double e : {0.3, 0.49, 0.85, 0.97, 1.0}) {
        const Scene sc = two_body_scene(e, 0.0);
        const double tc = sc.derived.contact_duration / sc.units().time();
        const double w1dt_per_step = 0.5 * std::numbers::pi * (1 + e); // w1 t_c
        for (double steps : {5.0, 10.0, 20.0, 50.0, 100.0, 200.0}) {
            const double w1dt = w1dt_per_step / steps;
            const double bound = w1dt * w1dt / 8 * (1 + 1 / e + (1 - e * e) / (e * e));
            double worst = 0;
            for (int k = 0; k < 16; ++k)
                worst = std::max(worst, std::abs(softdem::impact(sc, 0.0, (k + 0.5) / 16, tc / steps).restitution - e));
            EXPECT_LE(worst, bound) << "e " << e << " steps per contact " << steps;
            // ... and it is not loose by orders of magnitude: the bound is a bound on this error.
            if (steps <= 20) {
                EXPECT_GT(worst, 0.01 * bound) << "e " << e << " steps per contact " << steps;
            }
        }
    }
}

TEST(SoftdemImpact, FineStepsReproduceTheModelObliqueAndRough) {
    // At 1000 steps per contact e and beta are within 1e-4 of the model's (20000 steps) at any
    // angle and phase: sticking (15 deg), stick-slip (30) and gross sliding (60, 80). A tangential
    // spring started with a full step of stretch converged at first order and missed this by 2x.
    const Scene sc = two_body_scene(0.85, 0.1);
    const double tc = sc.derived.contact_duration / sc.units().time();
    for (double deg : {0.0, 15.0, 30.0, 60.0, 80.0}) {
        const double a = deg * std::numbers::pi / 180;
        const auto model = softdem::impact_model(sc, a);
        for (double phase : {0.1, 0.5, 0.9}) {
            const auto o = softdem::impact(sc, a, phase, tc / 1000);
            EXPECT_NEAR(o.restitution, model.restitution, 1e-4) << deg << " deg, phase " << phase;
            EXPECT_NEAR(o.beta, model.beta, 1e-4) << deg << " deg, phase " << phase;
        }
        if (deg == 0.0) {
            EXPECT_NEAR(model.restitution, 0.85, 1e-7);
        }
        // Gross sliding: Walton's beta = -1 + mu (1 + e)(7/2) cot(angle), e the model's own
        // restitution at that angle. The soft contact's line of centres turns during the contact
        // by the tangential travel over a diameter, theta_c = v_t t_c (reduced, impact speed 2),
        // mixing normal and tangential velocity by that angle: |beta - Walton's| <= theta_c.
        if (deg >= 60.0) {
            const double walton = -1.0 + 0.1 * (1 + model.restitution) * 3.5 / std::tan(a);
            const double theta_c = 2.0 * std::sin(a) * tc;
            EXPECT_NEAR(model.beta, walton, theta_c) << deg << " deg";
            EXPECT_NEAR(softdem::sliding_beta(sc, a), -1.0 + 0.1 * 1.85 * 3.5 / std::tan(a), 1e-12);
        }
    }
}

// Velocity Verlet is second order, and so is every collision outcome, once the error is averaged
// over where the contact's start and end fall within a step. At a fixed dt the end's phase is
// tied to the start's by the contact duration (head on at a whole number of steps per contact
// the two coincide and their errors partly cancel), so the error at one dt oscillates about its
// dt^2 trend; pooling the RMS over the phase of first contact and over grid offsets of up to two
// steps per contact (n + 2 (j + 1/2)/J) removes that (docs/theory.md 5.5). From 200 to 3200 steps
// per contact a second-order error falls by 16^2 = 256; the test asks for at least 16^1.75 = 128
// (order >= 1.75). Each first-order defect found so far fails it: the tangential slip taken in
// the end-of-step plane (beta at 15 deg: ratio 33, order 1.26) and cutting a 3-D sliding spring
// back along itself (the spinning test below at 30 deg: ratio 34, order 1.27).
namespace {
template <class Error>
double pooled_error(double steps, Error error) {
    double sum = 0;
    const int phases = 8, offsets = 4;
    for (int j = 0; j < offsets; ++j)
        for (int k = 0; k < phases; ++k) {
            const double d = error(steps + 2.0 * (j + 0.5) / offsets, (k + 0.5) / phases);
            sum += d * d;
        }
    return std::sqrt(sum / (phases * offsets));
}
} // namespace

TEST(SoftdemImpact, ObliqueAndRoughCollisionsConvergeAtSecondOrder) {
    struct Case {
        double mu, deg;
        bool beta;
    };
    for (const Case c : {Case{0.0, 45.0, false}, Case{0.1, 15.0, true}, Case{0.1, 45.0, true}, Case{0.1, 30.0, false}}) {
        const Scene sc = two_body_scene(0.85, c.mu);
        const double tc = sc.derived.contact_duration / sc.units().time();
        const double a = c.deg * std::numbers::pi / 180;
        const auto model = softdem::impact_model(sc, a);
        auto error = [&](double steps, double phase) {
            const auto o = softdem::impact(sc, a, phase, tc / steps);
            return c.beta ? o.beta - model.beta : o.restitution - model.restitution;
        };
        const double coarse = pooled_error(200, error), fine = pooled_error(3200, error);
        std::printf("mu %g, %g deg, %s: t_c/200 -> t_c/3200 error ratio %.1f (order %.2f)\n", c.mu, c.deg,
                    c.beta ? "beta" : "e", coarse / fine, std::log(coarse / fine) / std::log(16.0));
        EXPECT_GT(coarse / fine, 128.0) << "mu " << c.mu << ", " << c.deg << " deg, " << (c.beta ? "beta" : "e")
                                        << ": pooled RMS error " << coarse << " at t_c/200, " << fine << " at t_c/3200";
    }
}

TEST(SoftdemImpact, SpinningSlidingContactConvergesAtSecondOrder) {
    // Sphere 0 spins about its flight direction and the vertical, impact at 30 deg: the contact
    // point slips out of the plane of the collision, so the sliding spring turns within the tangent plane (planar
    // collisions never exercise that). Error: |dv|^2 + |dw|^2 of sphere 0 after the collision
    // against 20000 steps per contact.
    const Scene sc = two_body_scene(0.85, 0.1);
    const double tc = sc.derived.contact_duration / sc.units().time();
    const double b = std::sin(30.0 * std::numbers::pi / 180);
    auto outcome = [&](double steps, double phase) {
        softdem::Options o;
        o.dt = tc / steps;
        o.max_overlap = 0.5;
        ParticleState s = two_spheres(sc.derived.box_side / sc.particles.diameter, 2.0, b, Vec3{4, 0, 4});
        // Centres 1.1 apart along x, closing at speed 2: they touch after `meet`. Moving each back
        // by `shift` (each flies at speed 1) delays that to a whole number of steps plus `phase`.
        const double meet = (1.1 - std::sqrt(1 - b * b)) / 2.0;
        const double shift = (std::ceil(meet / o.dt) + phase) * o.dt - meet;
        s.position[0].x -= shift;
        s.position[1].x += shift;
        auto sim = softdem::make_simulation(sc, std::move(s), o);
        bool touched = false;
        ParticleState st;
        for (int k = 0; k < 1000000; ++k) {
            sim->advance_steps(1);
            st = sim->state();
            const double overlap = 1.0 - norm(st.position[1] - st.position[0]);
            if (overlap > 0) {
                touched = true;
            } else if (touched) {
                break;
            }
        }
        return std::pair{st.velocity[0], st.angular_velocity[0]};
    };
    const auto [v_ref, w_ref] = outcome(20000, 0.5);
    auto error = [&](double steps, double phase) {
        const auto [v, w] = outcome(steps, phase);
        return std::sqrt(norm2(v - v_ref) + norm2(w - w_ref));
    };
    const double coarse = pooled_error(200, error), fine = pooled_error(3200, error);
    std::printf("spinning, sliding: t_c/200 -> t_c/3200 error ratio %.1f (order %.2f)\n", coarse / fine,
                std::log(coarse / fine) / std::log(16.0));
    EXPECT_GT(coarse / fine, 128.0) << "pooled RMS error " << coarse << " at t_c/200, " << fine << " at t_c/3200";
    // The outcome is really three-dimensional: the spin turned the slip out of the plane.
    EXPECT_GT(std::abs(v_ref.z), 1e-3);
}

TEST(SoftdemImpact, BadAnglesAndPhasesAreRefused) {
    const Scene sc = two_body_scene(0.85, 0.1);
    EXPECT_THROW(softdem::impact(sc, -0.1, 0.5), ConfigError);
    EXPECT_THROW(softdem::impact(sc, 0.5 * std::numbers::pi, 0.5), ConfigError);
    EXPECT_THROW(softdem::impact(sc, 0.1, 1.0), ConfigError);
    EXPECT_THROW(softdem::impact_table(sc, {95.0}, 4), ConfigError);
    EXPECT_THROW(softdem::impact_table(sc, {10.0}, 0), ConfigError);
}

// ---- viscoelastic Hertz contact (docs/theory.md 9) ----

TEST(SoftdemViscoelastic, BinaryRestitutionOverFourDecadesOfSpeedAndElasticLimit) {
    // One material (A = 2e-7 s, glass-like modulus) at impact speeds 2 velocity_std from 2e-3 to
    // 20 m/s (e from 0.93 to 0.6): the realised e against the model's e(q)
    // (analysis::ViscoelasticRestitution). e converges at second order (hertz_viscoelastic.hpp):
    // halving the step from 2 dt to dt and to dt/2 cuts the RMS error by more than 3 (4 at second
    // order, 2 at first; measured 3.3-3.9), and at the default dt = t_c/50 it is below the 1e-3
    // that the toolkit calls resolved (measured 1.6e-4 to 5e-4).
    double last = 0.0;
    for (double v : {10.0, 1.0, 0.1, 0.01, 1e-3}) {
        const auto sc = test::scene(fmt::format("[contact]\nfriction = 0\nmodel = \"viscoelastic\"\n[viscoelastic]\n"
                                                "dissipation_time = 2e-7\n[initial]\nvelocity_std = {}\n", v));
        const double exact = sc.restitution_at(2.0 * v);
        const double dt = sc.derived.time_step / sc.units().time();
        // RMS error over 16 phases of first contact (a single phase mixes in where the contact
        // ends on the step grid, which changes with dt).
        auto rms = [&](double step) {
            double sum = 0;
            for (int k = 0; k < 16; ++k) {
                const double err = softdem::impact(sc, 0.0, (k + 0.5) / 16, step).restitution - exact;
                sum += err * err;
            }
            return std::sqrt(sum / 16);
        };
        const double r0 = rms(2 * dt), r1 = rms(dt), r2 = rms(0.5 * dt);
        std::printf("v %g: rms error %.3g %.3g %.3g (2dt, dt, dt/2), e = %.6f\n", 2 * v, r0, r1, r2, exact);
        EXPECT_GT(r0 / r1, 3.0) << "v " << 2 * v;
        EXPECT_GT(r1 / r2, 3.0) << "v " << 2 * v;
        EXPECT_LT(r1, 1e-3) << "v " << 2 * v;
        // Slower impacts are more elastic: e -> 1 as v -> 0, as 1 - c1 q.
        EXPECT_GT(exact, last);
        last = exact;
    }
    const auto slow = test::scene("[contact]\nfriction = 0\nmodel = \"viscoelastic\"\n[viscoelastic]\n"
                                  "dissipation_time = 2e-7\n[initial]\nvelocity_std = 1e-3\n");
    const double q = slow.derived.viscoelastic_beta * std::pow(2e-3, 0.2);
    EXPECT_NEAR(1.0 - last, analysis::ViscoelasticRestitution::kC1 * q, 2.0 * q * q);
    EXPECT_LT(1.0 - last, 0.1);
}

TEST(SoftdemViscoelastic, RefusesOverSoftMaterialsAndAcceptsFriction) {
    auto check = [](const std::string& toml, const std::string& fragment) {
        try {
            softdem::validate(test::scene(toml));
            ADD_FAILURE() << "accepted: " << toml;
        } catch (const ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    // Rough viscoelastic spheres have the Mindlin-type tangential spring (docs/theory.md 9.4).
    EXPECT_NO_THROW(softdem::validate(test::scene("[contact]\nfriction = 0.1\nmodel = \"viscoelastic\"\n")));
    check("[contact]\nfriction = 0\nmodel = \"viscoelastic\"\n[viscoelastic]\nyoung_modulus = 1e3\n",
          "viscoelastic.young_modulus");
}

// ---- the Mindlin-type tangential spring of viscoelastic contacts (docs/theory.md 9.4) ----

TEST(SoftdemMindlin, StiffnessFollowsTheContactAndNeverCreatesEnergy) {
    // Fixed slip (g_t = 0): loading keeps the force while the stiffness grows, unloading scales it
    // down with the stiffness; both lower the spring's energy, and what they remove is booked.
    softdem::Mindlin m{2.0, 1e9};
    softdem::Mindlin::History h;
    const Vec3 n{0, 0, 1}, none{};
    // A new contact, one step of slip 1e-3 while k_t grows from 0 to k1 as sqrt(t): F = -(2/3) k1 1e-3
    // (the step's mean stiffness).
    auto r = m.force(h, n, Vec3{1e-3, 0, 0}, 1.0, 0.01, 1.0);
    const double k1 = 2.0 * 0.1;
    EXPECT_DOUBLE_EQ(h.kt, k1);
    EXPECT_NEAR(r.force.x, -2.0 / 3.0 * k1 * 1e-3, 1e-18);
    EXPECT_NEAR(r.dissipated, 0.5 * k1 * (2.0 / 3.0) * 1e-3 * 1e-3 - m.energy(h), 1e-20); // work - stored
    const double e1 = m.energy(h);
    r = m.force(h, n, none, 1.0, 0.04, 1.0); // k doubles
    EXPECT_NEAR(r.force.x, -2.0 / 3.0 * k1 * 1e-3, 1e-18) << "loading keeps the force";
    EXPECT_NEAR(r.dissipated, e1 - m.energy(h), 1e-20);
    EXPECT_NEAR(m.energy(h), 0.5 * e1, 1e-20);
    const double e2 = m.energy(h);
    r = m.force(h, n, none, 1.0, 0.01, 1.0); // k halves
    EXPECT_NEAR(r.force.x, -1.0 / 3.0 * k1 * 1e-3, 1e-18) << "unloading scales the force with the stiffness";
    EXPECT_NEAR(r.dissipated, e2 - m.energy(h), 1e-20);
    EXPECT_GT(r.dissipated, 0.0);
    // The Coulomb cap: a large slip is held at mu F_n.
    softdem::Mindlin capped{2.0, 0.1};
    softdem::Mindlin::History hc;
    r = capped.force(hc, n, Vec3{1.0, 0, 0}, 0.5, 0.01, 1.0);
    EXPECT_NEAR(norm(r.force), 0.05, 1e-15);
    EXPECT_GT(r.dissipated, 0.0);
}

namespace {
Scene mindlin_scene(double mu, double velocity_std = 1.0, double e = 0.85) {
    return test::scene(fmt::format("[particles]\ncount = 2\n[box]\nsolid_fraction = 1e-4\n[contact]\nrestitution = {}\n"
                                   "friction = {}\nmodel = \"viscoelastic\"\n[initial]\nvelocity_std = {}\n",
                                   e, mu, velocity_std));
}
} // namespace

TEST(SoftdemMindlin, StickingImpactMatchesAnIndependentIntegrationOfTheModel) {
    // mu = 10 (the contact slides only where F_n -> 0 at its end): the engine at 20000 steps per contact
    // against this test's own RK4 of the model's equations for the pair in reduced units
    // (sigma = m = v0 = 1; m_eff = 1/2; I = 1/10, so the contact point's tangential velocity g_t
    // changes at 7 F_t):
    //   xi' = u, u' = -2 F_n, F_n = max(0, rho xi^{3/2} + (3/2) A rho xi^{1/2} u),
    //   loading (u > 0): F_t' = -k_t g_t;  unloading: F_t = -k_t s, s' = g_t;  g_t' = 7 F_t,
    //   k_t = kappa (3/2) rho xi^{1/2}, kappa = 2 (1 - nu)/(2 - nu); |F_t| <= mu F_n (clamped
    //   after each step; F_t = 0 once F_n = 0),
    // with rho and A from Young's modulus, the Poisson ratio and the dissipation time as
    // docs/theory.md 9.1 defines them (not the engine's conversion). The reference ignores the
    // turn of the line of centres during the contact (relative size theta_c = v_t t_c, reduced):
    // a slow gas (velocity_std 1 mm/s) makes it 1e-5, so the engines must agree to 2e-4 (the
    // reference's own error at 2e5 RK4 steps per contact is below 1e-6).
    const double mu = 10.0;
    const Scene sc = mindlin_scene(mu, 1e-3);
    const double sigma = sc.particles.diameter, mass = sc.particles.mass, v0 = sc.initial.velocity_std;
    const double nu = sc.viscoelastic.poisson_ratio;
    const double rho_si = 2.0 * sc.viscoelastic.young_modulus * std::sqrt(0.25 * sigma) / (3.0 * (1.0 - nu * nu));
    const double rho = rho_si * std::pow(sigma, 2.5) / (mass * v0 * v0);
    const double a_red = sc.derived.dissipation_time * v0 / sigma;
    const double c = 2.0 * (1.0 - nu) / (2.0 - nu) * 1.5 * rho;
    const double tc = sc.derived.contact_duration / sc.units().time();
    for (double deg : {10.0, 30.0}) {
        const double ang = deg * std::numbers::pi / 180;
        const double theta_c = 2.0 * std::sin(ang) * tc;
        ASSERT_LT(theta_c, 2e-5);
        // Reference: y = (xi, u, g_t, F_t or s).
        const double u0 = 2.0 * std::cos(ang), g0 = 2.0 * std::sin(ang);
        double xi = 0, u = u0, g = g0, w = 0; // w: F_t while loading, s after
        bool loading = true, pressing = true;
        const double h = 1.5 * tc / 2e5;
        auto fn = [&](double x, double uu) { return x > 0 ? std::max(0.0, rho * x * std::sqrt(x) + 1.5 * a_red * rho * std::sqrt(x) * uu) : 0.0; };
        auto rhs = [&](const std::array<double, 4>& y) {
            const double x = std::max(y[0], 0.0), kt = c * std::sqrt(x), f = fn(x, y[1]);
            const double ft = !pressing ? 0.0 : loading ? y[3] : -kt * y[3];
            return std::array<double, 4>{y[1], -2.0 * f, 7.0 * ft, loading ? -kt * y[2] : y[2]};
        };
        for (int k = 0; k < 10000000 && (xi > 0 || k == 0); ++k) {
            std::array<double, 4> y{xi, u, g, w}, k1 = rhs(y), y2, y3, y4;
            for (int i = 0; i < 4; ++i) y2[i] = y[i] + 0.5 * h * k1[i];
            const auto k2 = rhs(y2);
            for (int i = 0; i < 4; ++i) y3[i] = y[i] + 0.5 * h * k2[i];
            const auto k3 = rhs(y3);
            for (int i = 0; i < 4; ++i) y4[i] = y[i] + h * k3[i];
            const auto k4 = rhs(y4);
            for (int i = 0; i < 4; ++i) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
            xi = y[0], u = y[1], g = y[2], w = y[3];
            const double cap = mu * fn(std::max(xi, 0.0), u), kt = c * std::sqrt(std::max(xi, 0.0));
            if (loading) w = std::clamp(w, -cap, cap);
            else if (kt * std::abs(w) > cap) w = std::copysign(cap / kt, w);
            if (loading && u < 0) { // the turn: from the force to the spring, s = -F_t/k_t
                loading = false;
                w = -w / (c * std::sqrt(xi));
            }
            if (pressing && !loading && fn(xi, u) <= 0) pressing = false;
        }
        const double e_ref = -u / u0, beta_ref = -g / g0;
        const auto model = softdem::impact_model(sc, ang);
        std::printf("%g deg: e %.7f (reference %.7f), beta %.7f (reference %.7f)\n", deg, model.restitution, e_ref,
                    model.beta, beta_ref);
        EXPECT_NEAR(model.restitution, e_ref, 2e-4) << deg << " deg";
        EXPECT_NEAR(model.beta, beta_ref, 2e-4) << deg << " deg";
        EXPECT_NEAR(e_ref, sc.restitution_at(u0 * v0), 1e-4) << "the reference's normal part is the model's e(v)";
        // A sticking Hertz-Mindlin contact reverses the tangential velocity (beta > -1, < 0 here).
        EXPECT_GT(beta_ref, -1.0);
    }
}

TEST(SoftdemMindlin, GrossSlidingReachesWaltonsValue) {
    // mu = 0.1 at grazing angles: the contact slides throughout, so the tangential impulse is
    // mu times the normal one and beta = -1 + mu (1 + e)(7/2) cot(angle), e the realised normal
    // restitution; the turn of the line of centres (theta_c) bounds the difference, as for
    // Cundall-Strack (FineStepsReproduceTheModelObliqueAndRough).
    const Scene sc = mindlin_scene(0.1);
    const double tc = sc.derived.contact_duration / sc.units().time();
    for (double deg : {60.0, 80.0}) {
        const double a = deg * std::numbers::pi / 180;
        const auto model = softdem::impact_model(sc, a);
        const double walton = -1.0 + 0.1 * (1 + model.restitution) * 3.5 / std::tan(a);
        EXPECT_NEAR(model.beta, walton, 2.0 * std::sin(a) * tc) << deg << " deg";
        EXPECT_NEAR(softdem::sliding_beta(sc, a), -1.0 + 0.1 * (1 + sc.restitution_at(2 * std::cos(a) * sc.initial.velocity_std)) * 3.5 / std::tan(a),
                    1e-12);
    }
}

TEST(SoftdemMindlin, RoughViscoelasticCollisionsConvergeAtSecondOrder) {
    // The pooled RMS error of beta from t_c/200 to t_c/3200, as for Cundall-Strack above:
    // stick-slip (mu = 0.1 at 15 deg) and sticking (mu = 10 at 30 deg). The spheres are nearly
    // elastic (e = 0.995 at the mean impact speed): the damping term's xi^{1/2} start makes the
    // normal impulse's error fall only as dt^{3/2} (pooled ratio 82 for e = 0.85 head on,
    // docs/theory.md 9.2), and through the Coulomb cap beta would inherit it; with little damping
    // the tangential spring's own order shows. (Its trapezoid stiffness at a new contact, k/2
    // against the exact (2/3) k, left beta at order 1.38 at 15 deg and fails this.) Gross sliding
    // (45 deg) has F_t = mu F_n, so its error is the normal impulse's: 2.4e-7 at t_c/200 (18x
    // below Walton-Braun with Cundall-Strack), below the size where an order can be read off.
    for (const double deg : {15.0, 30.0, 45.0}) {
        const Scene sc = mindlin_scene(deg == 30.0 ? 10.0 : 0.1, 1.0, 0.995);
        const double tc = sc.derived.contact_duration / sc.units().time();
        const double a = deg * std::numbers::pi / 180;
        const auto model = softdem::impact_model(sc, a);
        auto error = [&](double steps, double phase) { return softdem::impact(sc, a, phase, tc / steps).beta - model.beta; };
        const double coarse = pooled_error(200, error), fine = pooled_error(3200, error);
        std::printf("mindlin %g deg, beta: pooled error %.3g at t_c/200, %.3g at t_c/3200 (ratio %.1f, order %.2f)\n",
                    deg, coarse, fine, coarse / fine, std::log(coarse / fine) / std::log(16.0));
        if (deg == 45.0) EXPECT_LT(coarse, 1e-6);
        else EXPECT_GT(coarse / fine, 128.0) << deg << " deg: pooled RMS error " << coarse << " at t_c/200, " << fine
                                             << " at t_c/3200";
    }
}

// The progress of a collision-count run (issue 33: softdem's ETA was 3-6x off, the collision rate
// falling as the gas cools while the steps cost the same): for Haff's count c(t) = A ln(1 + t/tau)
// the estimate from (t, c, dc/dt) is exact, t/t_stop; a constant rate gives c/c_stop.
TEST(SoftdemProgress, CollisionStopFractionFollowsHaffsCount) {
    const double a = 100.0, tau = 2.0, t = 3.0, t_stop = 10.0;
    const double c = a * std::log1p(t / tau), r = a / (tau + t), c_stop = a * std::log1p(t_stop / tau);
    EXPECT_NEAR(softdem::collision_stop_fraction(t, c, r, c_stop), t / t_stop, 1e-9);
    EXPECT_NEAR(softdem::collision_stop_fraction(3.0, 30.0, 10.0, 120.0), 0.25, 1e-9); // constant rate
    EXPECT_NEAR(softdem::collision_stop_fraction(0.0, 0.0, 0.0, 120.0), 0.0, 1e-12);   // the start
}
