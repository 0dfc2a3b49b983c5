#pragma once
// Seeded, portable random numbers. xoshiro256** (Blackman & Vigna 2018) seeded through
// splitmix64; the Gaussian transform is our own (Marsaglia polar method), because the
// algorithms behind std::*_distribution are implementation-defined. Same seed, same stream,
// with any standard library. No std::random_device anywhere in the project.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace gg {

class Rng {
public:
    explicit Rng(std::uint64_t seed, std::uint64_t stream = 0) {
        std::uint64_t s = seed ^ (0x9E3779B97F4A7C15ULL * (stream + 1));
        for (auto& w : state_) w = splitmix64(s);
    }

    std::uint64_t next_u64() {
        const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
        const std::uint64_t t = state_[1] << 17;
        state_[2] ^= state_[0];
        state_[3] ^= state_[1];
        state_[1] ^= state_[2];
        state_[0] ^= state_[3];
        state_[2] ^= t;
        state_[3] = rotl(state_[3], 45);
        return result;
    }

    /// Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
    /// Uniform in [lo, hi).
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    /// Uniform integer in [0, n) (Lemire's nearly-divisionless method is overkill here).
    std::uint64_t below(std::uint64_t n) { return next_u64() % n; }

    /// Standard normal variate (Marsaglia polar method; caches the second value).
    double normal() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        double u, v, s;
        do {
            u = 2.0 * uniform() - 1.0;
            v = 2.0 * uniform() - 1.0;
            s = u * u + v * v;
        } while (s >= 1.0 || s == 0.0);
        const double f = std::sqrt(-2.0 * std::log(s) / s);
        spare_ = v * f;
        has_spare_ = true;
        return u * f;
    }

    const std::array<std::uint64_t, 4>& state() const { return state_; }
    /// The whole generator state (for checkpoints): the four words, the cached normal and its flag.
    std::array<std::uint64_t, 6> save() const {
        std::uint64_t spare_bits;
        static_assert(sizeof spare_bits == sizeof spare_);
        std::memcpy(&spare_bits, &spare_, sizeof spare_bits);
        return {state_[0], state_[1], state_[2], state_[3], spare_bits, has_spare_ ? 1u : 0u};
    }
    void restore(const std::array<std::uint64_t, 6>& s) {
        for (int k = 0; k < 4; ++k) state_[static_cast<std::size_t>(k)] = s[static_cast<std::size_t>(k)];
        std::memcpy(&spare_, &s[4], sizeof spare_);
        has_spare_ = s[5] != 0;
    }

private:
    static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    static std::uint64_t splitmix64(std::uint64_t& s) {
        std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        return z ^ (z >> 31);
    }
    std::array<std::uint64_t, 4> state_{};
    double spare_ = 0.0;
    bool has_spare_ = false;
};

} // namespace gg
