#pragma once
// The inner loop of the pair scans: for each candidate sphere j, the contact quadratic of the
// pair (i, j) (contact_time.hpp), and the list of the candidates that approach i on paths that
// meet (b < 0 and discriminant > 0): only those need a root. Two kernels compute the same
// bits: a portable one and an AVX2 one, four candidates at a time; best_pair_kernel() picks
// the AVX2 one where the CPU has it. Neither uses fused multiply-adds (the build has none, and
// the AVX2 kernel's target does not enable them), and both do every operation in the same
// order, so results do not depend on the machine.
#include <cstddef>
#include <cstdint>

#include "vec3.hpp"

namespace gg::edmd {

/// A sphere in flight: position at its own time stamp t, velocity, and its collision count
/// (the validity stamp of predictions). One cache line.
struct alignas(64) Body {
    Vec3 r;
    double t;
    Vec3 v;
    std::uint64_t count;
};

/// The scan's inputs: candidate indices into `body` and their image code (0-26) into `shift`,
/// k of them with room for 3 more past the end; sphere i's position ri and velocity vi at
/// time `now`. shift == nullptr: no image offsets (the codes are not read).
struct PairScanIn {
    const Body* body;
    const int* cand;
    const unsigned char* code;
    const double (*shift)[4]; // image offset (x, y, z, 0) per code
    int k;
    Vec3 ri, vi;
    double now;
};
/// Its outputs, per candidate q < k: b, c and the discriminant; and the q of the candidates
/// that need a root, in order, their count returned.
struct PairScanOut {
    double* b;
    double* c;
    double* disc;
    int* survivors;
};

using PairKernel = int (*)(const PairScanIn&, const PairScanOut&);
int pair_kernel_portable(const PairScanIn& in, const PairScanOut& out);
#if defined(__x86_64__) || defined(__i386__)
int pair_kernel_avx2(const PairScanIn& in, const PairScanOut& out);
#endif
/// Mixtures (docs/theory.md 11.4): the same quadratic with each pair's own contact distance,
/// c = |dr|^2 - (radius_i + radius[j])^2, `radius` indexed like `body`; portable and AVX2, the same bits.
using MixtureKernel = int (*)(const PairScanIn&, const double* radius, double radius_i, const PairScanOut&);
int pair_kernel_mixture(const PairScanIn& in, const double* radius, double radius_i, const PairScanOut& out);
#if defined(__x86_64__) || defined(__i386__)
int pair_kernel_mixture_avx2(const PairScanIn& in, const double* radius, double radius_i, const PairScanOut& out);
#endif
/// The fastest kernels this CPU runs.
PairKernel best_pair_kernel();
MixtureKernel best_mixture_kernel();

} // namespace gg::edmd
