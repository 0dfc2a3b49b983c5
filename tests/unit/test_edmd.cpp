// The edmd engine against its all-pairs twin, and the invariances it promises: sampling and
// rescaling do not change the trajectory.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "edmd/engine.hpp"
#include "initial_conditions.hpp"
#include "io/h5.hpp"
#include "reference_edmd.hpp"
#include "rules/rough_walton.hpp"
#include "rules/smooth.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {

struct Case {
    const char* name;
    long n;
    double phi, e, mu;
};

template <class Rule>
void compare_with_reference(const Scene& sc, Rule rule, int collisions) {
    const ParticleState init = make_initial_state(sc);
    test::ReferenceEdmd<Rule> ref(init, rule);
    edmd::Options opt;
    opt.rescale_threshold = 0;
    auto sim = edmd::make_simulation(sc, init, opt);
    std::vector<edmd::CollisionRecord> log;
    sim->record_collisions(&log);
    sim->advance_collisions(static_cast<std::uint64_t>(collisions));
    ASSERT_EQ(log.size(), static_cast<std::size_t>(collisions));
    for (int k = 0; k < collisions; ++k) {
        const auto hit = ref.step();
        const int a = std::min(log[k].i, log[k].j), b = std::max(log[k].i, log[k].j);
        ASSERT_EQ(a, hit.i) << "collision " << k;
        ASSERT_EQ(b, hit.j) << "collision " << k;
        ASSERT_NEAR(log[k].time, hit.t, 1e-9 * (1 + hit.t)) << "collision " << k;
    }
}

} // namespace

TEST(EdmdVsReference, SmoothCellMode) {
    // N = 80 at phi 0.15: L = 6.1 diameters, 6 cells per side.
    const auto sc = test::gas(80, 0.15, 0.8);
    compare_with_reference(sc, edmd::SmoothRule{0.8}, 400);
}

TEST(EdmdVsReference, SmoothSingleCellMode) {
    // N = 10 at phi 0.3: L = 2.6 diameters < 3, the engine scans 27 images of one cell.
    const auto sc = test::gas(10, 0.3, 0.9);
    compare_with_reference(sc, edmd::SmoothRule{0.9}, 100); // 10 per particle: before chaos amplifies round-off to 1e-9
}

TEST(EdmdVsReference, DiluteWideCells) {
    // phi = 0.05: cells sized for ~0.35 spheres, 1.5-1.9 diameters wide. N = 40: L = 7.5, 4 cells
    // per side; N = 8: L = 4.4, where that sizing gives 2 per side and the grid keeps 3.
    // Long flights amplify round-off fast (here past 1e-9 after ~130 and ~30 collisions).
    compare_with_reference(test::gas(40, 0.05, 0.8), edmd::SmoothRule{0.8}, 100);
    compare_with_reference(test::gas(8, 0.05, 0.8), edmd::SmoothRule{0.8}, 24);
}

TEST(EdmdVsReference, RoughWalton) {
    const auto sc = test::gas(60, 0.2, 0.7, 0.2);
    compare_with_reference(sc, edmd::RoughWaltonRule{0.7, 0.2, 0.33}, 300);
}

TEST(Edmd, NoOverlapAfterManyCollisions) {
    const auto sc = test::gas(500, 0.4, 0.9);
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    sim->advance_collisions(50000);
    // Contacts are at distance 1 up to round-off; nothing may sink deeper.
    EXPECT_GT(minimum_pair_distance(sim->state()), 1.0 - 1e-9);
}

TEST(Edmd, RescalingLeavesTrajectoryUnchanged) {
    // Frequent rescaling (every factor 0.9 of energy) against none: same collision sequence and
    // the same state in physical units, to round-off. 300 collisions keep chaotic growth of
    // round-off below 1e-8.
    for (const bool tc : {false, true}) {
        auto sc = test::gas(100, 0.2, 0.5);
        if (tc) sc = test::scene("[particles]\ncount = 100\n[box]\nsolid_fraction = 0.2\n[contact]\n"
                                 "restitution = 0.5\nfriction = 0\n[edmd]\ntc = 2e-5\n[initial]\nseed = 7\n");
        const auto init = make_initial_state(sc);
        edmd::Options plain, scaled;
        plain.rescale_threshold = 0;
        scaled.rescale_threshold = 0.9;
        auto a = edmd::make_simulation(sc, init, plain), b = edmd::make_simulation(sc, init, scaled);
        std::vector<edmd::CollisionRecord> la, lb;
        a->record_collisions(&la);
        b->record_collisions(&lb);
        a->advance_collisions(300);
        b->advance_collisions(300);
        EXPECT_GT(b->stats().rescalings, 5u);
        for (std::size_t k = 0; k < la.size(); ++k) {
            // The same pair; which partner's event popped first may differ for simultaneous
            // predictions.
            ASSERT_EQ(std::minmax(la[k].i, la[k].j), std::minmax(lb[k].i, lb[k].j))
                << "collision " << k << " tc " << tc;
            ASSERT_NEAR(la[k].time, lb[k].time, 1e-10 * la[k].time);
        }
        const double t = a->time();
        b->advance_to(t);
        a->advance_to(t);
        const auto sa = a->state(), sb = b->state();
        for (std::size_t i = 0; i < sa.size(); ++i)
            for (int d = 0; d < 3; ++d) {
                ASSERT_NEAR(sa.position[i][d], sb.position[i][d], 1e-8);
                ASSERT_NEAR(sa.velocity[i][d], sb.velocity[i][d], 1e-8 * norm(sa.velocity[i]) + 1e-300);
            }
        EXPECT_NEAR(a->stats().dissipated, b->stats().dissipated, 1e-10 * a->stats().dissipated);
    }
}

TEST(Edmd, SamplingLeavesTrajectoryUnchanged) {
    namespace fs = std::filesystem;
    const auto dir = test::temp_path("sampling");
    fs::create_directories(dir);
    std::vector<std::vector<double>> finals;
    for (const char* samples : {"3", "500"}) {
        auto sc = test::scene("[particles]\ncount = 300\n[contact]\nfriction = 0.1\n[run]\nduration = 0.05\n",
                              {std::string("output.energy_samples=") + samples});
        sc.output.file = (dir / (std::string("s") + samples + ".h5")).string();
        H5mdWriter writer(sc.output.file, sc, "edmd");
        ObserverSet obs(sc);
        Sampler sampler(sc, obs, writer);
        Progress progress(true, "events");
        EngineResult result;
        ParticleState st = make_initial_state(sc);
        RunSetup setup{sc, st, obs, sampler, progress, result};
        edmd::run(setup);
        auto f = h5::open_file_readonly(sc.output.file);
        std::vector<std::uint64_t> dims;
        auto pos = h5::read_doubles(f, "/particles/all/position/value", &dims);
        auto vel = h5::read_doubles(f, "/particles/all/velocity/value");
        const std::size_t frame = dims[1] * dims[2];
        std::vector<double> last(pos.end() - frame, pos.end());
        last.insert(last.end(), vel.end() - frame, vel.end());
        finals.push_back(last);
    }
    fs::remove_all(dir);
    ASSERT_EQ(finals[0].size(), finals[1].size());
    for (std::size_t k = 0; k < finals[0].size(); ++k) ASSERT_EQ(finals[0][k], finals[1][k]) << k;
}

TEST(Edmd, CoolsFarBeyondRoundOffOfTheTotalMomentum) {
    // Round-off leaves a total momentum ~1e-16 of the thermal one; without its removal at
    // rescaling, the centre-of-mass motion dominates below E/E0 ~ 1e-32 and collisions stop.
    const auto sc = test::gas(200, 0.1, 0.5);
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    sim->advance_collisions(200 * 500); // 1000 collisions per particle: E/E0 ~ exp(-250)
    const auto st = sim->state();
    EXPECT_LT(st.translational_energy() / 300.0, 1e-60);
    EXPECT_LT(static_cast<double>(sim->stats().events), 20.0 * static_cast<double>(sim->stats().collisions));
}

TEST(Edmd, SimultaneousContactsGoToTheLowerIndex) {
    // Sphere 0 runs along z between two resting spheres placed mirror-symmetrically in y: both
    // contact times are the same double. Sphere 0 sits in the lowest cell, so its event is the
    // first of the three equal-time events popped; its partner must be sphere 1 whichever of
    // the two lies in the cell scanned first (y - 1 before y + 1).
    for (double y1 : {4.5, 3.5}) {
        ParticleState st;
        st.box_side = 8.0;
        st.position = {{4.0, 4.0, 2.0}, {4.0, y1, 3.5}, {4.0, 8.0 - y1, 3.5}};
        st.velocity = {{0.0, 0.0, 1.0}, {}, {}};
        st.image.assign(3, {0, 0, 0});
        const auto sc = test::gas(3, 0.01, 0.9);
        edmd::Options opt;
        opt.rescale_threshold = 0;
        auto sim = edmd::make_simulation(sc, st, opt);
        std::vector<edmd::CollisionRecord> log;
        sim->record_collisions(&log);
        sim->advance_collisions(1);
        ASSERT_EQ(log.size(), 1u);
        EXPECT_EQ(std::min(log[0].i, log[0].j), 0) << "y1 = " << y1;
        EXPECT_EQ(std::max(log[0].i, log[0].j), 1) << "y1 = " << y1;
        EXPECT_DOUBLE_EQ(log[0].time, 1.5 / (1.5 + std::sqrt(0.75))) << "y1 = " << y1;
    }
}

TEST(Edmd, LargeSystemModeKeepsAnElasticGasExact) {
    // From N = 20000 on the engine prefetches the next events' cells and spheres (read through
    // the scans' offset tables) and renumbers the particles in cell order every other window of
    // 10 N collisions; no other test runs that mode, and the ASan/UBSan build runs this one
    // (an out-of-range cell in the prefetch walk would be caught there). 4.5e5 collisions pass
    // the first renumbering (at 4e5). An elastic gas keeps its energy to round-off (the elastic
    // validation test holds 1e-12 over 1e6 collisions) and never overlaps.
    const auto sc = test::gas(20000, 0.2, 1.0);
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    const double e0 = sim->state().translational_energy();
    sim->advance_collisions(450000);
    const auto st = sim->state();
    EXPECT_NEAR(st.translational_energy() / e0, 1.0, 1e-12);
    EXPECT_GT(minimum_pair_distance(st), 1.0 - 1e-9);
    EXPECT_EQ(sim->stats().collisions, 450000u);
}
