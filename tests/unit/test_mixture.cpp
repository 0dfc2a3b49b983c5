// Mixtures ([[species]], docs/theory.md 11): the theory's formulas against their equal-sphere
// limits and a Monte Carlo collision integral; the scene's species and its refusals; the
// initial state; edmd's loop of unequal spheres against the all-pairs reference, its
// conservation laws, its restart and its renumbering.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

#include <fmt/format.h>

#include "analysis/mixture.hpp"
#include "analysis/theory.hpp"
#include "edmd/engine.hpp"
#include "error.hpp"
#include "initial_conditions.hpp"
#include "observers/observers.hpp"
#include "io/checkpoint.hpp"
#include "reference_edmd.hpp"
#include "rng.hpp"
#include "rules/smooth.hpp"
#include "softdem/engine.hpp"
#include "species.hpp"
#include "test_support.hpp"

using namespace gg;

namespace {

/// A binary mixture scene: n0 spheres of 1 mm and n1 of `ratio` mm, of one material (mass ratio
/// ratio^3) unless `mass1` (kg) is given.
std::string binary(long n0, long n1, double ratio, double phi, double e, const std::string& extra = "",
                   double mass1 = 0.0) {
    std::string mass = mass1 > 0.0 ? fmt::format("mass = {}", mass1) : std::string("density = 2500");
    return fmt::format("[box]\nsolid_fraction = {}\n[contact]\nrestitution = {}\n{}\n"
                       "[[species]]\nname = \"a\"\ncount = {}\ndiameter = 1e-3\ndensity = 2500\n"
                       "[[species]]\nname = \"b\"\ncount = {}\ndiameter = {}\n{}\n",
                       phi, e, extra, n0, n1, ratio * 1e-3, mass);
}

void expect_error(const std::string& toml, std::initializer_list<std::string> fragments) {
    try {
        test::scene(toml);
        FAIL() << "no error for:\n" << toml;
    } catch (const ConfigError& e) {
        const std::string msg = e.what();
        for (const auto& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "message: " << msg << "\nmissing: " << f;
    }
}

// Pair distances over contact distances, the smallest (cell list).
double min_scaled_distance(const ParticleState& st) { return minimum_pair_distance(st); }

} // namespace

// ----------------------------------------------------------------------------------- theory
TEST(MixtureTheory, EqualSpeciesReduceToCarnahanStarlingAndEnskog) {
    // Two "species" of one size and mass: BMCSL is Carnahan-Starling, the pair rates add up to
    // Enskog's, and each species' Garzo-Dufty cooling rate is (w_E/3)(1 - e^2) (theory.md 1.4).
    const double phi = 0.3, n = 6.0 * phi / std::numbers::pi; // sigma = 1
    const std::vector<theory::MixtureSpecies> s{{0.3 * n, 1.0, 1.0}, {0.7 * n, 1.0, 1.0}};
    EXPECT_NEAR(theory::mixture_solid_fraction(s), phi, 1e-15);
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) EXPECT_NEAR(theory::bmcsl_contact(s, i, j), theory::chi_cs(phi), 1e-12);
    EXPECT_NEAR(theory::bmcsl_pressure(s, 1.3) / (n * 1.3), theory::z_cs(phi), 1e-12);
    EXPECT_NEAR(theory::mixture_collision_rate(s, 1.3), theory::enskog_rate(phi, 1.0, 1.0, 1.3), 1e-12);
    const double e = 0.8;
    const std::vector<double> t{1.3, 1.3};
    const double zeta = theory::enskog_rate(phi, 1.0, 1.0, 1.3) * (1.0 - e * e) / 3.0;
    EXPECT_NEAR(theory::mixture_cooling_rate(s, 0, t, e), zeta, 1e-12 * zeta);
    EXPECT_NEAR(theory::mixture_cooling_rate(s, 1, t, e), zeta, 1e-12 * zeta);
    EXPECT_NEAR(theory::hcs_temperature_ratio(s, e), 1.0, 1e-12);
    EXPECT_NEAR(theory::mixture_hcs_cooling_rate(s, e, 1.3), zeta, 1e-12 * zeta);
}

TEST(MixtureTheory, CoolingRateMatchesAMonteCarloCollisionIntegral) {
    // zeta_i from its definition: the energy that species i loses per unit time to collisions
    // with species j, n_i n_j chi sigma^2 int dv1 dv2 f_i f_j int dn Theta(g.n) (g.n) dE_i, over
    // (3/2) n_i T_i, with Maxwellians at unequal temperatures and masses (theory.md 11.3).
    // 2e6 draws: the integral's relative standard error is ~0.3 %; tolerance 5 of them.
    Rng rng(2024, 0);
    const double e = 0.7;
    struct Case { double mi, mj, ti, tj; } cases[] = {{1.0, 8.0, 1.0, 1.6}, {8.0, 1.0, 2.0, 1.0}, {1.0, 3.0, 1.0, 0.5}};
    for (const auto& c : cases) {
        const std::vector<theory::MixtureSpecies> s{{1e-9, 1.0, c.mi}, {1e-6, 1.0, c.mj}}; // dilute: chi ~ 1
        const double mu = c.mj / (c.mi + c.mj);
        const int draws = 2000000;
        double sum = 0.0, sum2 = 0.0;
        for (int k = 0; k < draws; ++k) {
            const Vec3 v1{rng.normal() * std::sqrt(c.ti / c.mi), rng.normal() * std::sqrt(c.ti / c.mi),
                          rng.normal() * std::sqrt(c.ti / c.mi)};
            const Vec3 v2{rng.normal() * std::sqrt(c.tj / c.mj), rng.normal() * std::sqrt(c.tj / c.mj),
                          rng.normal() * std::sqrt(c.tj / c.mj)};
            Vec3 n{rng.normal(), rng.normal(), rng.normal()};
            n *= 1.0 / norm(n);
            const double gn = dot(v1 - v2, n);
            if (gn <= 0.0) continue;
            const double de = 0.5 * c.mi * (-2.0 * mu * (1.0 + e) * gn * dot(v1, n) + mu * mu * (1.0 + e) * (1.0 + e) * gn * gn);
            sum += gn * de;
            sum2 += gn * de * gn * de;
        }
        const double mean = sum / draws, se = std::sqrt((sum2 / draws - mean * mean) / draws);
        const double zeta_mc = -4.0 * std::numbers::pi * mean / (1.5 * c.ti);
        const double rel_se = 4.0 * std::numbers::pi * se / (1.5 * c.ti) / std::abs(zeta_mc);
        const std::vector<double> t{c.ti, c.tj};
        // Per unit n_j chi_01 (the integral above has neither).
        const double zeta = theory::mixture_cooling_rate(s, 0, t, e) / (1e-6 * theory::bmcsl_contact(s, 0, 1));
        EXPECT_NEAR(zeta / zeta_mc, 1.0, 5.0 * rel_se + 1e-8) << c.mi << " " << c.mj << " se " << rel_se;
    }
}

TEST(MixtureTheory, HcsRatioEqualisesTheCoolingRatesAndHeavierIsHotter) {
    // Garzo & Dufty's qualitative results: equal cooling rates at the ratio; the heavier species
    // is the hotter, and more so the more inelastic; equal masses and sizes share one T.
    const double n = 0.1;
    const std::vector<theory::MixtureSpecies> s{{n, 1.0, 1.0}, {n, 2.0, 8.0}};
    double last = 1.0;
    for (double e : {0.95, 0.9, 0.8, 0.7}) {
        const double g = theory::hcs_temperature_ratio(s, e);
        const std::vector<double> t{1.0, g};
        EXPECT_NEAR(theory::mixture_cooling_rate(s, 0, t, e), theory::mixture_cooling_rate(s, 1, t, e),
                    1e-10 * theory::mixture_cooling_rate(s, 0, t, e));
        EXPECT_GT(g, last);
        last = g;
    }
    EXPECT_EQ(theory::hcs_temperature_ratio(s, 1.0), 1.0);
}

// ------------------------------------------------------------------------------------ scene
TEST(MixtureScene, SpeciesDefineTheParticlesAndTheReducedUnits) {
    const Scene s = test::scene(binary(300, 100, 2.0, 0.2, 0.9));
    ASSERT_TRUE(s.is_mixture());
    EXPECT_EQ(s.particles.count, 400);
    EXPECT_EQ(s.particles.diameter, 1e-3);
    EXPECT_NEAR(s.particles.mass, 2500 * std::numbers::pi * 1e-9 / 6.0, 1e-20);
    EXPECT_NEAR(s.species[1].mass / s.species[0].mass, 8.0, 1e-12);
    EXPECT_EQ(s.contact.friction, 0.0); // mixtures default to smooth spheres
    EXPECT_TRUE(s.observers.velocity_distribution); // per species (mixture.cpp)
    EXPECT_FALSE(s.observers.structure);
    // The box holds the species' volume at the solid fraction.
    const double v = (300 + 100 * 8.0) * std::numbers::pi * 1e-9 / 6.0;
    EXPECT_NEAR(std::pow(s.derived.box_side, 3) * 0.2, v, 1e-12 * v);
    const SpeciesTable t = species_table(s);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t.diameter[1], 2.0);
    EXPECT_NEAR(t.mass[1], 8.0, 1e-12);
    EXPECT_EQ(t.of[299], 0);
    EXPECT_EQ(t.of[300], 1);
    EXPECT_EQ(t.pairs(), 3u);
    EXPECT_EQ(t.pair_index(1, 0), 1u);
    EXPECT_EQ(t.pair_index(1, 1), 2u);
    // The resolved scene lists the species again, and parses to the same scene.
    const Scene again = test::scene(s.resolved_toml());
    ASSERT_EQ(again.species.size(), 2u);
    EXPECT_EQ(again.species[1].mass, s.species[1].mass);
    EXPECT_EQ(again.derived.box_side, s.derived.box_side);
    // `check` gives the per-species and per-pair theory.
    const std::string report = s.derived_report();
    for (const char* what : {"species 'b'", "pair 'a'-'b'", "BMCSL", "HCS temperature ratio T_b/T_a"})
        EXPECT_NE(report.find(what), std::string::npos) << what;
}

TEST(MixtureScene, BadSpeciesAreRefusedByName) {
    const std::string a = "[[species]]\ncount = 10\ndiameter = 1e-3\nmass = 1e-6\n";
    expect_error(a, {"[[species]] lists 1 species", "at least 2"});
    expect_error(a + "[[species]]\ncount = 0\ndiameter = 2e-3\nmass = 8e-6\n", {"species[1].count", "[1, 1e8]", "0"});
    expect_error(a + "[[species]]\ncount = 5\nmass = 8e-6\n", {"species[1].diameter", "must be given"});
    expect_error(a + "[[species]]\ncount = 5\ndiameter = -2e-3\nmass = 8e-6\n", {"species[1].diameter", "-0.002"});
    expect_error(a + "[[species]]\ncount = 5\ndiameter = 2e-3\n", {"species[1]", "exactly one of mass"});
    expect_error(a + "[[species]]\ncount = 5\ndiameter = 2e-3\nmass = 8e-6\ndensity = 2500\n",
                 {"species[1]", "exactly one of mass"});
    expect_error(a + a, {"species[0] and species[1]", "same diameter", "merge"});
    expect_error(a + "[[species]]\ncount = 5\ndiameter = 2e-3\nmass = 8e-6\ncolour = 1\n",
                 {"unknown key 'species[1].colour'"});
    expect_error("[[species]]\nname = \"x\"\ncount = 10\ndiameter = 1e-3\nmass = 1e-6\n"
                 "[[species]]\nname = \"x\"\ncount = 5\ndiameter = 2e-3\nmass = 8e-6\n",
                 {"both named 'x'"});
    expect_error("[particles]\ncount = 100\n" + a + "[[species]]\ncount = 5\ndiameter = 2e-3\nmass = 8e-6\n",
                 {"particles.count", "[[species]]", "remove particles.count"});
    expect_error("species = 3\n", {"species must be an array of tables"});
    // What mixtures do not support yet is refused by key, never dropped.
    const std::string two = a + "[[species]]\ncount = 5\ndiameter = 2e-3\nmass = 8e-6\n";
    expect_error("[contact]\nfriction = 0.1\nmodel = \"viscoelastic\"\n" + two, {"contact.model", "viscoelastic", "friction"});
    expect_error("[thermostat]\nkind = \"white_noise\"\n" + two, {"thermostat.kind", "white_noise"});
    expect_error("[observers]\nstructure = true\n" + two, {"observers.structure", "true"});
    expect_error("[observers]\nvelocity_tails = true\n" + two, {"observers.velocity_tails"});
    expect_error("[edmd]\nelastic_below = 0.01\n" + two, {"edmd.elastic_below"});
    // A solid fraction beyond the mixtures' random close packing is refused before anything runs.
    try {
        validate_placement(test::scene(binary(300, 100, 2.0, 0.65, 0.9)));
        ADD_FAILURE() << "phi = 0.65 placed";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("box.solid_fraction = 0.65"), std::string::npos) << e.what();
    }
    // Ten spheres of 1 mm and five of 2 mm at phi 0.4: a box under three large diameters.
    expect_error("[box]\nsolid_fraction = 0.4\n" + two, {"box side", "3 of the largest diameters"});
}

// ---------------------------------------------------------------------------- initial state
TEST(MixtureInitialState, DensePackingsWithoutOverlapInEquipartition) {
    // Size ratio 2 at phi 0.5 and size ratio 4 at phi 0.4 (equal volume of each species).
    struct Case { long n0, n1; double ratio, phi; } cases[] = {{800, 100, 2.0, 0.5}, {1280, 20, 4.0, 0.4}};
    for (const auto& c : cases) {
        const Scene s = test::scene(binary(c.n0, c.n1, c.ratio, c.phi, 0.9));
        const ParticleState st = make_initial_state(s);
        ASSERT_EQ(st.size(), static_cast<std::size_t>(c.n0 + c.n1));
        EXPECT_GE(min_scaled_distance(st), 1.0) << c.ratio << " " << c.phi;
        // Each species: zero momentum and exactly T0 = 1 (initial.exact_energy).
        for (int k = 0; k < 2; ++k) {
            Vec3 p{};
            double e2 = 0.0;
            const long lo = k == 0 ? 0 : c.n0, hi = k == 0 ? c.n0 : c.n0 + c.n1;
            for (long i = lo; i < hi; ++i) {
                p += st.velocity[i] * st.mass[i];
                e2 += st.mass[i] * norm2(st.velocity[i]);
            }
            EXPECT_LT(norm(p), 1e-12 * static_cast<double>(hi - lo));
            EXPECT_NEAR(e2 / (3.0 * static_cast<double>(hi - lo)), 1.0, 1e-12);
        }
    }
}

// ------------------------------------------------------------------------------------- edmd
TEST(MixtureEdmd, CollisionsMatchTheAllPairsReference) {
    // 40 spheres of 1 and 20 of 2 diameters (mass ratio 8) at phi 0.2: the same pairs collide at
    // the same times as in the reference with each pair's contact distance and reduced mass.
    const Scene sc = test::scene(binary(40, 20, 2.0, 0.2, 0.8));
    const ParticleState init = make_initial_state(sc);
    test::ReferenceEdmd<edmd::SmoothRule> ref(init, edmd::SmoothRule{0.8});
    edmd::Options opt;
    opt.rescale_threshold = 0;
    auto sim = edmd::make_simulation(sc, init, opt);
    std::vector<edmd::CollisionRecord> log;
    sim->record_collisions(&log);
    const int collisions = 300;
    sim->advance_collisions(collisions);
    test::expect_same_collisions(log, ref, static_cast<std::size_t>(collisions));
}

TEST(MixtureEdmd, PairRestitutionMatchesTheAllPairsReference) {
    // The same with each pair of species its own e (0.9, 0.6, 0.75), with and without TC.
    const std::string pairs = "[[species_pairs]]\nspecies = [\"a\", \"a\"]\nrestitution = 0.9\n"
                              "[[species_pairs]]\nspecies = [\"a\", \"b\"]\nrestitution = 0.6\n";
    const Scene sc = test::scene(binary(40, 20, 2.0, 0.2, 0.75) + pairs);
    const ParticleState init = make_initial_state(sc);
    test::ReferenceEdmd<edmd::SmoothRule> ref(init, edmd::SmoothRule{0.75});
    std::vector<int> species(60, 0);
    for (int i = 40; i < 60; ++i) species[i] = 1;
    ref.set_pair_restitution(species, {0.9, 0.6, 0.6, 0.75});
    edmd::Options opt;
    opt.rescale_threshold = 0;
    auto sim = edmd::make_simulation(sc, init, opt);
    std::vector<edmd::CollisionRecord> log;
    sim->record_collisions(&log);
    sim->advance_collisions(300);
    test::expect_same_collisions(log, ref, 300);
}

TEST(MixtureEdmd, ElasticMixtureConservesMomentumAndEnergy) {
    const Scene sc = test::scene(binary(500, 200, 3.0, 0.3, 1.0));
    auto sim = edmd::make_simulation(sc, make_initial_state(sc));
    sim->advance_collisions(200000);
    const ParticleState st = sim->state();
    ASSERT_EQ(st.mass.size(), st.size());
    Vec3 p{};
    double e = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i) {
        p += st.velocity[i] * st.mass[i];
        e += 0.5 * st.mass[i] * norm2(st.velocity[i]);
    }
    EXPECT_LT(norm(p), 1e-10);
    EXPECT_NEAR(e, 1.5 * 700.0, 1e-10 * 1.5 * 700.0); // T0 = 1 per species
    EXPECT_GE(min_scaled_distance(st), 1.0 - 1e-9);
}

TEST(MixtureEdmd, SplitRunsEqualContinuousAcrossRescalingsAndRenumbering) {
    // 20000 spheres: the engine renumbers them in cell order (every other window of 10 N
    // collisions; with e = 0.8 a rescaling every ~38 collisions per particle leaves the windows
    // whole), so the sizes and masses must follow the renumbering, also across a restart: a sphere
    // given another's radius would end up overlapping (checked at the end).
    for (const char* extra : {"", "[edmd]\ntc = 1e-6\n"}) {
        const Scene sc = test::scene(binary(16000, 4000, 2.0, 0.2, 0.8, extra + std::string("[initial]\nmelt_sweeps = 5\n")));
        const ParticleState init = make_initial_state(sc);
        edmd::Options o;
        o.rescale_threshold = 1e-2;
        auto continuous = edmd::make_simulation(sc, init, o);
        continuous->advance_collisions(800000);
        auto split = test::run_through_checkpoints([&] { return edmd::make_simulation(sc, init, o); },
                                                   [](auto& s) { s.advance_collisions(200000); }, 4, "mix.ckpt");
        EXPECT_GT(continuous->stats().rescalings, 0u);
        EXPECT_EQ(continuous->stats().events, split->stats().events);
        EXPECT_EQ(continuous->stats().dissipated, split->stats().dissipated);
        const ParticleState a = continuous->state(), b = split->state();
        for (std::size_t i = 0; i < a.size(); ++i)
            for (int d = 0; d < 3; ++d) ASSERT_EQ(a.position[i][d], b.position[i][d]) << i;
        EXPECT_GE(min_scaled_distance(a), 1.0 - 1e-9);
    }
}

TEST(MixtureScene, PairRestitutionDefaultsToTheScalarAndIsCheckedByName) {
    const Scene plain = test::scene(binary(300, 100, 2.0, 0.2, 0.9));
    EXPECT_EQ(plain.pair_restitution, (std::vector<double>{0.9, 0.9, 0.9}));
    const std::string pairs = "[[species_pairs]]\nspecies = [\"b\", \"a\"]\nrestitution = 0.7\n"
                              "[[species_pairs]]\nspecies = [\"b\", \"b\"]\nrestitution = 1\n";
    const Scene s = test::scene(binary(300, 100, 2.0, 0.2, 0.9) + pairs);
    EXPECT_EQ(s.pair_restitution, (std::vector<double>{0.9, 0.7, 1.0}));
    EXPECT_EQ(species_table(s).restitution, s.pair_restitution);
    // The theory takes each pair's e: the ratio differs from the scalar scene's, and the resolved
    // scene keeps the pairs.
    EXPECT_NE(s.derived.temperature_ratio, plain.derived.temperature_ratio);
    EXPECT_EQ(test::scene(s.resolved_toml()).pair_restitution, s.pair_restitution);
    EXPECT_NE(s.derived_report().find("pair 'a'-'b': restitution 0.7"), std::string::npos);
    const std::string base = binary(300, 100, 2.0, 0.2, 0.9);
    expect_error(base + "[[species_pairs]]\nspecies = [\"a\", \"c\"]\nrestitution = 0.7\n",
                 {"species_pairs[0].species", "'c'", "'a', 'b'"});
    expect_error(base + "[[species_pairs]]\nspecies = [\"a\", \"b\"]\nrestitution = 1.5\n",
                 {"species_pairs[0].restitution", "(0, 1]", "1.5"});
    expect_error(base + "[[species_pairs]]\nspecies = [\"a\"]\nrestitution = 0.5\n", {"species_pairs[0].species", "two"});
    expect_error(base + pairs + "[[species_pairs]]\nspecies = [\"a\", \"b\"]\nrestitution = 0.5\n",
                 {"species_pairs[2]", "repeats the pair 'a'-'b'"});
    expect_error(base + "[[species_pairs]]\nspecies = [\"a\", \"b\"]\ncolour = 0.5\n",
                 {"unknown key 'species_pairs[0].colour'"});
    expect_error("[[species_pairs]]\nspecies = [\"a\", \"b\"]\nrestitution = 0.5\n", {"without [[species]]"});
}

TEST(MixtureScene, OverridesChangeOneSpeciesField) {
    const std::string toml = binary(300, 100, 2.0, 0.2, 0.9);
    const Scene s = test::scene(toml, {"species[1].mass=5e-5", "species[0].count=200", "species[1].diameter=3e-3"});
    EXPECT_EQ(s.species[1].mass, 5e-5); // replaces the file's density
    EXPECT_EQ(s.species[1].diameter, 3e-3);
    EXPECT_EQ(s.particles.count, 300);
    ASSERT_EQ(s.overrides.size(), 3u);
    EXPECT_EQ(s.overrides[0].first, "species[1].mass");
    auto refused = [&](const std::string& set, const std::string& fragment) {
        try {
            test::scene(toml, {set});
            ADD_FAILURE() << set;
        } catch (const ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    refused("species[2].mass=1", "has 2 [[species]]");
    refused("species[x].mass=1", "species[K].FIELD");
    refused("species[1].colour=1", "species[K].FIELD");
    refused("species[1].count=-3", "species[1].count");
    try {
        test::scene("[box]\nsolid_fraction = 0.1\n", {"species[0].mass=1"});
        ADD_FAILURE();
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("has 0 [[species]]"), std::string::npos) << e.what();
    }
}

// ---------------------------------------------------------------------------------- softdem
namespace {
double weighted_kinetic(const ParticleState& st) {
    double e = 0;
    for (std::size_t i = 0; i < st.size(); ++i) e += 0.5 * st.mass[i] * norm2(st.velocity[i]);
    return e;
}
} // namespace

TEST(MixtureSoftdem, ElasticMixtureConservesMomentumAndEnergy) {
    // 200 spheres of 1 and 100 of 2 diameters (mass ratio 8) at phi 0.2, e = 1: each pair's
    // Walton-Braun spring (K2 = K1) and the masses conserve momentum exactly and E_kin + E_contact up
    // to velocity Verlet's O(dt^2) error; at 50 steps per shortest contact over 1 time unit d/v0
    // (~240 contacts) that is below 1e-3 (measured: 2e-5).
    const Scene sc = test::scene(binary(200, 100, 2.0, 0.2, 1.0));
    auto sim = softdem::make_simulation(sc, make_initial_state(sc));
    const double e0 = weighted_kinetic(sim->state());
    double worst = 0;
    const auto steps = static_cast<std::uint64_t>(1.0 / sim->time_step());
    for (std::uint64_t k = 0; k < steps; k += 10) {
        sim->advance_steps(10);
        worst = std::max(worst, std::abs(weighted_kinetic(sim->state()) + sim->stats().contact_energy - e0) / e0);
    }
    const ParticleState st = sim->state();
    Vec3 p{};
    for (std::size_t i = 0; i < st.size(); ++i) p += st.velocity[i] * st.mass[i];
    std::printf("softdem mixture: %llu contacts, worst energy error %.3g\n",
                static_cast<unsigned long long>(sim->stats().contacts), worst);
    EXPECT_GT(sim->stats().contacts, 100u);
    EXPECT_LT(norm(p), 1e-11);
    EXPECT_LT(worst, 1e-3);
    EXPECT_GT(minimum_pair_distance(st), 0.9); // soft overlaps stay small
}

TEST(MixtureSoftdem, SplitRunsEqualContinuous) {
    const Scene sc = test::scene(binary(300, 100, 2.0, 0.2, 0.7));
    const ParticleState init = make_initial_state(sc);
    auto continuous = softdem::make_simulation(sc, init);
    continuous->advance_steps(6000);
    auto split = test::run_through_checkpoints([&] { return softdem::make_simulation(sc, init); },
                                               [](auto& s) { s.advance_steps(2000); }, 3, "mix_softdem.ckpt");
    EXPECT_GT(continuous->stats().contacts, 50u);
    EXPECT_EQ(continuous->stats().dissipated, split->stats().dissipated);
    test::expect_same_state(continuous->state(), split->state());
}

// ------------------------------------------------------------------------------- observers
namespace {
struct VectorSink : ObservableSink {
    std::map<std::string, std::vector<double>, std::less<>> vectors, fixeds;
    void scalar(std::string_view, std::int64_t, double, double, std::string_view) override {}
    void vector(std::string_view n, std::int64_t, double, std::span<const double> v, std::string_view) override {
        vectors[std::string(n)].assign(v.begin(), v.end());
    }
    void fixed(std::string_view n, std::span<const double> v, std::string_view) override {
        fixeds[std::string(n)].assign(v.begin(), v.end());
    }
};
} // namespace

TEST(MixtureObservers, PartialPairDistributionsOfAnIdealGasAreOne) {
    // Uniform random positions (an ideal gas, overlaps allowed) of 3000 + 1000 spheres: every partial
    // g_ab(r) is 1 up to Poisson noise. chi^2 over the 3 pairs x 40 bins, each bin's variance twice
    // its ideal count (every sphere is a reference, so each pair is counted from both ends):
    // chi^2/dof has mean 1 and, for 120 terms, a standard deviation of sqrt(2/120) = 0.13;
    // tolerance 1 +- 0.5 (4 of them).
    const Scene sc = test::scene(binary(3000, 1000, 2.0, 0.1, 0.9, "[observers]\npair_range = 4.0\npair_bins = 40\n"));
    const double L = sc.derived.box_side / sc.particles.diameter;
    Rng rng(11, 0);
    std::vector<Vec3> r(4000), v(4000);
    for (auto& x : r) x = {rng.uniform(0.0, L), rng.uniform(0.0, L), rng.uniform(0.0, L)};
    SampleContext c;
    c.position = r;
    c.velocity = v;
    c.box_side = L;
    VectorSink sink;
    observers::make_pair_correlation(sc)->sample(c, sink);
    const auto& g = sink.vectors["pair_distribution_species"];
    ASSERT_EQ(g.size(), 3u * 40u);
    const double width = 4.0 / 40, volume = L * L * L;
    const double n_ref[3][2] = {{3000, 3000}, {3000, 1000}, {1000, 1000}}; // (refs of a, count of b) per pair
    double chi2 = 0;
    for (int p = 0; p < 3; ++p)
        for (int b = 0; b < 40; ++b) {
            const double r0 = b * width, r1 = r0 + width;
            const double shell = 4.0 / 3.0 * std::numbers::pi * (r1 * r1 * r1 - r0 * r0 * r0);
            double ideal = n_ref[p][0] * n_ref[p][1] / volume * shell;
            if (p == 1) ideal *= 2; // both orders pooled
            chi2 += (g[p * 40 + b] - 1.0) * (g[p * 40 + b] - 1.0) * ideal / 2.0;
        }
    std::printf("ideal-gas partial g: chi^2/dof = %.3f\n", chi2 / 120);
    EXPECT_NEAR(chi2 / 120, 1.0, 0.5);
    EXPECT_EQ(sink.vectors["pair_distribution"].size(), 40u);
}

TEST(MixtureObservers, PerSpeciesVelocityDistributionsOfMaxwelliansHaveZeroA2) {
    // Two Maxwellians at one temperature (components of std 1/sqrt(m_k)): each species' a2 is 0 up to
    // its standard error sqrt(8/(3 N_k))... for N_k = 60000 and 20000, 0.007 and 0.012 (4 of them:
    // 0.03, 0.05), and the scaled speed density is the Maxwellian 4 pi c^2 (2 pi)^{-3/2} exp(-c^2/2)
    // (here checked at its peak bins, c = 1.35-1.5: 4 % Poisson error per bin at 20000 spheres, 80 bins
    // over 6, tolerance 15 %).
    const Scene sc = test::scene(binary(60000, 20000, 2.0, 0.05, 0.9, "[observers]\nvelocity_bins = 80\n"));
    const SpeciesTable t = species_table(sc);
    Rng rng(5, 0);
    std::vector<Vec3> v(80000), r(80000);
    for (std::size_t i = 0; i < v.size(); ++i) {
        const double sd = 1.0 / std::sqrt(t.mass[static_cast<std::size_t>(t.of[i])]);
        v[i] = {rng.normal() * sd, rng.normal() * sd, rng.normal() * sd};
    }
    SampleContext c;
    c.velocity = v;
    c.position = r;
    c.box_side = sc.derived.box_side / sc.particles.diameter;
    VectorSink sink;
    observers::make_velocity_distribution(sc)->sample(c, sink);
    const auto& a2 = sink.vectors["sonine_a2_species"];
    ASSERT_EQ(a2.size(), 2u);
    EXPECT_NEAR(a2[0], 0.0, 0.03);
    EXPECT_NEAR(a2[1], 0.0, 0.05);
    const auto& speed = sink.vectors["speed_distribution_species"];
    ASSERT_EQ(speed.size(), 2u * 80u);
    for (int k = 0; k < 2; ++k)
        for (int b = 18; b < 20; ++b) {
            const double c_mid = (b + 0.5) * 6.0 / 80;
            const double maxwell = 4.0 * std::numbers::pi * c_mid * c_mid * std::pow(2.0 * std::numbers::pi, -1.5) *
                                   std::exp(-0.5 * c_mid * c_mid);
            EXPECT_NEAR(speed[k * 80 + b] / maxwell, 1.0, 0.15) << k << " " << b;
        }
}

TEST(MixtureScene, PolydisperseSplitsADistributionIntoClasses) {
    // Lognormal, number mean 1 mm, relative std 0.2, 8 classes of 250: the classes' diameters are the
    // quantiles (k + 1/2)/8, rising; their number mean lies within the discretisation's error of the
    // distribution's (the classes' spread misses the tails: 2 % here) and their relative spread
    // below the distribution's 0.2.
    const std::string poly = "[box]\nsolid_fraction = 0.2\n[polydisperse]\ncount = 2001\nmean_diameter = 1e-3\n"
                             "width = 0.2\nclasses = 8\ndensity = 2500\n";
    const Scene s = test::scene(poly);
    ASSERT_EQ(s.species.size(), 8u);
    EXPECT_EQ(s.particles.count, 2001);
    EXPECT_EQ(s.species[0].count, 251); // the remainder goes to the first classes
    EXPECT_EQ(s.species[7].count, 250);
    double mean = 0, m2 = 0;
    for (std::size_t k = 0; k < 8; ++k) {
        if (k > 0) {
            EXPECT_GT(s.species[k].diameter, s.species[k - 1].diameter);
        }
        EXPECT_NEAR(s.species[k].mass, 2500 * std::numbers::pi * std::pow(s.species[k].diameter, 3) / 6, 1e-18);
        mean += s.species[k].diameter / 8;
        m2 += s.species[k].diameter * s.species[k].diameter / 8;
    }
    EXPECT_NEAR(mean, 1e-3, 0.02e-3);
    const double spread = std::sqrt(m2 - mean * mean) / mean;
    EXPECT_GT(spread, 0.15);
    EXPECT_LT(spread, 0.2);
    // Uniform: d in [0.7, 1.3] mm, class k at 0.7 + 0.6 (k + 1/2)/4 mm; an override reaches the keys.
    const Scene u = test::scene(poly, {"polydisperse.distribution=uniform", "polydisperse.width=0.3",
                                       "polydisperse.classes=4"});
    ASSERT_EQ(u.species.size(), 4u);
    EXPECT_NEAR(u.species[0].diameter, 0.775e-3, 1e-12);
    EXPECT_NEAR(u.species[3].diameter, 1.225e-3, 1e-12);
    // The resolved scene lists the classes as species and parses to the same mixture.
    EXPECT_EQ(test::scene(s.resolved_toml()).species[5].diameter, s.species[5].diameter);
    expect_error(poly + "[[species]]\ncount = 1\ndiameter = 1e-3\nmass = 1e-6\n", {"[polydisperse] and [[species]]"});
    expect_error("[polydisperse]\ncount = 100\nmean_diameter = 1e-3\nwidth = 3\ndensity = 2500\n",
                 {"polydisperse.width", "(0, 2]", "3"});
    expect_error("[polydisperse]\ncount = 100\nmean_diameter = 1e-3\nwidth = 0.2\ndensity = 2500\nclasses = 40\n",
                 {"polydisperse.classes", "[2, 16]"});
    expect_error("[polydisperse]\ncount = 100\nmean_diameter = 1e-3\nwidth = 0.2\ndensity = 2500\ndistribution = \"gauss\"\n",
                 {"polydisperse.distribution", "gauss"});
    expect_error("[polydisperse]\ncount = 100\nwidth = 0.2\ndensity = 2500\n", {"polydisperse.mean_diameter"});
    expect_error("[polydisperse]\ncount = 100\nmean_diameter = 1e-3\nwidth = 0.2\ndensity = 2500\nshape = 1\n",
                 {"unknown key 'polydisperse.shape'"});
    // And it runs: 200 collisions in edmd without overlap.
    const Scene small = test::scene("[box]\nsolid_fraction = 0.3\n[polydisperse]\ncount = 400\nmean_diameter = 1e-3\n"
                                    "width = 0.3\ndensity = 2500\n");
    auto sim = edmd::make_simulation(small, make_initial_state(small));
    sim->advance_collisions(2000);
    EXPECT_GE(minimum_pair_distance(sim->state()), 1.0 - 1e-9);
}
