#pragma once
// Helpers shared by the tests: scenes from TOML snippets with fixed seeds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "particle_state.hpp"
#include "scene.hpp"

namespace gg::test {

/// A scene from the given TOML text (everything else defaulted).
inline Scene scene(const std::string& toml, const std::vector<std::string>& sets = {}) {
    return parse_scene(toml, "test", sets);
}

/// A small smooth scene: N spheres at solid fraction phi, restitution e, friction 0.
inline Scene gas(long n, double phi, double e, double mu = 0.0, unsigned seed = 7) {
    return scene("[particles]\ncount = " + std::to_string(n) + "\n[box]\nsolid_fraction = " +
                 std::to_string(phi) + "\n[contact]\nrestitution = " + std::to_string(e) +
                 "\nfriction = " + std::to_string(mu) + "\n[initial]\nseed = " + std::to_string(seed) + "\n");
}

/// A scratch path unique to the running test and process. ctest runs tests in parallel, each in
/// its own process, so a fixed name in the temp directory would be shared between them.
inline std::filesystem::path temp_path(const std::string& name) {
    std::string tag = "gg";
    if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info()) {
        tag += std::string("_") + info->test_suite_name() + "_" + info->name();
    }
    for (auto& c : tag)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
    return std::filesystem::temp_directory_path() / (tag + "_" + std::to_string(::getpid()) + "_" + name);
}

/// A run split by checkpoints: `parts` times, advance(sim) and then a fresh simulation from make()
/// that loads the checkpoint just written; returns the last one (restart tests compare it with
/// the continuous run).
template <class Make, class Advance> auto run_through_checkpoints(Make make, Advance advance, int parts, const std::string& name) {
    auto sim = make();
    const std::string path = temp_path(name).string();
    for (int part = 0; part < parts; ++part) {
        advance(*sim);
        CheckpointWriter w;
        sim->save(w);
        w.commit(path);
        sim = make();
        sim->load(CheckpointReader(path));
    }
    std::filesystem::remove(path);
    return sim;
}

/// Two states with the same positions, velocities and (where both have them) spins, bit for bit.
inline void expect_same_state(const ParticleState& a, const ParticleState& b) {
    ASSERT_EQ(a.size(), b.size());
    const bool spins = a.angular_velocity.size() == a.size() && b.angular_velocity.size() == b.size();
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int d = 0; d < 3; ++d) {
            ASSERT_EQ(a.position[i][d], b.position[i][d]) << i;
            ASSERT_EQ(a.velocity[i][d], b.velocity[i][d]) << i;
            if (spins) {
                ASSERT_EQ(a.angular_velocity[i][d], b.angular_velocity[i][d]) << i;
            }
        }
}

} // namespace gg::test
