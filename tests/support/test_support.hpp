#pragma once
// Helpers shared by the tests: scenes from TOML snippets with fixed seeds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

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

} // namespace gg::test
