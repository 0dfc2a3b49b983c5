// Hostile input: randomized mutations of a real scene file and of --set assignments. Every
// input must either parse or be refused with a ConfigError: no other exception, no crash, no
// hang (the ASan/UBSan CI build runs this too). 20000 cases, fixed seed, about a second.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "error.hpp"
#include "rng.hpp"
#include "scene.hpp"

namespace {
std::string read_default() {
    std::ifstream in(std::string(GG_SOURCE_DIR) + "/studies/scenes/default.toml");
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}
} // namespace

TEST(Fuzz, SceneParserSurvivesMutations) {
    const std::string base = read_default();
    ASSERT_FALSE(base.empty());
    gg::Rng rng(2026);
    const std::string alphabet = "[]=.\"'#\n \t0123456789eE+-_abcxyz{},\\\x01\xff";
    int parsed = 0, refused = 0;
    for (int k = 0; k < 20000; ++k) {
        std::string s = base;
        const int edits = 1 + static_cast<int>(rng.below(8));
        for (int e = 0; e < edits && !s.empty(); ++e) {
            const std::size_t pos = rng.below(s.size());
            switch (rng.below(5)) {
            case 0: s[pos] = alphabet[rng.below(alphabet.size())]; break;
            case 1: s.insert(pos, 1, alphabet[rng.below(alphabet.size())]); break;
            case 2: s.erase(pos, 1 + rng.below(20)); break;
            case 3: s.resize(pos); break; // truncation
            default: s.insert(pos, s.substr(rng.below(s.size()), rng.below(40))); break;
            }
        }
        try {
            gg::parse_scene(s, "fuzz");
            ++parsed;
        } catch (const gg::ConfigError&) {
            ++refused;
        }
    }
    EXPECT_GT(parsed, 100);
    EXPECT_GT(refused, 1000);
}

TEST(Fuzz, OverridesSurviveGarbage) {
    gg::Rng rng(7);
    const std::vector<std::string> keys = {"contact.restitution", "particles.count", "box.solid_fraction",
                                           "output.file", "run.duration", "observers.pressure", "contact",
                                           "contact.restitution.x", "", "softdem.dt"};
    const std::vector<std::string> values = {"1.5", "-0", "nan", "inf", "1e400", "\"x\"", "[1,2]", "{a=1}",
                                             "true", "0x10", "", "=", "1_000", "9223372036854775807",
                                             "-9223372036854775808", "1e-400"};
    int refused = 0;
    for (int k = 0; k < 5000; ++k) {
        std::string a = keys[rng.below(keys.size())];
        if (rng.below(2)) a += "=";
        a += values[rng.below(values.size())];
        try {
            gg::parse_scene("", "fuzz", {a});
        } catch (const gg::ConfigError&) {
            ++refused;
        }
    }
    EXPECT_GT(refused, 2500); // most of these are invalid; any other exception fails the test
}
