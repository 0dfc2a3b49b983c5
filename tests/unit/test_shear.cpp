// Uniform shear flow (docs/theory.md 12): the Lees-Edwards image arithmetic, both engines across the
// sliding boundary against brute-force references, the energy books (the boundaries' work closes
// them), checkpoints, the observers and the theory's limits.
#include <gtest/gtest.h>

#include <cmath>

#include <fmt/format.h>

#include "analysis/shear_flow.hpp"
#include "analysis/theory.hpp"
#include "edmd/engine.hpp"
#include "initial_conditions.hpp"
#include "lees_edwards.hpp"
#include "reference_edmd.hpp"
#include "rng.hpp"
#include "rules/rough_walton.hpp"
#include "rules/smooth.hpp"
#include "softdem/engine.hpp"
#include "softdem/neighbor_list.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {
// A sheared gas: N spheres at phi, restitution e, friction mu, shear rate `rate` in units of v0/d
// (d = 1 mm, v0 = 1 m/s, so shear.rate = 1000 rate 1/s).
Scene sheared(long n, double phi, double e, double rate, double mu = 0.0, unsigned seed = 3) {
    return test::scene(fmt::format("[particles]\ncount = {}\n[box]\nsolid_fraction = {}\n[contact]\nrestitution = {}\n"
                                   "friction = {}\n[initial]\nseed = {}\n[shear]\nrate = {}\n",
                                   n, phi, e, mu, seed, 1000.0 * rate));
}
// The nearest of the images (kx L + ky o, ky L, kz L) of r_j from r_i, by brute force.
Vec3 nearest_image(const Vec3& ri, const Vec3& rj, double L, double o, int& ky_best) {
    Vec3 best{};
    double d2 = 1e300;
    for (int kx = -2; kx <= 2; ++kx)
        for (int ky = -1; ky <= 1; ++ky)
            for (int kz = -1; kz <= 1; ++kz) {
                const Vec3 d = rj + Vec3{kx * L + ky * o, ky * L, kz * L} - ri;
                if (norm2(d) < d2) d2 = norm2(d), best = d, ky_best = ky;
            }
    return best;
}
} // namespace

TEST(LeesEdwards, MinimumImageIsTheNearestImage) {
    // For every pair closer than L/4 (all that contacts and the neighbour lists need), the
    // sheared minimum image is the nearest of all images, and its period count is that image's.
    const LeesEdwards le{7.3, 0.37};
    Rng rng(11, 0);
    int close = 0, across = 0;
    for (int k = 0; k < 200000; ++k) {
        const Vec3 ri{rng.uniform() * le.side, rng.uniform() * le.side, rng.uniform() * le.side};
        const Vec3 rj{rng.uniform() * le.side, rng.uniform() * le.side, rng.uniform() * le.side};
        const double o = le.offset(rng.uniform() * 100.0);
        ASSERT_TRUE(o >= 0.0 && o < le.side);
        int ky = 0;
        const Vec3 ref = nearest_image(ri, rj, le.side, o, ky);
        if (norm(ref) > 0.25 * le.side) continue;
        ++close;
        Vec3 d = rj - ri;
        const int up = le.minimum_image(d, o);
        ASSERT_EQ(up, ky);
        across += up != 0;
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(d[c], ref[c], 1e-12);
    }
    EXPECT_GT(close, 1000);
    EXPECT_GT(across, 100);
}

TEST(LeesEdwards, WrapKeepsThePeculiarVelocityAndThePlace) {
    // A sphere leaving through y = 0 or L re-enters as the image it is of: the same peculiar
    // velocity v - gamma (y - L/2) x, and its position an image of where it was (theory.md 12.1).
    const LeesEdwards le{6.0, 0.8};
    Rng rng(12, 0);
    for (int k = 0; k < 10000; ++k) {
        const double beyond = 1e-3 + 0.2 * rng.uniform(); // past the face y = L (odd k) or y = 0
        Vec3 r{rng.uniform() * le.side, k % 2 ? le.side + beyond : -beyond, rng.uniform() * le.side};
        Vec3 v{rng.normal(), rng.normal(), rng.normal()};
        const Vec3 r0 = r, v0 = v;
        const double o = le.offset(rng.uniform() * 10.0);
        std::array<int, 3> img{0, 0, 0};
        const int up = le.wrap_y(r, v, o, img);
        ASSERT_NE(up, 0);
        ASSERT_TRUE(r.y >= 0.0 && r.y < le.side && r.x >= 0.0 && r.x < le.side);
        ASSERT_NEAR(v.x - le.flow(r.y), v0.x - le.flow(r0.y), 1e-12);
        ASSERT_EQ(v.y, v0.y);
        ASSERT_EQ(img[1], -up);
        // r = r0 + up (o, L, 0) up to whole periods along x.
        const double dx = r.x - up * o - r0.x;
        ASSERT_NEAR(dx - le.side * std::nearbyint(dx / le.side), 0.0, 1e-12);
        ASSERT_NEAR(r.y - up * le.side, r0.y, 1e-12);
    }
}

namespace {
template <class Rule> void compare_sheared_with_reference(const Scene& sc, Rule rule, int collisions) {
    const ParticleState init = make_initial_state(sc);
    test::ReferenceEdmd<Rule> ref(init, rule);
    ref.set_shear(sc.shear.rate * sc.units().time());
    auto sim = edmd::make_simulation(sc, init);
    std::vector<edmd::CollisionRecord> log;
    sim->record_collisions(&log);
    sim->advance_collisions(static_cast<std::uint64_t>(collisions));
    ASSERT_EQ(log.size(), static_cast<std::size_t>(collisions));
    int across = 0;
    for (int k = 0; k < collisions; ++k) {
        const auto hit = ref.step();
        ASSERT_EQ(std::min(log[k].i, log[k].j), hit.i) << "collision " << k;
        ASSERT_EQ(std::max(log[k].i, log[k].j), hit.j) << "collision " << k;
        ASSERT_NEAR(log[k].time, hit.t, 1e-9 * (1 + hit.t)) << "collision " << k;
        across += hit.image != 0;
    }
    // The run must have tested the sliding boundary: pairs across it, and slides of the offset by
    // more than two diameters (two cell widths at most: slide events).
    EXPECT_GT(across, collisions / 20);
    EXPECT_GT(sc.shear.rate * sc.units().time() * sc.derived.box_side / sc.particles.diameter * log.back().time, 2.0);
}
} // namespace

TEST(ShearEdmd, SmoothCollisionsMatchTheUnwrappedReference) {
    // N = 64 at phi 0.1: L = 6.9 diameters, 6 cells per side; reduced shear rate 0.5, so the image
    // offset slides through several box lengths and spheres cross y = 0, L. 300 collisions (~10 per
    // particle): before chaos amplifies the different round-off of the two to 1e-9.
    compare_sheared_with_reference(sheared(64, 0.1, 0.8, 0.5), edmd::SmoothRule{0.8}, 300);
}

TEST(ShearEdmd, RoughCollisionsMatchTheUnwrappedReference) {
    const Scene sc = sheared(64, 0.1, 0.8, 0.5, 0.3);
    compare_sheared_with_reference(sc, edmd::RoughWaltonRule{0.8, 0.3, sc.contact.tangential_restitution}, 300);
}

TEST(ShearEdmd, DenseCollisionsMatchTheUnwrappedReference) {
    // phi 0.3, N = 108: L = 5.7, 5 cells, a dense gas crossing the boundary often, sheared fast
    // (reduced rate 3) so that the offset slides over cells within the 300 collisions.
    compare_sheared_with_reference(sheared(108, 0.3, 0.7, 3.0), edmd::SmoothRule{0.7}, 300);
}

namespace {
// Lab-frame energy books: E(t) - E(0) = W - D, W the boundaries' work (theory.md 12.2).
template <class Sim> double books(const Sim& sim, double e0, double stored) {
    const ParticleState st = sim.state();
    double e = stored;
    for (const auto& v : st.velocity) e += 0.5 * norm2(v);
    for (const auto& w : st.angular_velocity) e += 0.5 * ParticleState::kInertia * norm2(w);
    return e - e0 - sim.injected_energy() + sim.stats().dissipated;
}
double lab_energy(const ParticleState& st) {
    double e = 0;
    for (const auto& v : st.velocity) e += 0.5 * norm2(v);
    for (const auto& w : st.angular_velocity) e += 0.5 * ParticleState::kInertia * norm2(w);
    return e;
}
} // namespace

TEST(ShearEdmd, BoundaryWorkClosesTheEnergyBooks) {
    // Exact up to rounding: every y-crossing's kinetic-energy change and every cross-boundary
    // collision's frame work is booked; the gas heats well past its initial energy meanwhile.
    for (const double mu : {0.0, 0.2}) {
        const Scene sc = sheared(500, 0.2, 0.8, 1.0, mu);
        const ParticleState init = make_initial_state(sc);
        const double e0 = lab_energy(init);
        auto sim = edmd::make_simulation(sc, init);
        sim->advance_collisions(20000);
        EXPECT_GT(sim->injected_energy(), 0.5 * e0);
        EXPECT_NEAR(books(*sim, e0, 0.0), 0.0, 1e-10 * (e0 + sim->injected_energy())) << "mu " << mu;
    }
}

TEST(ShearSoftdem, BoundaryWorkClosesTheEnergyBooks) {
    // Up to the integration error of the contacts (velocity Verlet, 50 steps per contact: 1e-4 of the
    // energy turned over, as the unsheared books of test_softdem).
    for (const double mu : {0.0, 0.2}) {
        const Scene sc = sheared(300, 0.2, 0.8, 1.0, mu);
        const ParticleState init = make_initial_state(sc);
        const double e0 = lab_energy(init);
        auto sim = softdem::make_simulation(sc, init);
        sim->advance_steps(20000);
        const double turned = e0 + sim->injected_energy() + sim->stats().dissipated;
        EXPECT_GT(sim->injected_energy(), 0.1 * e0);
        EXPECT_NEAR(books(*sim, e0, sim->stats().contact_energy), 0.0, 1e-4 * turned) << "mu " << mu;
    }
}

TEST(ShearEngines, MomentumBooksCountTheWraps) {
    // Collisions and contacts conserve momentum in any frame (the image's included), and a wrap
    // through y = L takes J from v_x (through y = 0 gives it): so P_x + J sum_i n_y,i, n_y the
    // periods crossed upward, stays at its initial value, and P_y, P_z do not change (to rounding).
    for (const double mu : {0.0, 0.2}) {
        const Scene sc = sheared(300, 0.2, 0.8, 1.0, mu);
        const ParticleState init = make_initial_state(sc);
        const double jump = sc.shear.rate * sc.units().time() * init.box_side;
        auto books = [&](const ParticleState& st, long& crossings) {
            Vec3 p{};
            crossings = 0;
            for (std::size_t i = 0; i < st.size(); ++i) {
                p += st.velocity[i];
                crossings += std::abs(st.image[i][1]);
            }
            for (const auto& im : st.image) p.x += jump * im[1];
            return p;
        };
        long c0 = 0, c1 = 0, c2 = 0;
        const Vec3 p0 = books(init, c0);
        auto e = edmd::make_simulation(sc, init);
        e->advance_collisions(20000);
        auto d = softdem::make_simulation(sc, init);
        d->advance_steps(60000);
        const Vec3 pe = books(e->state(), c1), pd = books(d->state(), c2);
        EXPECT_GT(c1, 50); // spheres that have wrapped (net), so the books were tested
        EXPECT_GT(c2, 15);
        const double scale = 1e-11 * (static_cast<double>(init.size()) + jump * static_cast<double>(c1 + c2));
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(pe[k], p0[k], scale) << "edmd mu " << mu << " component " << k;
            EXPECT_NEAR(pd[k], p0[k], scale) << "softdem mu " << mu << " component " << k;
        }
    }
}

TEST(ShearSoftdem, NeighbourListHoldsEveryPairAcrossTheSlidingBoundary) {
    // build_sheared against the brute-force sheared pairs, for offsets over a whole period and
    // boxes of 4 cells up to many.
    for (const long n : {60L, 400L, 3000L}) {
        const Scene sc = sheared(n, 0.2, 0.9, 1.0);
        const ParticleState st = make_initial_state(sc);
        const LeesEdwards le{st.box_side, 1.0};
        softdem::NeighborList<int> list(st.box_side, 1.3, st.size());
        for (int k = 0; k < 23; ++k) {
            const double o = le.offset(k * 0.37);
            list.build_sheared(st.position, 1.3, le, o);
            auto want = softdem::all_pairs_within(st.position, st.box_side, 1.3, &le, o);
            std::vector<std::pair<int, int>> got;
            for (std::size_t i = 0; i < st.size(); ++i)
                for (int e = list.start()[i]; e < list.start()[i + 1]; ++e)
                    got.emplace_back(static_cast<int>(i), list.partner(static_cast<std::size_t>(e)));
            std::sort(want.begin(), want.end());
            std::sort(got.begin(), got.end());
            ASSERT_EQ(got, want) << "n " << n << " offset " << o;
        }
    }
}

TEST(ShearEngines, SphereCrossingTheBoundaryKeepsItsPeculiarVelocity) {
    // Two spheres far apart; sphere 0 flies up through y = L (and sphere 1 down through y = 0) and
    // re-enters at the other face with the same peculiar velocity, in both engines.
    const Scene sc = sheared(2, 2.0 * 3.14159265358979 / 6.0 / 1000.0, 0.9, 0.7); // L = 10
    ParticleState st;
    st.box_side = sc.derived.box_side / sc.particles.diameter;
    const LeesEdwards le{st.box_side, 0.7};
    st.position = {{2.0, 9.0, 2.0}, {7.0, 1.0, 7.0}};
    st.velocity = {{le.flow(9.0) + 0.3, 1.0, 0.2}, {le.flow(1.0) - 0.1, -1.0, -0.4}};
    st.image = {{0, 0, 0}, {0, 0, 0}};
    // Peculiar velocity at the face: v_x - flow(L) before, v_x' - flow(0) after, so v_x' = v_x - J
    // through the top and + J through the bottom; v_y, v_z unchanged.
    auto check = [&](auto& sim, double t) {
        const ParticleState s = sim.state();
        ASSERT_NEAR(s.position[0].y, 9.0 + t - st.box_side, 1e-9);
        ASSERT_NEAR(s.velocity[0].x - le.flow(0.0), st.velocity[0].x - le.flow(st.box_side), 1e-12);
        ASSERT_NEAR(s.velocity[1].x - le.flow(st.box_side), st.velocity[1].x - le.flow(0.0), 1e-12);
        ASSERT_EQ(s.velocity[0].y, st.velocity[0].y);
        ASSERT_EQ(s.velocity[1].z, st.velocity[1].z);
        ASSERT_EQ(s.image[0][1], 1);
        ASSERT_EQ(s.image[1][1], -1);
        // The x position: the unwrapped flight shifted back by the offset at the crossing (t = 1).
        const double x = 2.0 + st.velocity[0].x * t - le.offset(1.0) - le.jump() * (t - 1.0);
        ASSERT_NEAR(std::remainder(s.position[0].x - x, st.box_side), 0.0, 1e-9);
    };
    auto e = edmd::make_simulation(sc, st);
    e->advance_to(1.5);
    check(*e, 1.5);
    auto d = softdem::make_simulation(sc, st);
    d->advance_steps(static_cast<std::uint64_t>(std::llround(1.5 / d->time_step())));
    const double t = d->time();
    const ParticleState s = d->state();
    ASSERT_NEAR(s.velocity[0].x - le.flow(0.0), st.velocity[0].x - le.flow(st.box_side), 1e-12);
    ASSERT_NEAR(s.velocity[1].x - le.flow(st.box_side), st.velocity[1].x - le.flow(0.0), 1e-12);
    ASSERT_NEAR(s.position[0].y, 9.0 + t - st.box_side, 1e-9);
    ASSERT_EQ(s.image[0][1], 1);
}

TEST(ShearEngines, PairAcrossTheBoundaryTouchesWhenTheUnwrappedReferenceSays) {
    // Sphere 0 near the top, sphere 1 near the bottom: 1's image above slides along x at J = rate L
    // and meets 0. The contact time from the unwrapped images, |r1 + (o(t), L, 0) - r0| = 1, against
    // edmd's first collision (to rounding) and softdem's first contact (within one step).
    const Scene sc = sheared(2, 2.0 * 3.14159265358979 / 6.0 / 1000.0, 0.9, 0.3); // L = 10, J = 3
    ParticleState st;
    st.box_side = sc.derived.box_side / sc.particles.diameter;
    const LeesEdwards le{st.box_side, 0.3};
    st.position = {{5.0, 9.6, 5.0}, {3.2, 0.2, 5.3}};
    st.velocity = {{0.1, 0.05, 0.0}, {-0.1, 0.0, 0.0}};
    st.image = {{0, 0, 0}, {0, 0, 0}};
    Vec3 dr = st.position[1] + Vec3{0.0, st.box_side, 0.0} - st.position[0];
    Vec3 dv = st.velocity[1] - st.velocity[0];
    dv.x += le.jump();
    const double t_ref = edmd::contact_time(dr, dv, 1.0);
    ASSERT_TRUE(t_ref > 0.1 && t_ref < 3.0) << t_ref;
    auto e = edmd::make_simulation(sc, st);
    std::vector<edmd::CollisionRecord> log;
    e->record_collisions(&log);
    e->advance_collisions(1);
    ASSERT_EQ(log.size(), 1u);
    EXPECT_NEAR(log[0].time, t_ref, 1e-12);
    auto d = softdem::make_simulation(sc, st);
    while (d->stats().contacts == 0 && d->time() < 2.0 * t_ref) d->advance_steps(1);
    EXPECT_NEAR(d->time(), t_ref, 1.01 * d->time_step());
}

TEST(ShearEngines, CheckpointRestartIsBitIdentical) {
    // Both engines, smooth and rough: a run split by checkpoints (slides, crossings, the stress
    // tally and the boundary work in the middle of them) continues bit for bit.
    for (const double mu : {0.0, 0.2}) {
        const Scene sc = sheared(200, 0.2, 0.8, 1.0, mu);
        const ParticleState init = make_initial_state(sc);
        auto whole = edmd::make_simulation(sc, init);
        whole->advance_to(30.0);
        auto split = test::run_through_checkpoints([&] { return edmd::make_simulation(sc, init); },
                                                   [&](auto& s) { s.advance_to(s.time() + 10.0); }, 3, "edmd");
        test::expect_same_state(whole->state(), split->state());
        EXPECT_EQ(whole->injected_energy(), split->injected_energy());
        auto dwhole = softdem::make_simulation(sc, init);
        dwhole->advance_steps(6000);
        auto dsplit = test::run_through_checkpoints([&] { return softdem::make_simulation(sc, init); },
                                                    [&](auto& s) { s.advance_steps(2000); }, 3, "softdem");
        test::expect_same_state(dwhole->state(), dsplit->state());
        EXPECT_EQ(dwhole->injected_energy(), dsplit->injected_energy());
    }
}

TEST(ShearTheory, EnskogGradReducesToItsLimits) {
    // phi -> 0: the Boltzmann Grad solution (Santos-Garzo-Dufty 2004); e -> 1: a* -> 0 and the
    // viscosity the Enskog one of Garzo-Dufty at e = 1, 1/chi + 3.2 phi + 12.34 phi^2 chi.
    for (const double e : {0.5, 0.7, 0.9, 0.97}) {
        const auto g = analysis::usf_enskog_grad(1e-7, e), b = analysis::usf_grad_dilute(1e-7, e);
        EXPECT_NEAR(g.reduced_rate, b.reduced_rate, 1e-5 * b.reduced_rate) << e;
        EXPECT_NEAR(g.viscosity, b.viscosity, 1e-5) << e;
        EXPECT_NEAR(g.n1, b.n1, 1e-5) << e;
    }
    for (const double phi : {0.05, 0.2, 0.4}) {
        const double chi = theory::chi_cs(phi);
        const double enskog = 1.0 / chi + 3.2 * phi + (2.56 + 768.0 / (25.0 * 3.14159265358979)) * phi * phi * chi;
        EXPECT_NEAR(analysis::enskog_viscosity(phi, 1.0), enskog, 1e-12 * enskog);
        const auto g = analysis::usf_enskog_grad(phi, 1.0 - 1e-9);
        EXPECT_NEAR(g.viscosity, enskog, 1e-6 * enskog) << phi;
        EXPECT_LT(g.reduced_rate, 1e-3);
    }
    // The dilute Grad numbers at e = 0.5: beta = 15/16, zeta* = 5/16; eta* = (beta - zeta*)/beta^2 = 0.7111.
    const auto b = analysis::usf_grad_dilute(0.1, 0.5);
    EXPECT_NEAR(b.viscosity, (15.0 / 16 - 5.0 / 16) / (15.0 / 16 * 15.0 / 16), 1e-12);
    EXPECT_NEAR(b.n1, 3.0 * (5.0 / 16) / (15.0 / 16), 1e-12);
}
