// Hostile checkpoints: records of real edmd and softdem checkpoints are mutated (random bytes, an
// out-of-range integer written over a field, a record cut short or grown) and the file is
// committed again, so its CRC is valid and only the contents are wrong. Loading must either
// succeed or be refused with a ConfigError: no other exception, no crash, no out-of-bounds access
// (the ASan/UBSan CI build runs this too). Fixed seeds; 600 cases per engine and loop (~2 s).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "edmd/engine.hpp"
#include "softdem/engine.hpp"
#include "error.hpp"
#include "initial_conditions.hpp"
#include "io/checkpoint.hpp"
#include "observer.hpp"
#include "rng.hpp"
#include "test_support.hpp"

namespace {

using Records = std::vector<std::pair<std::string, std::string>>;

// Reads the records of a checkpoint (format: io/checkpoint.hpp), CRC not checked.
Records read_records(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string all = ss.str();
    Records out;
    std::size_t pos = 8;
    while (pos + 4 < all.size() - 4) {
        std::uint32_t len;
        std::uint64_t size;
        std::memcpy(&len, all.data() + pos, 4);
        pos += 4;
        std::string name = all.substr(pos, len);
        pos += len;
        std::memcpy(&size, all.data() + pos, 8);
        pos += 8;
        out.emplace_back(name, all.substr(pos, size));
        pos += size;
    }
    return out;
}

void commit(const Records& records, const std::string& path) {
    gg::CheckpointWriter w;
    for (const auto& [name, bytes] : records) w.put_bytes(name, bytes.data(), bytes.size());
    w.commit(path);
}

void mutate(std::string& bytes, gg::Rng& rng) {
    const int kind = static_cast<int>(rng.below(5));
    if (bytes.empty() || kind == 4) {
        bytes.append(1 + rng.below(16), static_cast<char>(rng.below(256))); // grown
        return;
    }
    const std::size_t at = rng.below(bytes.size());
    switch (kind) {
    case 0: // random bytes
        for (std::size_t k = 0; k < 1 + rng.below(8) && at + k < bytes.size(); ++k)
            bytes[at + k] = static_cast<char>(rng.below(256));
        break;
    case 1: { // an integer field set to an extreme value, at a 4-byte boundary
        static const std::int32_t extremes[] = {-1, -2, 27, 28, 1 << 30, -(1 << 30), 2147483647, 1000000};
        const std::int32_t v = extremes[rng.below(8)];
        const std::size_t p = at & ~std::size_t{3};
        if (p + 4 <= bytes.size()) std::memcpy(&bytes[p], &v, 4);
        break;
    }
    case 2: { // a double field set to NaN, infinity or a huge value, at an 8-byte boundary
        static const double extremes[] = {std::numeric_limits<double>::quiet_NaN(),
                                          std::numeric_limits<double>::infinity(), -1e300, 1e300, -1.0};
        const double v = extremes[rng.below(5)];
        const std::size_t p = at & ~std::size_t{7};
        if (p + 8 <= bytes.size()) std::memcpy(&bytes[p], &v, 8);
        break;
    }
    default: bytes.resize(at); // cut short
    }
}

template <class Load>
void fuzz(const std::string& base_path, std::uint64_t seed, int cases, Load load) {
    const Records base = read_records(base_path);
    ASSERT_GT(base.size(), 10u);
    gg::Rng rng(seed);
    const std::string path = base_path + ".fuzz";
    int refused = 0, loaded = 0;
    for (int k = 0; k < cases; ++k) {
        Records r = base;
        const int edits = 1 + static_cast<int>(rng.below(3));
        for (int e = 0; e < edits; ++e) mutate(r[rng.below(r.size())].second, rng);
        commit(r, path);
        try {
            load(gg::CheckpointReader(path));
            ++loaded;
        } catch (const gg::ConfigError&) {
            ++refused;
        }
    }
    std::filesystem::remove(path);
    // Most mutations hit checked fields; some (a velocity's last bits) are valid states.
    EXPECT_GT(refused, cases / 4) << "refused " << refused << ", loaded " << loaded;
    EXPECT_GT(loaded, 0);
}

std::string tmp(const std::string& name) { return (std::filesystem::temp_directory_path() / name).string(); }

} // namespace

TEST(Fuzz, EdmdCheckpointsWithValidCrcAreCheckedBeforeUse) {
    for (double mu : {0.0, 0.2}) {
        const gg::Scene sc = gg::test::gas(108, 0.1, 0.9, mu, 5);
        auto sim = gg::edmd::make_simulation(sc, gg::make_initial_state(sc));
        sim->advance_collisions(500);
        gg::CheckpointWriter w;
        sim->save(w);
        gg::ObserverSet(sc).save(w);
        const std::string path = tmp(mu > 0 ? "gg_fuzz_edmd_rough.ckpt" : "gg_fuzz_edmd.ckpt");
        w.commit(path);
        const gg::ParticleState start = gg::make_initial_state(sc);
        fuzz(path, 11, 600, [&](const gg::CheckpointReader& r) {
            auto fresh = gg::edmd::make_simulation(sc, start);
            fresh->load(r);
            gg::ObserverSet(sc).load(r);
            (void)fresh->state(); // reads every particle's arrays
        });
        std::filesystem::remove(path);
    }
}

TEST(Fuzz, SoftdemCheckpointsWithValidCrcAreCheckedBeforeUse) {
    for (double mu : {0.0, 0.2}) {
        const gg::Scene sc = gg::test::gas(108, 0.2, 0.9, mu, 5);
        auto sim = gg::softdem::make_simulation(sc, gg::make_initial_state(sc));
        sim->advance_steps(300);
        gg::CheckpointWriter w;
        sim->save(w);
        const std::string path = tmp(mu > 0 ? "gg_fuzz_softdem_rough.ckpt" : "gg_fuzz_softdem.ckpt");
        w.commit(path);
        const gg::ParticleState start = gg::make_initial_state(sc);
        fuzz(path, 13, 600, [&](const gg::CheckpointReader& r) {
            auto fresh = gg::softdem::make_simulation(sc, start);
            fresh->load(r);
            (void)fresh->state();
            try {
                fresh->advance_steps(2); // forces over the restored neighbour list
            } catch (const gg::PhysicsError&) {
                // a valid but unphysical state (spheres moved into each other): exit 3, not a crash
            }
        });
        std::filesystem::remove(path);
    }
}
