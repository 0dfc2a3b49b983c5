// The pair-scan kernels (pair_scan.hpp): the portable and the AVX2 kernel give the same bits for
// every candidate, the survivors are exactly the approaching pairs whose paths meet, in order,
// and the contact time from a survivor's (b, c, disc) is contact_time()'s.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "contact_time.hpp"
#include "pair_scan.hpp"
#include "rng.hpp"

namespace {

using gg::Vec3;
using namespace gg::edmd;

struct Case {
    std::vector<Body> body;
    std::vector<int> cand;
    std::vector<unsigned char> code;
    alignas(32) double shift[27][4] = {};
    Vec3 ri, vi;
    double now = 0.0;
};

/// k candidates whose image (offset by their code's shift) is near a sphere at ri at time now,
/// so that many meet it; time stamps in the past; the last quarter repeats earlier spheres (a
/// sphere can be a candidate twice in small boxes).
Case make_case(int k, std::uint64_t seed) {
    gg::Rng rng(seed);
    Case c;
    const double box = 6.0;
    for (int s = 0; s < 27; ++s) {
        c.shift[s][0] = (s % 3 - 1) * box, c.shift[s][1] = ((s / 3) % 3 - 1) * box, c.shift[s][2] = (s / 9 - 1) * box;
    }
    c.now = 3.0;
    c.ri = {rng.uniform() * box, rng.uniform() * box, rng.uniform() * box};
    c.vi = {rng.normal(), rng.normal(), rng.normal()};
    for (int q = 0; q < k + 3; ++q) { // 3 of padding, as the engine leaves
        const auto code = static_cast<unsigned char>(rng.below(27));
        if (q >= 1 && q >= k - k / 4 && q < k) {
            c.cand.push_back(static_cast<int>(rng.below(c.body.size())));
        } else {
            Body b;
            b.t = c.now - rng.uniform();
            b.v = {rng.normal(), rng.normal(), rng.normal()};
            const double* o = c.shift[code];
            const Vec3 near{rng.uniform(-1.6, 1.6), rng.uniform(-1.6, 1.6), rng.uniform(-1.6, 1.6)};
            b.r = c.ri + near - Vec3{o[0], o[1], o[2]} - b.v * (c.now - b.t);
            b.count = static_cast<std::uint64_t>(q);
            c.cand.push_back(static_cast<int>(c.body.size()));
            c.body.push_back(b);
        }
        c.code.push_back(code);
    }
    return c;
}

struct Result {
    std::vector<double> b, c, disc;
    std::vector<int> survivors;
    int m = 0;
};

Result run(PairKernel kernel, const Case& cs, int k, bool offsets = true) {
    Result r;
    r.b.assign(k + 4, 0.0), r.c.assign(k + 4, 0.0), r.disc.assign(k + 4, 0.0);
    r.survivors.assign(k + 4, -1);
    const PairScanIn in{cs.body.data(), cs.cand.data(), cs.code.data(), offsets ? cs.shift : nullptr, k, cs.ri, cs.vi, cs.now};
    r.m = kernel(in, {r.b.data(), r.c.data(), r.disc.data(), r.survivors.data()});
    return r;
}

/// a and b agree bit for bit (EXPECT_EQ on doubles compares exactly) on the k candidates.
void expect_same_bits(const Result& a, const Result& b, int k) {
    ASSERT_EQ(a.m, b.m) << "k " << k;
    for (int q = 0; q < k; ++q) {
        ASSERT_EQ(a.b[q], b.b[q]) << "k " << k << " q " << q;
        ASSERT_EQ(a.c[q], b.c[q]) << "k " << k << " q " << q;
        ASSERT_EQ(a.disc[q], b.disc[q]) << "k " << k << " q " << q;
    }
    for (int s = 0; s < a.m; ++s) ASSERT_EQ(a.survivors[s], b.survivors[s]) << "k " << k << " s " << s;
}

} // namespace

TEST(PairScan, PortableKernelKeepsExactlyTheMeetingApproachingPairs) {
    for (int k : {1, 2, 3, 4, 5, 7, 8, 13, 64}) {
        const Case cs = make_case(k, 100 + k);
        const Result r = run(pair_kernel_portable, cs, k);
        int m = 0;
        for (int q = 0; q < k; ++q) {
            // The quantities of contact_time.hpp for this pair and image.
            const Body& bj = cs.body[cs.cand[q]];
            const double* o = cs.shift[cs.code[q]];
            const Vec3 dr = Vec3{bj.r.x + o[0], bj.r.y + o[1], bj.r.z + o[2]} + bj.v * (cs.now - bj.t) - cs.ri;
            const Vec3 dv = bj.v - cs.vi;
            EXPECT_EQ(r.b[q], dot(dr, dv));
            EXPECT_EQ(r.c[q], norm2(dr) - 1.0);
            // Same operations in the same order as contact_time(): the same verdict, exactly.
            const double t_ref = contact_time(dr, dv, 1.0);
            if (t_ref < kNever) {
                ASSERT_LT(m, r.m) << "k " << k << " q " << q;
                EXPECT_EQ(r.survivors[m], q);
                ++m;
                EXPECT_EQ(contact_root(r.b[q], r.c[q], r.disc[q]), t_ref);
            }
        }
        EXPECT_EQ(m, r.m) << "k " << k;
        if (k >= 8) {
            EXPECT_GT(r.m, 0) << "k " << k; // the case is dense enough to test something
        }
    }
}

#if defined(__x86_64__) || defined(__i386__)
TEST(PairScan, Avx2KernelGivesThePortableKernelsBits) {
    if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2";
    for (int k : {1, 2, 3, 4, 5, 6, 7, 8, 9, 27, 100}) {
        for (std::uint64_t seed = 0; seed < 20; ++seed) {
            const Case cs = make_case(k, 1000 * seed + k);
            SCOPED_TRACE(seed);
            expect_same_bits(run(pair_kernel_avx2, cs, k), run(pair_kernel_portable, cs, k), k);
        }
    }
}
#endif

#if defined(__x86_64__) || defined(__i386__)
TEST(PairScan, MixtureKernelsGiveTheSameBitsAndEachPairsContactDistance) {
    // Mixtures: each candidate's radius (0.25-1.25, with and without image offsets); the AVX2
    // mixture kernel gives the portable mixture kernel's bits, and c = |dr|^2 - (r_i + r_j)^2.
    if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2";
    for (int k : {1, 3, 4, 5, 9, 27, 100}) {
        for (std::uint64_t seed = 0; seed < 10; ++seed) {
            const Case cs = make_case(k, 7000 * seed + k);
            gg::Rng rng(seed + 99);
            std::vector<double> radius(cs.body.size());
            for (auto& r : radius) r = rng.uniform(0.25, 1.25);
            const double ri = 0.4;
            for (bool offsets : {true, false}) {
                auto mix = [&](MixtureKernel kernel) {
                    Result r;
                    r.b.assign(k + 4, 0.0), r.c.assign(k + 4, 0.0), r.disc.assign(k + 4, 0.0);
                    r.survivors.assign(k + 4, -1);
                    const PairScanIn in{cs.body.data(), cs.cand.data(), cs.code.data(), offsets ? cs.shift : nullptr,
                                        k, cs.ri, cs.vi, cs.now};
                    r.m = kernel(in, radius.data(), ri, {r.b.data(), r.c.data(), r.disc.data(), r.survivors.data()});
                    return r;
                };
                const Result a = mix(pair_kernel_mixture_avx2), p = mix(pair_kernel_mixture);
                SCOPED_TRACE(seed);
                expect_same_bits(a, p, k);
                const Result one = run(pair_kernel_portable, cs, k, offsets); // sigma = 1: c differs by 1 - sigma^2
                for (int q = 0; q < k; ++q) {
                    const double s = ri + radius[static_cast<std::size_t>(cs.cand[q])];
                    EXPECT_NEAR(p.c[q], one.c[q] + 1.0 - s * s, 1e-12) << q;
                }
            }
        }
    }
}
#endif

TEST(PairScan, WithoutImageOffsetsBothKernelsGiveTheZeroOffsetBits) {
    // Scans inside the box pass no offset table (shift == nullptr, codes unread): the result
    // must be that of a table of zeros, bit for bit, in both kernels.
    std::vector<PairKernel> kernels{pair_kernel_portable};
#if defined(__x86_64__) || defined(__i386__)
    if (__builtin_cpu_supports("avx2")) kernels.push_back(pair_kernel_avx2);
#endif
    for (PairKernel kernel : kernels) {
        int met = 0;
        for (int k : {1, 3, 4, 5, 9, 27, 100}) {
            for (std::uint64_t seed = 0; seed < 10; ++seed) {
                Case cs = make_case(k, 7000 * seed + k);
                // Each sphere moved to the image it was placed near i through, then no offsets.
                std::vector<bool> moved(cs.body.size(), false);
                for (std::size_t q = 0; q < cs.cand.size(); ++q) {
                    const int j = cs.cand[q];
                    if (moved[j]) continue;
                    const double* o = cs.shift[cs.code[q]];
                    cs.body[j].r += Vec3{o[0], o[1], o[2]};
                    moved[j] = true;
                }
                for (auto& row : cs.shift)
                    for (double& x : row) x = 0.0;
                const Result zero = run(kernel, cs, k), none = run(kernel, cs, k, false);
                SCOPED_TRACE(seed);
                expect_same_bits(none, zero, k);
                met += zero.m;
            }
        }
        EXPECT_GT(met, 200); // the cases test something
    }
}
