#pragma once
// When observers sample: t = 0, then log-spaced (or linear) times up to a horizon. The horizon
// is run.duration, or for the other stop conditions the Haff prediction of when they are met
// (times 10). Past the horizon the schedule keeps the same spacing, so a run that goes on longer
// than predicted is still sampled. Times in seconds.
#include <cstddef>

#include "scene.hpp"

namespace gg {

class SampleSchedule {
public:
    explicit SampleSchedule(const Scene& scene);
    SampleSchedule(bool log_spacing, double first, double horizon, std::size_t count);

    /// Sample time number k (k = 0 is t = 0); strictly increasing, unbounded.
    double time(std::size_t k) const;
    double horizon() const { return horizon_; }
    /// The same spacing (first time and ratio, or step) carried on to a new horizon, for a run
    /// resumed with a longer (or shorter) stop condition: samples before the checkpoint keep
    /// their times, and the extension is sampled as densely as the original run.
    SampleSchedule extended_to(double horizon) const;
    std::size_t count() const { return count_; }

private:
    bool log_ = true;
    double first_ = 0.0, horizon_ = 0.0, ratio_ = 1.0, step_ = 0.0;
    std::size_t count_ = 0;
};

} // namespace gg
