#pragma once
// The theories' ODE integrations (RK4 along the run's sample times) run after the run and in
// `check`; none may hang a finished run (issue 34: a rough gas at ~6900 collisions per particle, a
// run.duration of 1e120 s or a crafted sample time of 1e300 s spun for ever, deaf to SIGTERM).
// A series gets at most kMaxSteps steps (normal runs take under 1e6: a hundred per collision
// time), a step that no longer moves t (below ulp(t): double precision cannot follow) ends it,
// and so does a stop request (SIGINT/SIGTERM, polled every 4096 steps). What the series did not
// reach is NaN: the theory is not computed there (the output and the summary say null).
#include <cstdint>

#include "signals.hpp"

namespace gg::theory {

class StepBudget {
public:
    static constexpr std::uint64_t kMaxSteps = 10'000'000;
    /// False once the series has ended: the loops test it before they evaluate anything.
    bool open() const { return !closed_; }
    /// True while the series may take a step of h at t; once false, false for good.
    bool allows(double t, double h) {
        ++steps_;
        if (steps_ > kMaxSteps || !(t + h > t) || ((steps_ & 4095) == 0 && stop_requested())) closed_ = true;
        return !closed_;
    }

private:
    std::uint64_t steps_ = 0;
    bool closed_ = false;
};

} // namespace gg::theory
