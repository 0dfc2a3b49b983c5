#include "sample_schedule.hpp"

#include <algorithm>
#include <cmath>

namespace gg {

namespace {
double horizon_of(const Scene& s) {
    const double tau = s.derived.haff_tau;
    double h = 0.0;
    if (s.run.energy_ratio > 0.0) h = std::max(h, 10.0 * tau * (1.0 / std::sqrt(s.run.energy_ratio) - 1.0));
    if (s.run.collisions_per_particle > 0.0) {
        const double loss = 1.0 - s.contact.restitution * s.contact.restitution;
        const double t = loss > 0.0 ? tau * std::expm1(loss * s.run.collisions_per_particle / 6.0)
                                    : s.run.collisions_per_particle / s.derived.enskog_rate;
        h = std::max(h, 10.0 * t);
    }
    return h > 0.0 ? h : s.run.duration;
}
} // namespace

SampleSchedule::SampleSchedule(const Scene& s)
    : SampleSchedule(s.output.sampling == "log",
                     s.output.first_sample > 0.0 ? s.output.first_sample
                                                 : 0.01 * s.derived.mean_free_time,
                     horizon_of(s), static_cast<std::size_t>(s.output.energy_samples)) {}

SampleSchedule::SampleSchedule(bool log_spacing, double first, double horizon, std::size_t count)
    : log_(log_spacing), first_(first < horizon ? first : 1e-3 * horizon), horizon_(horizon),
      count_(std::max<std::size_t>(count, 2)) {
    // A first sample at or beyond the horizon (a run shorter than a hundredth of a mean free time)
    // would collapse the log spacing; then the log window spans three decades below the horizon.
    // count_ samples in all: t = 0 plus count_ - 1 spaced ones ending at the horizon.
    const double n = static_cast<double>(count_ - 1);
    if (log_) ratio_ = n > 1 ? std::pow(horizon_ / first_, 1.0 / (n - 1.0)) : 1.0;
    step_ = horizon_ / n;
}

SampleSchedule SampleSchedule::extended_to(double horizon) const {
    if (!(horizon > 0.0) || !std::isfinite(horizon)) return *this;
    double m = 0.0; // spaced samples up to the new horizon
    if (log_ && count_ > 2 && ratio_ > 1.0 && horizon > first_)
        m = std::ceil(std::log(horizon / first_) / std::log(ratio_)) + 1.0;
    else if (!log_ && step_ > 0.0)
        m = std::ceil(horizon / step_);
    else
        return SampleSchedule(log_, first_, horizon, count_);
    SampleSchedule s = *this;
    s.horizon_ = horizon;
    s.count_ = static_cast<std::size_t>(std::clamp(m, 2.0, 1e12)) + 1;
    return s;
}

double SampleSchedule::time(std::size_t k) const {
    if (k == 0) return 0.0;
    if (k == count_ - 1) return horizon_; // exact end of the planned window
    if (!log_) return step_ * static_cast<double>(k);
    if (count_ == 2) return horizon_ * std::pow(2.0, static_cast<double>(k - 1));
    return first_ * std::pow(ratio_, static_cast<double>(k - 1));
}

} // namespace gg
