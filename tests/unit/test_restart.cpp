// Restart equivalence: save the full state at several points, load it into a fresh engine, and
// continue; the result must equal the continuous run bit for bit, for every rule and model.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "edmd/engine.hpp"
#include "initial_conditions.hpp"
#include "io/checkpoint.hpp"
#include "softdem/engine.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {

std::string tmp_file(const std::string& name) {
    return test::temp_path(name).string();
}

void expect_identical(const ParticleState& a, const ParticleState& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int d = 0; d < 3; ++d) {
            ASSERT_EQ(a.position[i][d], b.position[i][d]) << i;
            ASSERT_EQ(a.velocity[i][d], b.velocity[i][d]) << i;
            if (!a.angular_velocity.empty()) {
                ASSERT_EQ(a.angular_velocity[i][d], b.angular_velocity[i][d]) << i;
            }
            ASSERT_EQ(a.image[i][d], b.image[i][d]) << i;
        }
}

} // namespace

class EdmdRestart : public ::testing::TestWithParam<const char*> {};

TEST_P(EdmdRestart, SplitRunsEqualContinuous) {
    const auto sc = test::scene(GetParam());
    const auto init = make_initial_state(sc);
    edmd::Options o;
    o.rescale_threshold = 1e-2; // rescalings inside the run, too
    auto continuous = edmd::make_simulation(sc, init, o);
    continuous->advance_collisions(30000);
    auto split = edmd::make_simulation(sc, init, o);
    const std::string path = tmp_file("gg_edmd_restart.ckpt");
    for (std::uint64_t done = 0; done < 30000; done += 7500) {
        split->advance_collisions(7500);
        CheckpointWriter w;
        split->save(w);
        w.commit(path);
        split = edmd::make_simulation(sc, init, o); // a fresh engine, as after a crash
        split->load(CheckpointReader(path));
    }
    std::filesystem::remove(path);
    if (!sc.is_driven()) {
        EXPECT_GT(continuous->stats().rescalings, 0u); // a driven gas is never rescaled
    }
    EXPECT_EQ(continuous->injected_energy(), split->injected_energy());
    EXPECT_EQ(continuous->stats().events, split->stats().events);
    EXPECT_EQ(continuous->stats().dissipated, split->stats().dissipated);
    expect_identical(continuous->state(), split->state());
}

INSTANTIATE_TEST_SUITE_P(
    Rules, EdmdRestart,
    ::testing::Values("[particles]\ncount = 500\n[contact]\nfriction = 0\nrestitution = 0.7\n",
                      "[particles]\ncount = 500\n[contact]\nfriction = 0.2\nrestitution = 0.7\n",
                      "[particles]\ncount = 500\n[box]\nsolid_fraction = 0.3\n[contact]\nfriction = 0\n"
                      "restitution = 0.5\n[edmd]\ntc = 1e-6\n",
                      "[particles]\ncount = 500\n[box]\nsolid_fraction = 0.3\n[contact]\nfriction = 0.2\n"
                      "restitution = 0.5\n[edmd]\ntc = 1e-6\n",
                      // The guard's threshold follows the rescalings, also across a restart.
                      "[particles]\ncount = 500\n[box]\nsolid_fraction = 0.3\n[contact]\nfriction = 0.2\n"
                      "restitution = 0.5\n[edmd]\nelastic_below = 0.05\n",
                      // Viscoelastic spheres: the restitution's speed scale follows them too.
                      "[particles]\ncount = 500\n[box]\nsolid_fraction = 0.3\n[contact]\nfriction = 0.2\n"
                      "restitution = 0.5\nmodel = \"viscoelastic\"\n",
                      // The thermostat's kicks: the next kick's time and the generator carry over.
                      "[particles]\ncount = 500\n[contact]\nfriction = 0\nrestitution = 0.7\n[thermostat]\n"
                      "kind = \"white_noise\"\n",
                      "[particles]\ncount = 500\n[contact]\nfriction = 0.2\nrestitution = 0.7\n[thermostat]\n"
                      "kind = \"white_noise\"\n",
                      "[particles]\ncount = 500\n[contact]\nfriction = 0\nrestitution = 0.7\nmodel = \"viscoelastic\"\n"
                      "[thermostat]\nkind = \"white_noise\"\n"));

class SoftdemRestart : public ::testing::TestWithParam<double> {};

namespace {
// A softdem run split into three parts by checkpoints equals the continuous run, bit for bit.
void expect_split_equals_continuous(const Scene& sc, const std::string& name, std::uint64_t min_contacts) {
    const auto init = make_initial_state(sc);
    auto continuous = softdem::make_simulation(sc, init);
    continuous->advance_steps(6000);
    auto split = softdem::make_simulation(sc, init);
    const std::string path = tmp_file(name);
    for (int part = 0; part < 3; ++part) {
        split->advance_steps(2000);
        CheckpointWriter w;
        split->save(w);
        w.commit(path);
        split = softdem::make_simulation(sc, init);
        split->load(CheckpointReader(path));
    }
    std::filesystem::remove(path);
    EXPECT_GT(continuous->stats().contacts, min_contacts);
    EXPECT_EQ(continuous->stats().dissipated, split->stats().dissipated);
    EXPECT_EQ(continuous->injected_energy(), split->injected_energy());
    if (sc.is_driven()) {
        EXPECT_GT(continuous->injected_energy(), 0.0);
    }
    expect_identical(continuous->state(), split->state());
}
} // namespace

TEST_P(SoftdemRestart, SplitRunsEqualContinuous) {
    expect_split_equals_continuous(test::gas(300, 0.3, 0.7, GetParam()), "gg_softdem_restart.ckpt", 100);
}

INSTANTIATE_TEST_SUITE_P(Friction, SoftdemRestart, ::testing::Values(0.0, 0.3));

TEST(SoftdemRestart, DrivenSplitRunsEqualContinuous) {
    // The thermostat's generator and injected energy carry over (kicks every few steps here).
    expect_split_equals_continuous(test::scene("[particles]\ncount = 300\n[box]\nsolid_fraction = 0.3\n[contact]\n"
                                               "friction = 0\nrestitution = 0.7\n[thermostat]\nkind = \"white_noise\"\n"
                                               "kicks_per_collision = 1000\n"),
                                   "gg_softdem_wn_restart.ckpt", 100);
    // Rough: the contacts' tangential springs and the spins carry over too.
    expect_split_equals_continuous(test::scene("[particles]\ncount = 300\n[box]\nsolid_fraction = 0.3\n[contact]\n"
                                               "friction = 0.3\nrestitution = 0.7\n[thermostat]\nkind = \"white_noise\"\n"
                                               "kicks_per_collision = 1000\n"),
                                   "gg_softdem_wn_rough_restart.ckpt", 100);
}

TEST(SoftdemRestart, ViscoelasticSplitRunsEqualContinuous) {
    // The viscoelastic contact keeps its previous force as history: a restart must carry it.
    expect_split_equals_continuous(test::scene("[particles]\ncount = 300\n[box]\nsolid_fraction = 0.3\n[contact]\n"
                                               "friction = 0\nrestitution = 0.6\nmodel = \"viscoelastic\"\n"),
                                   "gg_softdem_ve_restart.ckpt", 20);
}

TEST(Checkpoint, CorruptAndTruncatedFilesAreRefused) {
    const std::string path = tmp_file("gg_corrupt.ckpt");
    CheckpointWriter w;
    w.put_string("engine", "edmd");
    w.put_vector("data", std::vector<double>(100, 1.5));
    w.commit(path);
    EXPECT_NO_THROW(CheckpointReader{path});
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    auto write = [&](const std::string& b) { std::ofstream(path, std::ios::binary) << b; };
    write(bytes.substr(0, bytes.size() / 2)); // truncated
    EXPECT_THROW(CheckpointReader{path}, ConfigError);
    std::string flipped = bytes;
    flipped[flipped.size() / 2] ^= 0x40; // one damaged byte
    write(flipped);
    EXPECT_THROW(CheckpointReader{path}, ConfigError);
    write("not a checkpoint at all");
    EXPECT_THROW(CheckpointReader{path}, ConfigError);
    std::filesystem::remove(path);
    EXPECT_THROW(CheckpointReader{tmp_file("gg_missing.ckpt")}, ConfigError);
}

TEST(Checkpoint, EdmdRefusesAParticleInACellOutsideTheBox) {
    // A checkpoint that passes its checksum but was not written for this box (here: one cell
    // index out of range) must be refused with a message naming the particle and the cell, not
    // index past the cell arrays.
    const std::string path = tmp_file("gg_bad_cell.ckpt");
    const Scene sc = test::gas(500, 0.2, 0.9, 0.0, 3);
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    sim->advance_collisions(1000);
    CheckpointWriter w;
    sim->save(w);
    std::vector<int> cell(500, 0);
    cell[7] = 1 << 30;
    w.put_vector("edmd.cell", cell); // the later record wins
    w.commit(path);
    auto fresh = edmd::make_simulation(sc, make_initial_state(sc));
    try {
        fresh->load(CheckpointReader{path});
        ADD_FAILURE() << "the checkpoint was accepted";
    } catch (const ConfigError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("particle 7"), std::string::npos) << what;
        EXPECT_NE(what.find("cell 1073741824"), std::string::npos) << what;
    }
    std::filesystem::remove(path);
}
