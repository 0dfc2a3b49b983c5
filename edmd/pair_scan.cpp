#include "pair_scan.hpp"

#include <cstddef>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace gg::edmd {

static_assert(sizeof(Body) == 64 && offsetof(Body, t) == 24 && offsetof(Body, v) == 32,
              "the AVX2 kernel reads (r, t) and (v, count) as two groups of four doubles");

// The operations, in the order both kernels do them (x, y, z summed left to right):
//   rj' = r_j + image offset;  dr = (rj' + v_j (now - t_j)) - r_i;  dv = v_j - v_i
//   b = dr.dv;  c = |dr|^2 - 1;  disc = b^2 - |dv|^2 c

namespace {
// kMixture: each pair's contact distance radius_i + radius[j] instead of 1 (the equal-sphere
// kernels subtract the literal 1.0, as before).
template <bool kShift, bool kMixture = false>
int portable(const PairScanIn& in, const PairScanOut& out, const double* radius = nullptr, double radius_i = 0.0) {
    static constexpr double kZero[4] = {};
    int m = 0;
    for (int q = 0; q < in.k; ++q) {
        const Body& bj = in.body[in.cand[q]];
        const double* o = kShift ? in.shift[in.code[q]] : kZero;
        const double dts = in.now - bj.t;
        const double dx = ((bj.r.x + o[0]) + bj.v.x * dts) - in.ri.x;
        const double dy = ((bj.r.y + o[1]) + bj.v.y * dts) - in.ri.y;
        const double dz = ((bj.r.z + o[2]) + bj.v.z * dts) - in.ri.z;
        const double ux = bj.v.x - in.vi.x, uy = bj.v.y - in.vi.y, uz = bj.v.z - in.vi.z;
        const double b = (dx * ux + dy * uy) + dz * uz;
        double sigma2 = 1.0;
        if constexpr (kMixture) {
            const double s = radius_i + radius[in.cand[q]];
            sigma2 = s * s;
        }
        const double c = ((dx * dx + dy * dy) + dz * dz) - sigma2;
        const double disc = b * b - ((ux * ux + uy * uy) + uz * uz) * c;
        out.b[q] = b;
        out.c[q] = c;
        out.disc[q] = disc;
        out.survivors[m] = q;
        m += (b < 0.0) & (disc > 0.0);
    }
    return m;
}
} // namespace

// Without image offsets the offset's zero is still added (r + 0 is r, bit for bit, except that
// -0 becomes +0, which changes no later result: the next operation adds the flight).
int pair_kernel_portable(const PairScanIn& in, const PairScanOut& out) {
    return in.shift ? portable<true>(in, out) : portable<false>(in, out);
}

int pair_kernel_mixture(const PairScanIn& in, const double* radius, double radius_i, const PairScanOut& out) {
    return in.shift ? portable<true, true>(in, out, radius, radius_i) : portable<false, true>(in, out, radius, radius_i);
}

#if defined(__x86_64__) || defined(__i386__)
namespace {
// Lane offsets of the set bits of a 4-bit mask, in order (the survivors of four candidates).
alignas(16) constexpr std::int32_t kLanes[16][4] = {
    {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0},
    {1, 2, 0, 0}, {0, 1, 2, 0}, {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0},
    {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};

// kMixture: each lane's contact distance radius_i + radius[j], squared, in place of 1 (the same
// operations as the portable mixture kernel, so the same bits).
template <bool kShift, bool kMixture = false>
__attribute__((target("avx2"))) int avx2(const PairScanIn& in, const PairScanOut& out, const double* radius = nullptr,
                                         double radius_i = 0.0) {
    const __m256d rix = _mm256_set1_pd(in.ri.x), riy = _mm256_set1_pd(in.ri.y), riz = _mm256_set1_pd(in.ri.z);
    const __m256d vix = _mm256_set1_pd(in.vi.x), viy = _mm256_set1_pd(in.vi.y), viz = _mm256_set1_pd(in.vi.z);
    const __m256d now = _mm256_set1_pd(in.now), one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
    const double* base = reinterpret_cast<const double*>(in.body);
    // Locals: the survivors are ints, so through `in` every store would reload k and cand.
    const int k = in.k;
    const int* __restrict cand = in.cand;
    const unsigned char* __restrict code = in.code;
    const double(*shift)[4] = in.shift;
    double* __restrict ob = out.b;
    double* __restrict oc = out.c;
    double* __restrict od = out.disc;
    int* __restrict survivors = out.survivors;
    int m = 0;
    for (int q = 0; q < k; q += 4) {
        // Four records as rows (r + offset, t) and (v, count), transposed into lanes.
        __m256d a[4], u[4];
        for (int l = 0; l < 4; ++l) {
            const double* p = base + 8 * static_cast<std::ptrdiff_t>(cand[q + l]);
            a[l] = kShift ? _mm256_add_pd(_mm256_loadu_pd(p), _mm256_loadu_pd(shift[code[q + l]])) : _mm256_loadu_pd(p);
            u[l] = _mm256_loadu_pd(p + 4);
        }
        const __m256d a01l = _mm256_unpacklo_pd(a[0], a[1]), a01h = _mm256_unpackhi_pd(a[0], a[1]);
        const __m256d a23l = _mm256_unpacklo_pd(a[2], a[3]), a23h = _mm256_unpackhi_pd(a[2], a[3]);
        const __m256d x = _mm256_permute2f128_pd(a01l, a23l, 0x20), z = _mm256_permute2f128_pd(a01l, a23l, 0x31);
        const __m256d y = _mm256_permute2f128_pd(a01h, a23h, 0x20), t = _mm256_permute2f128_pd(a01h, a23h, 0x31);
        const __m256d u01l = _mm256_unpacklo_pd(u[0], u[1]), u01h = _mm256_unpackhi_pd(u[0], u[1]);
        const __m256d u23l = _mm256_unpacklo_pd(u[2], u[3]), u23h = _mm256_unpackhi_pd(u[2], u[3]);
        const __m256d vx = _mm256_permute2f128_pd(u01l, u23l, 0x20), vz = _mm256_permute2f128_pd(u01l, u23l, 0x31);
        const __m256d vy = _mm256_permute2f128_pd(u01h, u23h, 0x20);

        const __m256d dts = _mm256_sub_pd(now, t);
        const __m256d dx = _mm256_sub_pd(_mm256_add_pd(x, _mm256_mul_pd(vx, dts)), rix);
        const __m256d dy = _mm256_sub_pd(_mm256_add_pd(y, _mm256_mul_pd(vy, dts)), riy);
        const __m256d dz = _mm256_sub_pd(_mm256_add_pd(z, _mm256_mul_pd(vz, dts)), riz);
        const __m256d ux = _mm256_sub_pd(vx, vix), uy = _mm256_sub_pd(vy, viy), uz = _mm256_sub_pd(vz, viz);
        const __m256d b = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, ux), _mm256_mul_pd(dy, uy)), _mm256_mul_pd(dz, uz));
        __m256d sigma2 = one;
        if constexpr (kMixture) {
            const __m256d s = _mm256_add_pd(_mm256_set1_pd(radius_i),
                                            _mm256_set_pd(radius[cand[q + 3]], radius[cand[q + 2]], radius[cand[q + 1]],
                                                          radius[cand[q]]));
            sigma2 = _mm256_mul_pd(s, s);
        }
        const __m256d c = _mm256_sub_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz)), sigma2);
        const __m256d aa = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ux, ux), _mm256_mul_pd(uy, uy)), _mm256_mul_pd(uz, uz));
        const __m256d disc = _mm256_sub_pd(_mm256_mul_pd(b, b), _mm256_mul_pd(aa, c));
        _mm256_storeu_pd(ob + q, b);
        _mm256_storeu_pd(oc + q, c);
        _mm256_storeu_pd(od + q, disc);
        // Lanes past k are masked off; the survivors' q are appended in order.
        const int valid = k - q >= 4 ? 0xf : (1 << (k - q)) - 1;
        const int mask = valid & _mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd(b, zero, _CMP_LT_OQ),
                                                                   _mm256_cmp_pd(disc, zero, _CMP_GT_OQ)));
        const __m128i lanes = _mm_add_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(kLanes[mask])), _mm_set1_epi32(q));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(survivors + m), lanes);
        m += __builtin_popcount(static_cast<unsigned>(mask));
    }
    return m;
}
} // namespace

__attribute__((target("avx2"))) int pair_kernel_avx2(const PairScanIn& in, const PairScanOut& out) {
    return in.shift ? avx2<true>(in, out) : avx2<false>(in, out);
}
__attribute__((target("avx2"))) int pair_kernel_mixture_avx2(const PairScanIn& in, const double* radius, double radius_i,
                                                             const PairScanOut& out) {
    return in.shift ? avx2<true, true>(in, out, radius, radius_i) : avx2<false, true>(in, out, radius, radius_i);
}
#endif

PairKernel best_pair_kernel() {
#if defined(__x86_64__) || defined(__i386__)
    if (__builtin_cpu_supports("avx2")) return pair_kernel_avx2;
#endif
    return pair_kernel_portable;
}

MixtureKernel best_mixture_kernel() {
#if defined(__x86_64__) || defined(__i386__)
    if (__builtin_cpu_supports("avx2")) return pair_kernel_mixture_avx2;
#endif
    return pair_kernel_mixture;
}

} // namespace gg::edmd
