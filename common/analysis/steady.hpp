#pragma once
// Steady-state averages of a sampled series (docs/theory.md 10.3): where the transient ends (the
// MSER rule, White, Simulation 69, 323 (1997)), and the mean with its standard error from block
// averaging (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)).
#include <cstddef>
#include <limits>
#include <vector>

namespace gg::analysis {

struct SteadyMean {
    double mean = std::numeric_limits<double>::quiet_NaN();
    double error = std::numeric_limits<double>::quiet_NaN(); // standard error of the mean
    std::size_t samples = 0;
    int blocks = 0; // the block count whose standard error was taken
};

/// The mean of the samples y[k] with t[k] >= t_from, and its standard error: the window is cut into
/// B blocks of equal duration, B = 64, 32, 16, 8 (those with at least two samples in every block),
/// and the error is the largest standard error of the B block means (blocks long against the
/// correlation time give the plateau; the largest is the conservative choice). Samples are weighted
/// equally: with linear sampling (output.sampling = "linear") that is the time average.
SteadyMean steady_mean(const std::vector<double>& t, const std::vector<double>& y, double t_from);

/// MSER-5 (marginal standard error rule on batch means of five samples): the truncation d in
/// [0, n/2] that minimises sum_{k >= d} (y_k - mean_d)^2 / (n - d)^2 over the batch means, the
/// squared standard error of the remaining mean computed as if they were independent; its argmin
/// is where the transient's bias stops paying for the samples it costs. Returns a sample index.
std::size_t mser_start(const std::vector<double>& y);

} // namespace gg::analysis
