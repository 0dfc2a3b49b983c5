#pragma once
// Cooling-law fits shared by the run summary and the studies (docs/theory.md section 7).
#include <cstddef>
#include <vector>

namespace gg::analysis {

struct PowerLawFit {
    double exponent = 0;  // n in E ~ t^-n
    double prefactor = 0; // E(t) ~ prefactor * t^-n
    double t_lo = 0, t_hi = 0;
    std::size_t points = 0;
    double rms_log_residual = 0;
    bool ok() const { return points >= 2; }
};

/// The seed paper's fit: least squares of ln E against ln t over samples with t_lo <= t <= t_hi
/// and E > 0 (samples are used as given; log-spaced samples weight each decade equally).
PowerLawFit fit_power_law(const std::vector<double>& t, const std::vector<double>& energy,
                          double t_lo, double t_hi);

/// Local exponent n_eff = -d ln E / d ln t at each sample (central differences in ln t; the end
/// points one-sided; 0 where undefined, e.g. t = 0).
std::vector<double> local_exponent(const std::vector<double>& t, const std::vector<double>& energy);

struct HaffFit {
    double tau = 0;
    double rms_log_residual = 0;
    std::size_t points = 0;
    /// The data do not decay: the best tau exceeds 100 times the window (E/E0 > ~0.98 at its end),
    /// e.g. an elastic run. Then there is no fit (ok() is false) rather than a tau set by the
    /// edge of the search range.
    bool no_cooling = false;
    bool ok() const { return points >= 2 && tau > 0 && !no_cooling; }
};

/// Fits E/E0 = (1 + t/tau)^-2 with tau free: minimises sum [ln(E/E0) + 2 ln(1 + t/tau)]^2 over
/// samples with 0 < t <= t_hi (golden-section search in ln tau after a coarse scan).
HaffFit fit_haff(const std::vector<double>& t, const std::vector<double>& energy_ratio,
                 double t_hi);

} // namespace gg::analysis
