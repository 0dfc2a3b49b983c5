#include "analysis/steady.hpp"

#include <algorithm>
#include <cmath>

namespace gg::analysis {

SteadyMean steady_mean(const std::vector<double>& t, const std::vector<double>& y, double t_from) {
    SteadyMean out;
    const std::size_t n = std::min(t.size(), y.size());
    std::vector<double> tt, yy;
    for (std::size_t k = 0; k < n; ++k)
        if (t[k] >= t_from && std::isfinite(y[k])) {
            tt.push_back(t[k]);
            yy.push_back(y[k]);
        }
    out.samples = yy.size();
    if (yy.empty()) return out;
    double sum = 0.0;
    for (double v : yy) sum += v;
    out.mean = sum / static_cast<double>(yy.size());
    if (yy.size() < 16) return out; // too few for any block count
    const double t0 = tt.front(), span = tt.back() - t0;
    if (!(span > 0.0)) return out;
    for (int b = 64; b >= 8; b /= 2) {
        std::vector<double> bsum(static_cast<std::size_t>(b), 0.0);
        std::vector<std::size_t> bcount(static_cast<std::size_t>(b), 0);
        for (std::size_t k = 0; k < yy.size(); ++k) {
            const auto i = std::min(static_cast<std::size_t>((tt[k] - t0) / span * b), static_cast<std::size_t>(b - 1));
            bsum[i] += yy[k];
            ++bcount[i];
        }
        if (*std::min_element(bcount.begin(), bcount.end()) < 2) continue;
        double m = 0.0;
        for (int i = 0; i < b; ++i) m += bsum[static_cast<std::size_t>(i)] / static_cast<double>(bcount[static_cast<std::size_t>(i)]);
        m /= b;
        double s2 = 0.0;
        for (int i = 0; i < b; ++i) {
            const double d = bsum[static_cast<std::size_t>(i)] / static_cast<double>(bcount[static_cast<std::size_t>(i)]) - m;
            s2 += d * d;
        }
        const double se = std::sqrt(s2 / (b - 1) / b);
        if (!(se <= out.error)) { // NaN at first
            out.error = se;
            out.blocks = b;
        }
    }
    return out;
}

std::size_t mser_start(const std::vector<double>& samples) {
    // MSER-5: the rule on means of batches of five samples, which truncates more reliably than on
    // single samples (White, Cobb & Spratt, Proc. Winter Simulation Conf. 2000).
    constexpr std::size_t kBatch = 5;
    std::vector<double> y(samples.size() / kBatch);
    for (std::size_t b = 0; b < y.size(); ++b) {
        double sum = 0.0;
        for (std::size_t k = 0; k < kBatch; ++k) sum += samples[b * kBatch + k];
        y[b] = sum / kBatch;
    }
    const std::size_t n = y.size();
    if (n < 4) return 0;
    // Suffix sums give every candidate's mean and variance in one pass.
    std::vector<double> s1(n + 1, 0.0), s2(n + 1, 0.0);
    for (std::size_t k = n; k-- > 0;) {
        s1[k] = s1[k + 1] + y[k];
        s2[k] = s2[k + 1] + y[k] * y[k];
    }
    std::size_t best = 0;
    double best_v = std::numeric_limits<double>::infinity();
    for (std::size_t d = 0; d <= n / 2; ++d) {
        const double m = static_cast<double>(n - d);
        const double mean = s1[d] / m;
        const double v = std::max(0.0, s2[d] / m - mean * mean) / m;
        if (v < best_v) {
            best_v = v;
            best = d;
        }
    }
    return best * kBatch;
}

} // namespace gg::analysis
