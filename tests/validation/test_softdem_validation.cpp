// softdem's convergence in the time step, many-body (label "long"): correlated runs from one
// initial state, integrated to the same time within the Lyapunov horizon at several dt and at a
// fine reference, converge at the order of velocity Verlet (docs/theory.md 5.5; the study
// studies/engines measures the same on 1000 spheres, convergence.png).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <array>
#include <numbers>
#include <vector>

#include <fmt/format.h>

#include "analysis/cooling_theory.hpp"
#include "analysis/shear_flow.hpp"
#include "analysis/steady.hpp"
#include "edmd/engine.hpp"
#include "initial_conditions.hpp"
#include "softdem/engine.hpp"
#include "softdem/impact.hpp"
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
    // Eight initial states (seeds); seed s runs at n + 2 (s - 1/2)/8 steps per contact, so that
    // where the contacts' ends fall within a step is averaged over as well as their starts (at a
    // whole number of steps per contact head-on contacts end at the phase they began, and the
    // measured order came out 1.6 instead of 2, docs/theory.md 5.5); each error is scaled back to
    // the nominal n by (n_s / n)^2.
    constexpr int kSeeds = 8;
    const double horizon = 0.3;
    std::vector<double> log_err(3, 0.0);
    const std::vector<double> nominal{40.0, 80.0, 160.0};
    for (int seed = 1; seed <= kSeeds; ++seed) {
        const Scene sc = test::gas(1000, 0.1, 0.85, friction, static_cast<unsigned>(seed));
        const ParticleState init = make_initial_state(sc);
        const double tc = sc.derived.contact_duration / sc.units().time();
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
        for (std::size_t k = 0; k < nominal.size(); ++k) {
            const double spc = steps_for(nominal[k] + 2.0 * (seed - 0.5) / kSeeds);
            const double scale = (spc / nominal[k]) * (spc / nominal[k]);
            log_err[k] += std::log(scale * velocity_error(run(spc), ref)) / kSeeds;
        }
    }
    std::vector<double> dts, errs;
    for (std::size_t k = 0; k < nominal.size(); ++k) {
        dts.push_back(1.0 / nominal[k]);
        errs.push_back(std::exp(log_err[k])); // geometric mean over the seeds
    }
    const double p = order(dts, errs);
    std::printf("friction %g: observed order %.3f (errors %.3g, %.3g, %.3g at t_c/40, /80, /160)\n", friction, p,
                errs[0], errs[1], errs[2]);
    // Velocity Verlet is second order. Coarser than t_c/30 the binary collision's error is not
    // yet asymptotic, so the order is fitted over t_c/40 .. t_c/160 against t_c/1280. The
    // geometric mean: one sphere whose error a near-grazing collision amplified can dominate a
    // seed's RMS, and the spread of log error over seeds is ~0.3-0.8 (measured on the study's
    // 16 seeds), so eight seeds place each point within ~20 % and the slope of three points
    // within ~0.15: range 2 +- 0.3. Both first-order defects found (docs/decisions.md 30, 32)
    // brought the rough gas to 1.3-1.8 over this range.
    EXPECT_GT(p, lo) << "friction " << friction << ": errors " << errs[0] << " .. " << errs[2];
    EXPECT_LT(p, hi) << "friction " << friction << ": errors " << errs[0] << " .. " << errs[2];
}

} // namespace

// Smooth spheres: every collision is second order once its phases are averaged (the study
// measures 1.9-2.0 on 1000 spheres, studies/engines/report.md).
TEST(SoftdemConvergence, SmoothGasConvergesAtSecondOrder) { expect_order(0.0, 1.7, 2.3); }
// Rough spheres: the same, with the tangential spring integrated at second order as well
// (slip taken at mid-step, sliding springs turned by the midpoint rule, docs/decisions.md 32).
TEST(SoftdemConvergence, RoughGasConvergesAtSecondOrder) { expect_order(0.1, 1.7, 2.3); }

// Viscoelastic spheres in both engines (docs/theory.md 9): the same scene from the same initial
// states cools on the same time scale. Each run's energy is fitted by the theory's curve with its
// time stretched by a factor s (ln E(t) against ln E_theory(s t), least squares over 24 log-spaced
// times to 4 Haff times, E/E0 down to ~0.04): s_softdem / s_edmd paired by initial state, over 4
// states of 500 spheres. Tolerance: 4 standard errors of the paired mean, plus the soft contact's
// own bias on the cooling rate, 0.6 % at the default stiffness (docs/theory.md 5.6).
TEST(ViscoelasticEngines, SameSceneCoolsOnTheSameTimeScale) {
    std::vector<double> ratio;
    for (int seed = 1; seed <= 4; ++seed) {
        const auto sc = test::scene(fmt::format("[particles]\ncount = 500\n[box]\nsolid_fraction = 0.1\n[contact]\n"
                                                "friction = 0\nrestitution = 0.85\nmodel = \"viscoelastic\"\n"
                                                "[initial]\nseed = {}\n", seed));
        const auto th = analysis::cooling_theory(sc);
        const double unit_t = sc.units().time();
        std::vector<double> times;
        for (int k = 0; k < 24; ++k) times.push_back(4.0 * th.tau * std::pow(100.0, (k - 23) / 23.0));
        // The theory on a fine grid, to be read at stretched times.
        std::vector<double> grid;
        for (int k = 0; k <= 400; ++k) grid.push_back(8.0 * th.tau * std::pow(1e4, (k - 400) / 400.0));
        const auto curve = th.energies(grid);
        auto ln_theory = [&](double t) {
            const auto it = std::lower_bound(grid.begin(), grid.end(), t);
            const std::size_t j = std::clamp<std::size_t>(static_cast<std::size_t>(it - grid.begin()), 1, grid.size() - 1);
            const double f = (std::log(t) - std::log(grid[j - 1])) / (std::log(grid[j]) - std::log(grid[j - 1]));
            return (1 - f) * std::log(curve[j - 1].first) + f * std::log(curve[j].first) - std::log(curve[0].first);
        };
        auto stretch = [&](const std::vector<double>& ln_e) {
            double best = 1, best_r = 1e300;
            for (double s = 0.8; s < 1.2; s += 1e-4) {
                double r = 0;
                for (std::size_t k = 0; k < times.size(); ++k) r += std::pow(ln_e[k] - ln_theory(s * times[k]), 2);
                if (r < best_r) best_r = r, best = s;
            }
            return best;
        };
        const auto init = make_initial_state(sc);
        std::vector<double> le, ls;
        auto hard = edmd::make_simulation(sc, init);
        const double e0 = hard->state().translational_energy();
        for (double t : times) {
            hard->advance_to(t / unit_t);
            le.push_back(std::log(hard->state().translational_energy() / e0));
        }
        auto soft = softdem::make_simulation(sc, init);
        const double dt = soft->time_step();
        for (double t : times) {
            const double target = t / unit_t;
            const auto steps = static_cast<std::uint64_t>(std::max(0.0, std::round((target - soft->time()) / dt)));
            if (steps > 0) soft->advance_steps(steps);
            ls.push_back(std::log(soft->state().translational_energy() / e0));
        }
        const double sh = stretch(le), ss = stretch(ls);
        std::printf("seed %d: time-scale factor against the theory: edmd %.4f, softdem %.4f\n", seed, sh, ss);
        ratio.push_back(ss / sh);
    }
    double mean = 0, var = 0;
    for (double r : ratio) mean += r / ratio.size();
    for (double r : ratio) var += (r - mean) * (r - mean) / (ratio.size() - 1);
    const double se = std::sqrt(var / ratio.size());
    std::printf("s_softdem / s_edmd = %.4f +- %.4f\n", mean, se);
    EXPECT_NEAR(mean, 1.0, 4 * se + 0.006);
}

// The white-noise driven steady state in both engines (docs/theory.md 10): the same scene (N = 1000,
// phi = 0.1, e = 0.9, 0.2 s, from the steady temperature) reaches the same steady temperature.
// edmd kicks random pairs, softdem every sphere at once (the step's mean removed); both inject
// 2 m D per sphere. Means over 0.02-0.2 s with block-averaging errors. Tolerance: 4 combined
// standard errors plus 2 % for the soft contacts and the two kick schemes (studies/driven: softdem
// over edmd 0.994-1.006 from e = 0.3 to 0.95 at t_c w_E = 0.0055; theory.md 10.4).
TEST(DrivenEngines, SameSteadyTemperature) {
    const auto sc = test::scene("[particles]\ncount = 1000\n[box]\nsolid_fraction = 0.1\n[contact]\nfriction = 0\n"
                                "restitution = 0.9\n[thermostat]\nkind = \"white_noise\"\n[initial]\nseed = 3\n");
    const double unit_t = sc.units().time();
    const auto init = make_initial_state(sc);
    std::vector<double> t, th, ts;
    auto hard = edmd::make_simulation(sc, init);
    auto soft = softdem::make_simulation(sc, init);
    const double dt = soft->time_step();
    for (int k = 1; k <= 400; ++k) {
        const double tk = 0.2 * k / 400;
        hard->advance_to(tk / unit_t);
        const auto steps = static_cast<std::uint64_t>(std::max(0.0, std::round((tk / unit_t - soft->time()) / dt)));
        if (steps > 0) soft->advance_steps(steps);
        t.push_back(tk);
        th.push_back(hard->state().translational_energy());
        ts.push_back(soft->state().translational_energy());
    }
    const auto a = analysis::steady_mean(t, th, 0.02), b = analysis::steady_mean(t, ts, 0.02);
    const double ratio = b.mean / a.mean;
    const double err = ratio * std::hypot(a.error / a.mean, b.error / b.mean);
    std::printf("steady E_tr: softdem/edmd = %.4f +- %.4f (edmd/theory %.4f)\n", ratio, err,
                a.mean / (1.5 * 1000 * sc.derived.thermostat_temperature / sc.derived.temperature0));
    EXPECT_NEAR(ratio, 1.0, 4 * err + 0.02);
    EXPECT_GT(soft->injected_energy(), 0.0);
}


namespace {
// T_1/T_0 of a mixture's state, T_k = m_k <|v - U|^2>_k / 3 (both engines' states carry each
// sphere's mass).
// With spins, also each species' T_rot/T_tr (I = m d^2/10): {T_1/T_0, T_rot,0/T_0, T_rot,1/T_1}.
std::array<double, 3> species_ratios(const ParticleState& st, long n0) {
    Vec3 p{};
    double m = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
        p += st.velocity[i] * st.mass[i];
        m += st.mass[i];
    }
    const Vec3 u = p * (1.0 / m);
    const bool spins = st.angular_velocity.size() == st.size();
    double t[2] = {0, 0}, r[2] = {0, 0};
    for (std::size_t i = 0; i < st.size(); ++i) {
        const int k = static_cast<long>(i) < n0 ? 0 : 1;
        t[k] += st.mass[i] * norm2(st.velocity[i] - u);
        if (spins) r[k] += 0.1 * st.mass[i] * st.diameter[i] * st.diameter[i] * norm2(st.angular_velocity[i]);
    }
    const double n1 = static_cast<double>(st.size() - static_cast<std::size_t>(n0)), nn0 = static_cast<double>(n0);
    return {(t[1] / n1) / (t[0] / nn0), r[0] / t[0], r[1] / t[1]};
}
double kinetic(const ParticleState& st) {
    double e = 0;
    for (std::size_t i = 0; i < st.size(); ++i) e += 0.5 * st.mass[i] * norm2(st.velocity[i]);
    return e;
}
/// The bidisperse gas of issue 17 (size ratio 2, mass ratio 8, 500 + 500 spheres, phi = 0.05) with the
/// given [contact] keys, in both engines from one initial state per seed (1-3), sampled `samples`
/// times up to t_end (s): per seed, each engine's mean species_ratios() over the samples from `from`
/// (s) on, and softdem's kinetic energy over edmd's at t_end.
struct EngineRuns {
    std::vector<std::array<double, 3>> hard, soft;
    std::vector<double> energy;
    std::vector<Scene> scenes;
};
EngineRuns mixture_engines(const std::string& contact, double t_end, int samples, double from) {
    EngineRuns out;
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const auto sc = test::scene(fmt::format(
            "[box]\nsolid_fraction = 0.05\n[contact]\n{}[initial]\nseed = {}\n"
            "[[species]]\nname = \"small\"\ncount = 500\ndiameter = 1e-3\ndensity = 2500\n"
            "[[species]]\nname = \"large\"\ncount = 500\ndiameter = 2e-3\ndensity = 2500\n", contact, seed));
        const double unit_t = sc.units().time();
        const auto init = make_initial_state(sc);
        auto hard = edmd::make_simulation(sc, init);
        auto soft = softdem::make_simulation(sc, init);
        const double dt = soft->time_step();
        std::array<double, 3> h{}, so{};
        int k = 0;
        for (int s = 1; s <= samples; ++s) {
            const double tk = t_end * s / samples;
            hard->advance_to(tk / unit_t);
            const auto steps = static_cast<std::uint64_t>(std::max(0.0, std::round((tk / unit_t - soft->time()) / dt)));
            if (steps > 0) soft->advance_steps(steps);
            if (tk >= from) {
                const auto a = species_ratios(hard->state(), 500), b = species_ratios(soft->state(), 500);
                for (int q = 0; q < 3; ++q) h[q] += a[q], so[q] += b[q];
                ++k;
            }
        }
        for (int q = 0; q < 3; ++q) h[q] /= k, so[q] /= k;
        out.hard.push_back(h);
        out.soft.push_back(so);
        out.energy.push_back(kinetic(soft->state()) / kinetic(hard->state()));
        out.scenes.push_back(sc);
    }
    return out;
}
/// Mean and standard error of the mean.
std::pair<double, double> mean_se(const std::vector<double>& x) {
    double m = 0, s2 = 0;
    for (double v : x) m += v / static_cast<double>(x.size());
    for (double v : x) s2 += (v - m) * (v - m);
    return {m, std::sqrt(s2 / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()))};
}
} // namespace

// The bidisperse gas of issue 17 (size ratio 2, mass ratio 8, 500 + 500 spheres, e = 0.8) at phi =
// 0.05, cooling in both engines from one initial state for 0.5 s (~35 collisions per particle;
// softdem at dt = t_c/50 of the shortest pair contact, theory.md 11.5): the same energy at the end
// and the same temperature ratio T_large/T_small over 0.15-0.5 s (after ~20 collisions per
// particle, where the ratio has relaxed from 1), three seeds. Tolerances: 4 standard errors of the
// seeds' means (the runs decorrelate within the window) plus the soft contacts' own effect, ~t_c w_E
// (3e-3 here, theory.md 5.6) on the energy, taken as 1 %; for the ratio 1 % besides the errors.
TEST(MixtureEngines, SameCoolingAndTemperatureRatio) {
    const EngineRuns runs = mixture_engines("restitution = 0.8\n", 0.5, 100, 0.15);
    std::vector<double> d_ratio;
    for (std::size_t q = 0; q < runs.energy.size(); ++q) {
        d_ratio.push_back(runs.soft[q][0] / runs.hard[q][0]);
        std::printf("seed %zu: T_large/T_small edmd %.4f softdem %.4f (theory %.4f); E softdem/edmd at 0.5 s %.4f\n", q + 1,
                    runs.hard[q][0], runs.soft[q][0], runs.scenes[q].derived.temperature_ratio, runs.energy[q]);
    }
    const auto& d_energy = runs.energy;
    const auto [r, r_se] = mean_se(d_ratio);
    const auto [e, e_se] = mean_se(d_energy);
    std::printf("softdem/edmd: ratio %.4f +- %.4f, energy %.4f +- %.4f\n", r, r_se, e, e_se);
    EXPECT_NEAR(r, 1.0, 4 * r_se + 0.01);
    EXPECT_NEAR(e, 1.0, 4 * e_se + 0.01);
}

// The rough bidisperse gas (theory.md 11.6): the same scene with mu = 10 in both engines from one
// initial state for 0.35 s, three seeds. softdem's Cundall-Strack spring sticks with its own
// tangential restitution, the same for every pair of species (k_t = (2/7) K1_ij against the
// tangential mass (2/7) m_ij: one frequency ratio for all pairs), which `softdem impact` gives; edmd's
// Walton rule is given that beta0 (the equal-sphere impact at 45 degrees). Compared over 0.1-0.35 s
// (from ~15 collisions per particle): T_large/T_small and each species' T_rot/T_tr. Tolerances: 4
// standard errors of the seeds' means plus 2 %: the spring's beta falls by 3 % from 45 to 85 degrees
// (`softdem impact`: 0.952 to 0.924), where edmd keeps beta0, and the soft contacts' own effect,
// ~t_c w_E ~ 3e-3.
TEST(MixtureEngines, RoughSameTemperaturesAndSpins) {
    const Scene equal = test::scene("[contact]\nrestitution = 0.8\nfriction = 10\n[particles]\ncount = 1000\n");
    const double beta = softdem::impact_model(equal, std::numbers::pi / 4).beta;
    const EngineRuns runs =
        mixture_engines(fmt::format("restitution = 0.8\nfriction = 10\ntangential_restitution = {}\n", beta), 0.35, 70, 0.1);
    std::vector<double> d_tr, d_rs, d_rl;
    for (std::size_t q = 0; q < runs.energy.size(); ++q) {
        const auto &h = runs.hard[q], &s = runs.soft[q];
        d_tr.push_back(s[0] / h[0]);
        d_rs.push_back(s[1] / h[1]);
        d_rl.push_back(s[2] / h[2]);
        const Scene& sc = runs.scenes[q];
        std::printf("seed %zu (beta0 = %.4f): T_l/T_s edmd %.4f softdem %.4f (theory %.4f); T_rot/T_tr small %.4f %.4f "
                    "(%.4f), large %.4f %.4f (%.4f)\n", q + 1, beta, h[0], s[0], sc.derived.temperature_ratio, h[1], s[1],
                    sc.derived.rotation_ratio[0], h[2], s[2], sc.derived.rotation_ratio[1]);
    }
    for (const auto& [name, d] : {std::pair{"T_l/T_s", &d_tr}, std::pair{"R_small", &d_rs}, std::pair{"R_large", &d_rl}}) {
        const auto [m, se] = mean_se(*d);
        std::printf("softdem/edmd %s: %.4f +- %.4f\n", name, m, se);
        EXPECT_NEAR(m, 1.0, 4 * se + 0.02) << name;
    }
}

// The viscoelastic bidisperse gas (theory.md 11.7): the same scene with contact.model = "viscoelastic"
// (each pair's Hertz contact and e(g_n): e = 0.8 for the small pair at the reference speed, 0.83 and
// 0.89 for the unlike and the large pair) in both engines from one initial state for 0.3 s (~30
// collisions per particle), three seeds: the energy at 0.3 s, tolerance 4 standard errors of the
// seeds' mean plus 1 % (the soft contacts' own effect, ~t_c w_E, as for the constant-e gas above).
// T_large/T_small over 0.1-0.3 s is printed, not asserted: three seeds do not measure its error. The
// runs are not paired beyond a few collisions (chaos): when this test was written softdem's three
// ratios sat 2.2 % above edmd's with a scatter of only 0.3 %, yet the same runs at half the step
// moved by up to 9 % each and came to 1.355 against edmd's 1.356 (docs/theory.md 11.7); the
// constant-e version of this protocol scatters by +-3 %. Every pair's head-on restitution agrees
// between the engines and with e(q) (tests/unit/test_rough_mixture.cpp).
TEST(MixtureEngines, ViscoelasticSameCoolingAndTemperatureRatio) {
    const EngineRuns runs = mixture_engines("model = \"viscoelastic\"\nrestitution = 0.8\n", 0.3, 60, 0.1);
    std::vector<double> d_ratio;
    for (std::size_t q = 0; q < runs.energy.size(); ++q) {
        d_ratio.push_back(runs.soft[q][0] / runs.hard[q][0]);
        std::printf("seed %zu: T_large/T_small edmd %.4f softdem %.4f; E softdem/edmd at 0.3 s %.4f\n", q + 1,
                    runs.hard[q][0], runs.soft[q][0], runs.energy[q]);
    }
    const auto& d_energy = runs.energy;
    const auto [r, r_se] = mean_se(d_ratio);
    const auto [e, e_se] = mean_se(d_energy);
    std::printf("viscoelastic softdem/edmd: ratio %.4f +- %.4f (not asserted, see above), energy %.4f +- %.4f\n", r, r_se,
                e, e_se);
    EXPECT_NEAR(e, 1.0, 4 * e_se + 0.01);
}

namespace {
/// The peculiar temperature m <|v - gamma (y - L/2) x - U|^2>/3 of a sheared state (reduced).
double peculiar_temperature(const ParticleState& st, double rate) {
    const double half = 0.5 * st.box_side;
    Vec3 mean{};
    std::vector<Vec3> c(st.size());
    for (std::size_t i = 0; i < st.size(); ++i) {
        c[i] = st.velocity[i];
        c[i].x -= rate * (st.position[i].y - half);
        mean += c[i];
    }
    mean *= 1.0 / static_cast<double>(st.size());
    double sum = 0;
    for (const auto& v : c) sum += norm2(v - mean);
    return sum / (3.0 * static_cast<double>(st.size()));
}
} // namespace

// Uniform shear flow (docs/theory.md 12): N = 1000 smooth spheres, phi = 0.1, e = 0.9, sheared at the
// rate where the Enskog-Grad theory puts the steady T at T0 (reduced rate 1/sqrt(T*)), from one
// initial state per seed in both engines (softdem at dt = t_c/50), ~500 collisions per particle:
// both reach the same steady temperature, averaged over 0.1-0.4 s and over 3 seeds. Tolerance: 3
// standard errors of the difference of the seed means (the seed-to-seed scatter, ~1 % per run:
// theory.md 12.3) plus 1 % for the soft contacts (t_c times the collision rate is 0.006 here: the
// time the soft spheres spend in contact, by which their collision rate and so their cooling
// differ from hard spheres'; theory.md 5.6). Measured: edmd 6.264 +- 0.048, softdem 6.242 +- 0.021.
TEST(ShearEngines, SameSteadyTemperature) {
    std::vector<double> hard, soft;
    const double t_star = analysis::usf_enskog_grad(0.1, 0.9).temperature;
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const auto sc = test::scene(fmt::format("[box]\nsolid_fraction = 0.1\n[contact]\nrestitution = 0.9\nfriction = 0\n"
                                                "[initial]\nseed = {}\n[shear]\nrate = {}\n",
                                                seed, 1.0 / (1e-3 * std::sqrt(t_star))));
        const double unit_t = sc.units().time(), rate = sc.shear.rate * unit_t;
        const auto init = make_initial_state(sc);
        auto h = edmd::make_simulation(sc, init);
        auto s = softdem::make_simulation(sc, init);
        const double dt = s->time_step();
        double th = 0, ts = 0;
        const int samples = 150;
        for (int k = 1; k <= samples; ++k) {
            const double t = (0.1 + 0.3 * k / samples) / unit_t;
            h->advance_to(t);
            const auto steps = static_cast<std::uint64_t>(std::max(0.0, std::round((t - s->time()) / dt)));
            if (steps > 0) s->advance_steps(steps);
            th += peculiar_temperature(h->state(), rate) / (rate * rate) / samples;
            ts += peculiar_temperature(s->state(), rate) / (rate * rate) / samples;
        }
        hard.push_back(th);
        soft.push_back(ts);
    }
    const auto [mh, eh] = mean_se(hard);
    const auto [ms, es] = mean_se(soft);
    std::printf("sheared steady T/(m sigma^2 gamma^2): edmd %.4f +- %.4f, softdem %.4f +- %.4f, Enskog-Grad %.4f\n", mh, eh,
                ms, es, t_star);
    EXPECT_NEAR(ms, mh, 3.0 * std::hypot(eh, es) + 0.01 * mh);
}
