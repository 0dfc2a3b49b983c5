// Scene parsing, overrides, derived quantities, and one test per validation rule.
#include <gtest/gtest.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "analysis/theory.hpp"
#include "error.hpp"
#include "test_support.hpp"

using gg::ConfigError;
using gg::test::scene;

namespace {

std::string default_scene_path() { return std::string(GG_SOURCE_DIR) + "/studies/scenes/default.toml"; }

// Expects a ConfigError whose message contains every fragment.
void expect_error(const std::string& toml, std::initializer_list<std::string> fragments,
                  const std::vector<std::string>& sets = {}) {
    try {
        scene(toml, sets);
        FAIL() << "no error for:\n" << toml;
    } catch (const ConfigError& e) {
        const std::string msg = e.what();
        for (const auto& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "message: " << msg << "\nmissing: " << f;
    }
}

} // namespace

TEST(Scene, DefaultSceneDerivedQuantities) {
    const auto s = gg::load_scene(default_scene_path());
    // Paper: L = 17.365 d for 1000 spheres at phi = 0.1.
    EXPECT_NEAR(s.derived.box_side, 17.365e-3, 5e-7);
    // docs/theory.md 1.6: tau = 12.25 t0 at nu = 0.1, e = 0.85, t0 = d / v0 = 1 ms.
    EXPECT_NEAR(s.derived.haff_tau / 1e-3, 12.25, 0.01);
    // docs/theory.md 2.2: omega_E t0 = 1.76454 at nu = 0.1.
    EXPECT_NEAR(s.derived.enskog_rate * 1e-3, 1.76454, 1e-4);
    EXPECT_DOUBLE_EQ(s.derived.unloading_stiffness, s.derived.loading_stiffness / (0.85 * 0.85));
    EXPECT_DOUBLE_EQ(s.derived.time_step, 4e-7);
}

TEST(Scene, DefaultsFilledAndResolvedRoundTrips) {
    const auto s = scene("");
    EXPECT_EQ(s.particles.count, 1000);
    EXPECT_DOUBLE_EQ(s.contact.restitution, 0.85);
    EXPECT_FALSE(s.softdem.dt.has_value());
    EXPECT_NEAR(s.derived.time_step, s.derived.contact_duration / 50, 1e-20);
    // The resolved scene is itself a valid scene that resolves to the same text.
    const auto again = scene(s.resolved_toml());
    EXPECT_EQ(again.resolved_toml(), s.resolved_toml());
}

TEST(Scene, OverridesByDottedKey) {
    const auto s = scene("[contact]\nrestitution = 0.5\n",
                         {"contact.restitution=0.97", "particles.count=64", "output.file=run.h5",
                          "observers.pressure=false"});
    EXPECT_DOUBLE_EQ(s.contact.restitution, 0.97);
    EXPECT_EQ(s.particles.count, 64);
    EXPECT_EQ(s.output.file, "run.h5");
    EXPECT_FALSE(s.observers.pressure);
    ASSERT_EQ(s.overrides.size(), 4u);
}

TEST(Scene, StopConditionPrecedence) {
    EXPECT_NE(scene("").stop_description().find("run.duration"), std::string::npos);
    EXPECT_NE(scene("[run]\nenergy_ratio = 1e-20\n").stop_description().find("ignored"), std::string::npos);
}

TEST(SceneValidation, RestitutionOutOfRange) {
    expect_error("[contact]\nrestitution = 1.5\n", {"contact.restitution", "1.5", "(0.0, 1.0]"});
    expect_error("[contact]\nrestitution = 0\n", {"contact.restitution", "(0.0, 1.0]"});
}
TEST(SceneValidation, CorrelationMeshIsAPowerOfTwo) {
    expect_error("[observers]\ncorrelation_mesh = 48\n", {"observers.correlation_mesh", "48", "power of two"});
    expect_error("[observers]\ncorrelation_mesh = 2\n", {"observers.correlation_mesh", "2", "from 4 to 256"});
    expect_error("[observers]\ncorrelation_mesh = 512\n", {"observers.correlation_mesh", "512", "[0, 256]"});
    const auto s = gg::parse_scene("[particles]\ncount = 100000\n[observers]\ncorrelations = true\n", "t", {});
    EXPECT_EQ(s.correlation_mesh(), 64); // L = 80.6 diameters: cells of 1.26 d
    EXPECT_EQ(gg::parse_scene("[observers]\ncorrelation_mesh = 32\n", "t", {}).correlation_mesh(), 32);
}
TEST(SceneValidation, ViscoelasticKeys) {
    const std::string ve = "[contact]\nmodel = \"viscoelastic\"\n[viscoelastic]\n";
    expect_error(ve + "dissipation_time = -1e-7\n", {"viscoelastic.dissipation_time", "-1e-07", "> 0.0"});
    expect_error(ve + "young_modulus = 0\n", {"viscoelastic.young_modulus", "> 0.0"});
    expect_error(ve + "poisson_ratio = 0.5\n", {"viscoelastic.poisson_ratio", "0.5", "(-1.0, 0.5)"});
    expect_error(ve + "restitution = 1.5\n", {"viscoelastic.restitution", "1.5"});
    expect_error(ve + "reference_speed = 0\n", {"viscoelastic.reference_speed", "> 0.0"});
    expect_error(ve + "dissipation_time = 1e-7\nrestitution = 0.8\n", {"viscoelastic.dissipation_time",
                                                                        "viscoelastic.restitution", "give one"});
    expect_error(ve + "restitution = 0.001\n", {"viscoelastic.restitution", "0.001", "at least"});
    expect_error("[viscoelastic]\ndissipation_time = 1e-7\n", {"viscoelastic.dissipation_time", "contact.model"});
    expect_error("[contact]\nmodel = \"plastic\"\n", {"contact.model", "plastic", "viscoelastic"});
    // A given A and the restitution it implies at the reference speed are the same scene.
    const auto a = gg::parse_scene(ve + "restitution = 0.8\nreference_speed = 2.0\n", "t", {});
    const auto b = gg::parse_scene(ve + fmt::format("dissipation_time = {:.17g}\n", a.derived.dissipation_time), "t", {});
    EXPECT_NEAR(b.restitution_at(2.0), 0.8, 1e-9);
}
TEST(SceneValidation, ThermostatKeys) {
    const std::string wn = "[contact]\nfriction = 0\n[thermostat]\nkind = \"white_noise\"\n";
    expect_error(wn + "noise = -1\n", {"thermostat.noise", "-1", "> 0.0"});
    expect_error(wn + "velocity_std = 0\n", {"thermostat.velocity_std", "> 0.0"});
    expect_error(wn + "kicks_per_collision = 0\n", {"thermostat.kicks_per_collision", "(0.0, 10000.0]"});
    expect_error(wn + "noise = 10\nvelocity_std = 1\n", {"thermostat.noise", "thermostat.velocity_std", "give one"});
    expect_error(wn + "average_from = 2\n", {"thermostat.average_from", "run.duration"});
    expect_error("[thermostat]\nnoise = 10\n", {"thermostat.noise", "thermostat.kind", "white_noise"});
    expect_error("[thermostat]\nkind = \"brownian\"\n", {"thermostat.kind", "brownian", "white_noise"});
    // Rough spheres are driven on their translations; the theory's steady T_rot/T_tr is b(R) = 0 of
    // Walton's rule (theory.md 10.6). Always sticking (mu = 10) it is Huthmann-Zippelius's constant-
    // beta balance B T_tr = C T_rot, R = B/C (theory.md 3.3; Walton's table to its 2^16-draw accuracy).
    const auto rough = gg::parse_scene("[contact]\nfriction = 0.1\nrestitution = 0.9\ntangential_restitution = 0.33\n"
                                       "[thermostat]\nkind = \"white_noise\"\n", "t", {});
    const gg::theory::WaltonCooling walton(0.9, 0.1, 0.33);
    EXPECT_GT(rough.derived.thermostat_ratio, 0.0);
    EXPECT_NEAR(walton.b(rough.derived.thermostat_ratio), 0.0, 1e-9);
    EXPECT_NEAR(rough.derived.thermostat_temperature, rough.derived.temperature0, 1e-12 * rough.derived.temperature0);
    const auto sticking = gg::theory::rough_cooling(0.1, 0.9, 0.33);
    EXPECT_NEAR(gg::theory::WaltonCooling(0.9, 10.0, 0.33).driven_ratio() / (sticking.B / sticking.C), 1.0, 5e-3);
    expect_error(wn + "[run]\nenergy_ratio = 0.5\n", {"run.energy_ratio", "thermostat"});
    expect_error("[contact]\nfriction = 0\nrestitution = 1\n[thermostat]\nkind = \"white_noise\"\n",
                 {"restitution = 1", "thermostat.noise"});
    expect_error("[contact]\nfriction = 0.1\nmodel = \"viscoelastic\"\n[thermostat]\nkind = \"white_noise\"\n",
                 {"thermostat.kind", "viscoelastic", "contact.friction = 0.1"});
    // Smooth viscoelastic spheres: the noise holds the initial temperature (theory.md 10.7).
    const auto ve = gg::parse_scene("[contact]\nfriction = 0\nmodel = \"viscoelastic\"\n[thermostat]\nkind = "
                                    "\"white_noise\"\n", "t", {});
    EXPECT_NEAR(ve.derived.thermostat_temperature, ve.derived.temperature0, 1e-9 * ve.derived.temperature0);
    // The default noise holds the initial temperature; a given noise gives its steady temperature.
    const auto a = gg::parse_scene(wn, "t", {});
    EXPECT_NEAR(a.derived.thermostat_temperature, a.derived.temperature0, 1e-12 * a.derived.temperature0);
    const auto b = gg::parse_scene(wn + fmt::format("noise = {:.17g}\n", 8.0 * a.derived.thermostat_noise), "t", {});
    EXPECT_NEAR(b.derived.thermostat_temperature, 4.0 * a.derived.temperature0, 1e-9 * a.derived.temperature0)
        << "T ~ D^(2/3)";
}
TEST(SceneValidation, TailsKeys) {
    expect_error("[observers]\ntallies_per_sample = 5\n", {"observers.tallies_per_sample", "observers.velocity_tails"});
    expect_error("[observers]\ntails_from = 0.1\n", {"observers.tails_from", "observers.velocity_tails"});
    const std::string on = "[observers]\nvelocity_tails = true\n";
    expect_error(on + "tallies_per_sample = 0\n", {"observers.tallies_per_sample", "0", "[1, 1000000]"});
    expect_error(on + "tail_range = 0.5\n", {"observers.tail_range", "0.5", "[1.0, 50.0]"});
    expect_error(on + "tails_from = 2\n[run]\nduration = 1\n", {"observers.tails_from", "run.duration", "empty"});
    expect_error(on + "tails_from = -1\n", {"observers.tails_from", "-1"});
    EXPECT_NO_THROW(gg::parse_scene(on + "tallies_per_sample = 10\ntails_from = 0.1\n[run]\nduration = 1\n", "t", {}));
}
TEST(SceneValidation, NegativeFriction) { expect_error("[contact]\nfriction = -0.1\n", {"contact.friction", "-0.1", "[0.0, 10.0]"}); }
TEST(SceneValidation, TangentialRestitution) {
    expect_error("[contact]\ntangential_restitution = 1.2\n", {"contact.tangential_restitution", "1.2"});
}
TEST(SceneValidation, SolidFraction) {
    expect_error("[box]\nsolid_fraction = 0\n", {"box.solid_fraction", "(0.0, 0.7]"});
    expect_error("[box]\nsolid_fraction = 0.75\n", {"box.solid_fraction", "0.75"});
}
TEST(SceneValidation, CountBelowTwo) { expect_error("[particles]\ncount = 1\n", {"particles.count", "1", "[2, 100000000]"}); }
TEST(SceneValidation, CountNotInteger) { expect_error("[particles]\ncount = 10.5\n", {"particles.count", "an integer", "10.5"}); }
TEST(SceneValidation, NonPositiveDiameterMassDuration) {
    expect_error("[particles]\ndiameter = 0.0\n", {"particles.diameter", "> 0.0"});
    expect_error("[particles]\nmass = -1.0\n", {"particles.mass", "-1.0"});
    expect_error("[run]\nduration = 0\n", {"run.duration", "> 0.0"});
    expect_error("[initial]\nvelocity_std = 0\n", {"initial.velocity_std"});
}
TEST(SceneValidation, NonPositiveTimeStepAndStiffness) {
    expect_error("[softdem]\ndt = 0\n", {"softdem.dt", "0.0", "> 0.0"});
    expect_error("[softdem]\ndt = -1e-7\n", {"softdem.dt", "-1e-07"});
    expect_error("[softdem]\nloading_stiffness = 0\n", {"softdem.loading_stiffness"});
}
TEST(SceneValidation, WrongType) {
    expect_error("[contact]\nrestitution = \"high\"\n", {"contact.restitution", "a number", "\"high\""});
    expect_error("[observers]\npressure = 1\n", {"observers.pressure", "true or false"});
}
TEST(SceneValidation, UnknownKeySuggestsNearest) {
    expect_error("[contact]\nrestitusion = 0.9\n", {"unknown key", "contact.restitusion", "contact.restitution"});
    expect_error("[contac]\nrestitution = 0.9\n", {"unknown key", "contac"});
}
TEST(SceneValidation, StringChoices) {
    expect_error("[output]\nsampling = \"geometric\"\n", {"output.sampling", "\"log\"", "\"geometric\""});
}
TEST(SceneValidation, EnergyRatioNeedsDissipation) {
    expect_error("[contact]\nrestitution = 1.0\nfriction = 0.0\n[run]\nenergy_ratio = 1e-3\n",
                 {"run.energy_ratio", "restitution", "friction"});
    // Rough spheres dissipate in sliding and sticking contacts even at e = 1 (Walton's rule).
    EXPECT_NO_THROW(gg::parse_scene("[contact]\nrestitution = 1.0\nfriction = 0.1\n[run]\nenergy_ratio = 1e-3\n",
                                    "test"));
}
TEST(SceneValidation, SyntaxErrorNamesLine) { expect_error("[contact\nrestitution = 0.9\n", {"test:1"}); }
TEST(SceneValidation, BadOverride) {
    expect_error("", {"--set", "KEY=VALUE"}, {"contact.restitution"});
    expect_error("", {"unknown key", "contact.restitutio", "contact.restitution"}, {"contact.restitutio=0.9"});
    expect_error("", {"contact.restitution", "1.5"}, {"contact.restitution=1.5"});
}
TEST(SceneValidation, MissingFile) {
    try {
        gg::load_scene("/nonexistent/scene.toml");
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.toml"), std::string::npos);
    }
}

// Keys in range whose products leave the doubles (issue 14): refused with exit 2 and a message
// naming the keys, instead of a crash in an observer or an "ok" run with null energies.
TEST(SceneValidation, ExtremeValuesOutsideDoublePrecisionAreRefused) {
    expect_error("[particles]\ndiameter = 1e300\n", {"derived", "particles.diameter", "1e+300"});
    expect_error("[particles]\ndiameter = 5e-324\n", {"derived", "particles.diameter"});
    expect_error("[initial]\nvelocity_std = 1e300\n", {"derived", "initial.velocity_std"});
    expect_error("[particles]\nmass = 1e-320\n", {"derived", "particles.mass"});
    // Ordinary but unusual scales still pass: hard spheres are scale-free.
    EXPECT_NO_THROW(scene("[particles]\ndiameter = 1e-9\nmass = 1e-24\n[initial]\nvelocity_std = 1e3\n"));
    EXPECT_NO_THROW(scene("[particles]\ndiameter = 1e3\nmass = 1e9\n[initial]\nvelocity_std = 1e-3\n"));
}

// Haff's law: after C collisions per particle E/E0 = exp(-C (1 - e^2)/3) and t ~ tau exp(C (1 - e^2)/6)
// (docs/theory.md). At e = 0.85, C = 20000 gives E/E0 ~ 1e-803: refused with the largest depth
// that fits (about 2.1e3 / (1 - e^2) collisions per particle, ~7000 here).
TEST(SceneValidation, RunsDeeperThanDoublePrecisionAreRefused) {
    expect_error("[contact]\nrestitution = 0.85\nfriction = 0.0\n[run]\ncollisions_per_particle = 20000\n",
                 {"run.collisions_per_particle", "20000", "double precision", "up to about"});
    expect_error("[run]\nenergy_ratio = 1e-300\n", {"run.energy_ratio", "1e-300", "smallest ratio"});
    EXPECT_NO_THROW(scene("[contact]\nrestitution = 0.85\nfriction = 0.0\n[run]\ncollisions_per_particle = 5000\n"));
    EXPECT_NO_THROW(scene("[run]\nenergy_ratio = 1e-200\n"));
    // The number in the message is the limit: one below it is accepted, twice it refused.
    try {
        scene("[contact]\nrestitution = 0.5\nfriction = 0.0\n[run]\ncollisions_per_particle = 1e6\n");
        FAIL();
    } catch (const ConfigError& e) {
        const std::string msg = e.what();
        const auto at = msg.find("up to about ");
        ASSERT_NE(at, std::string::npos) << msg;
        const double limit = std::stod(msg.substr(at + 12));
        EXPECT_GT(limit, 1000.0);
        EXPECT_NO_THROW(scene(fmt::format("[contact]\nrestitution = 0.5\nfriction = 0.0\n[run]\n"
                                          "collisions_per_particle = {}\n", limit - 1)));
        EXPECT_THROW(scene(fmt::format("[contact]\nrestitution = 0.5\nfriction = 0.0\n[run]\n"
                                       "collisions_per_particle = {}\n", 2 * limit)),
                     ConfigError);
    }
}

TEST(SceneValidation, DirectoryIsNotASceneFile) {
    try {
        gg::load_scene(std::filesystem::temp_directory_path().string());
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
    }
}
