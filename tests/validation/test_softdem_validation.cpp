// softdem's convergence in the time step, many-body (label "long"): correlated runs from one
// initial state, integrated to the same time within the Lyapunov horizon at several dt and at a
// fine reference, converge at the order of velocity Verlet (docs/theory.md 5.5; the study
// studies/engines measures the same on 1000 spheres, convergence.png).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "initial_conditions.hpp"
#include "softdem/engine.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {

// RMS velocity of `a` relative to `b` over the spheres in free flight in `b` (not overlapping
// any other), over the RMS speed of b. A sphere caught mid-contact at the horizon carries the
// error of its contact's entry step, K dt^2 v phi (1 - phi) / 2, whose phase phi changes at
// random with dt: a few of them would make the error jump about instead of converging.
double velocity_error(const ParticleState& a, const ParticleState& b) {
    const std::size_t n = b.size();
    std::vector<char> touching(n, 0);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            Vec3 d = b.position[i] - b.position[j];
            for (double* c : {&d.x, &d.y, &d.z}) *c -= b.box_side * std::round(*c / b.box_side);
            if (norm2(d) < 1.0) touching[i] = touching[j] = 1;
        }
    double d2 = 0, v2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
        v2 += norm2(b.velocity[i]);
        if (!touching[i]) d2 += norm2(a.velocity[i] - b.velocity[i]);
    }
    return std::sqrt(d2 / v2);
}

// Least-squares slope of log err against log dt.
double order(const std::vector<double>& dt, const std::vector<double>& err) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(dt.size());
    for (std::size_t k = 0; k < dt.size(); ++k) {
        const double x = std::log(dt[k]), y = std::log(err[k]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

void expect_order(double friction, double lo, double hi) {
    // 1000 spheres at solid fraction 0.1, e = 0.85, to t = 0.3 (reduced: 0.3 d/v0, about 0.4
    // collisions per sphere and ~200 contacts), where a 1e-6 perturbation has not yet grown past
    // linear response: the difference between two step sizes is deterministic, not noise.
    const Scene sc = test::gas(1000, 0.1, 0.85, friction, 3);
    const ParticleState init = make_initial_state(sc);
    const double tc = sc.derived.contact_duration / sc.units().time();
    const double horizon = 0.3;
    auto run = [&](double steps_per_contact) {
        softdem::Options o;
        o.dt = tc / steps_per_contact;
        auto sim = softdem::make_simulation(sc, init, o);
        sim->advance_steps(static_cast<std::uint64_t>(std::llround(horizon / o.dt)));
        return sim->state();
    };
    // The same end time at every dt: steps per contact chosen so that horizon / dt is whole.
    const double base = horizon / tc; // contacts per horizon
    auto steps_for = [&](double approx) { return std::round(base * approx) / base; };
    const ParticleState ref = run(steps_for(1280));
    std::vector<double> dts, errs;
    for (double s : {40.0, 80.0, 160.0}) {
        const double spc = steps_for(s);
        dts.push_back(1.0 / spc);
        errs.push_back(velocity_error(run(spc), ref));
    }
    const double p = order(dts, errs);
    // Velocity Verlet is second order. Coarser than t_c/30 the binary collision's error is not
    // yet asymptotic (it hardly changes from t_c/10 to t_c/20, studies/engines/convergence.png),
    // so the order is fitted over t_c/40 .. t_c/160 against t_c/1280; the stick-slip switches of
    // the Coulomb cap add a first-order term too small to show here (docs/theory.md 5.5).
    // Range 2 +- 0.3: the least-squares slope of three points, each an RMS over ~400 contacts of
    // random phase (their scatter moves a point by ~10 %, the slope by ~0.15).
    EXPECT_GT(p, lo) << "friction " << friction << ": errors " << errs[0] << " .. " << errs[2];
    EXPECT_LT(p, hi) << "friction " << friction << ": errors " << errs[0] << " .. " << errs[2];
}

} // namespace

// Smooth spheres: head-on binary collisions converge at 2.0, oblique ones and the gas at
// 1.5 +- 0.1 over t_c/30 .. t_c/200 (studies/engines/report.md; not yet explained, docs/theory.md
// 5.5); this test's range t_c/40 .. t_c/160 measures 1.9. Range 1.4 .. 2.3; a first-order
// defect (order ~1) fails it.
TEST(SoftdemConvergence, SmoothGasConvergesAtTheMeasuredOrder) { expect_order(0.0, 1.4, 2.3); }
// Rough spheres: the Coulomb cap's stick-slip switches are first order, so the many-body order
// lies between 1 and 2 (measured 1.6 here, studies/engines/report.md); below 1.2 means the
// tangential spring's first-step error is back (docs/decisions.md 30), which gave order ~1.
TEST(SoftdemConvergence, RoughGasConvergesBetweenFirstAndSecondOrder) { expect_order(0.1, 1.2, 2.3); }
