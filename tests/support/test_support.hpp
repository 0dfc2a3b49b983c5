#pragma once
// Helpers shared by the tests: scenes from TOML snippets with fixed seeds.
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

} // namespace gg::test
