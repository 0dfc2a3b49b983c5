// The high-speed tails of f(c) against van Noije & Ernst (docs/theory.md 10.5), edmd, smooth
// spheres at e = 0.3, N = 1000, phi = 0.02 (shear-stable box), tallied by the tails observer.
// Label "long" (~1 min): it needs ~1e8 speeds per state. studies/tails is the full study (1e9).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analysis/theory.hpp"
#include "edmd/engine.hpp"
#include "initial_conditions.hpp"
#include "observers/observers.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {

struct LastVectors : ObservableSink {
    std::map<std::string, std::vector<double>, std::less<>> vectors, fixeds;
    void scalar(std::string_view, std::int64_t, double, double, std::string_view) override {}
    void vector(std::string_view n, std::int64_t, double, std::span<const double> v, std::string_view) override {
        vectors[std::string(n)].assign(v.begin(), v.end());
    }
    void fixed(std::string_view n, std::span<const double> v, std::string_view) override {
        fixeds[std::string(n)].assign(v.begin(), v.end());
    }
};

Scene tail_scene(bool driven) {
    return test::scene(std::string("[particles]\ncount = 1000\n[box]\nsolid_fraction = 0.02\n[contact]\nfriction = 0\n"
                                   "restitution = 0.3\n[initial]\nseed = 5\n[observers]\nvelocity_tails = true\n"
                                   "tail_range = 6\ntail_bins = 120\n") +
                       (driven ? "[thermostat]\nkind = \"white_noise\"\n" : ""));
}

struct Fit {
    double power, a;
};

// ln f = ln B - A c^p by weighted least squares in ln f (weights: counts), p scanned on a 0.005 grid.
Fit fit_tail(const std::vector<double>& edges, const std::vector<double>& f, const std::vector<double>& counts,
             double lo, double hi, double fixed_power = 0) {
    Fit best{0, 0};
    double best_res = INFINITY;
    for (double p = fixed_power > 0 ? fixed_power : 0.6; p <= (fixed_power > 0 ? fixed_power : 2.2); p += 0.005) {
        double W = 0, X = 0, Y = 0, XX = 0, XY = 0;
        for (std::size_t b = 0; b < f.size(); ++b) {
            const double c = 0.5 * (edges[b] + edges[b + 1]);
            if (c < lo || c > hi || counts[b] < 20) continue;
            const double w = counts[b], x = std::pow(c, p), y = std::log(f[b]);
            W += w, X += w * x, Y += w * y, XX += w * x * x, XY += w * x * y;
        }
        const double slope = (W * XY - X * Y) / (W * XX - X * X), icpt = (Y - slope * X) / W;
        double res = 0;
        for (std::size_t b = 0; b < f.size(); ++b) {
            const double c = 0.5 * (edges[b] + edges[b + 1]);
            if (c < lo || c > hi || counts[b] < 20) continue;
            const double r = std::log(f[b]) - icpt - slope * std::pow(c, p);
            res += counts[b] * r * r;
        }
        if (res < best_res) best_res = res, best = {p, -slope};
    }
    return best;
}

} // namespace

// Cooling: f ~ exp(-A c), driven: f ~ exp(-A c^{3/2}). The forms are asymptotic; over the window
// c = 2.5..4.25 (f from ~1e-4 to ~1e-8) the full study (1e9 speeds) fits the exponent freely as
// p = 1.165 cooling and 1.53 driven, each closer to its own predicted form than to the other's
// (the test's criterion: on its side of p = 1.25, the forms' midpoint), with an error of ~0.02 at
// this test's 1e8 and 3e7 speeds. With p = 1 fixed the cooling A over c = 2.5..5.5 is 4.03 in the
// study against van Noije & Ernst's 4.04; the window moves it by up to 3.5 % (4.17 from c = 3.5),
// the tolerance here (plus 4 standard errors, ~0.5 % at this size).
TEST(VelocityTails, CoolingAndDrivenTailsTakeTheirPredictedForms) {
    for (const bool driven : {false, true}) {
        const auto sc = tail_scene(driven);
        auto obs = observers::make_velocity_tails(sc);
        const double n = 1000;
        auto sim = edmd::make_simulation(sc, make_initial_state(sc));
        SampleContext ctx;
        ctx.box_side = sc.derived.box_side / sc.particles.diameter;
        // Relaxation: 20 collisions per particle (a2 reaches its cooling or driven value in ~10).
        sim->advance_collisions(10000);
        const int tallies = driven ? 30000 : 100000;
        for (int k = 0; k < tallies; ++k) {
            sim->advance_collisions(150); // 0.3 collisions per particle between tallies
            const auto st = sim->state();
            ctx.velocity = st.velocity;
            ctx.position = st.position;
            obs->tally(ctx);
            // The cooling state is scale free (constant e): every 500 collisions per particle
            // the gas continues from its state with the temperature set back to T0, within
            // double precision for ever, as one homogeneous cooling run.
            if (!driven && k % 1600 == 1599) {
                auto s = st;
                const double scale = std::sqrt(1.5 * n / s.translational_energy());
                for (auto& v : s.velocity) v *= scale;
                sim = edmd::make_simulation(sc, s);
            }
        }
        LastVectors sink;
        ctx.final_sample = true;
        obs->sample(ctx, sink); // one more tally, and the histogram written
        const auto& f = sink.vectors["tail_distribution"];
        const auto& counts = sink.vectors["tail_counts"];
        const auto& edges = sink.fixeds["tail_edges"];
        const Fit free = fit_tail(edges, f, counts, 2.5, 4.25);
        std::printf("%s: exponent p = %.3f over c = 2.5..4.25 (form %.1f)\n", driven ? "driven" : "cooling", free.power,
                    driven ? 1.5 : 1.0);
        if (driven) {
            EXPECT_GT(free.power, 1.25) << "the driven tail is not exp(-A c^{3/2})-like";
            EXPECT_LT(free.power, 2.0) << "the driven tail is Gaussian";
        } else {
            EXPECT_LT(free.power, 1.25) << "the cooling tail is not exp(-A c)-like";
            const Fit exp1 = fit_tail(edges, f, counts, 2.5, 5.5, 1.0);
            const double theory = theory::tail_coefficient_cooling(0.3);
            std::printf("cooling: A = %.4f over c = 2.5..5.5 (van Noije & Ernst %.4f)\n", exp1.a, theory);
            EXPECT_NEAR(exp1.a / theory, 1.0, 0.035 + 0.02);
        }
    }
}
