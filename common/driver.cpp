#include "driver.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "analysis/cooling_theory.hpp"
#include "analysis/shear_flow.hpp"
#include "analysis/steady.hpp"
#include "analysis/fits.hpp"
#include "error.hpp"
#include "initial_conditions.hpp"
#include "io/export.hpp"
#include "io/files.hpp"
#include "io/summary.hpp"
#include "signals.hpp"
#include "version.hpp"

namespace gg {

// ---------------------------------------------------------------------------------- Progress

double Progress::elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(double time_s, std::uint64_t count, double energy_ratio, double fraction) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (since < 2.0) return;
    const double rate = static_cast<double>(count - last_count_) / since;
    // ETA = the engine's time per unit of progress times the progress left, plus the measured
    // cost of a sample times the samples left. Samples are timed apart because the first seconds
    // of a large run go to its dense early samples (log-spaced from a hundredth of a mean free
    // time): extrapolating them as engine work overstated a 215 s run as 41,344 s.
    const double sample_wall = sampler_ ? sampler_->wall_seconds() : 0.0;
    const std::size_t taken = sampler_ ? sampler_->taken() : 0;
    if (!started_ && resumed_) { // a resumed run begins part-way: measure from its first update
        first_ = now;
        first_fraction_ = fraction;
        first_sample_wall_ = sample_wall;
        first_samples_ = taken;
    } else if (!started_ && sampler_ && taken > 0) {
        first_ = sampler_->first_taken(); // after the engine's set-up (cells, first predictions)
    }
    started_ = true;
    const double total = std::chrono::duration<double>(now - first_).count();
    std::string eta = "ETA ?";
    const double done = fraction - first_fraction_;
    if (done > 1e-6) {
        const double engine = std::max(0.0, total - (sample_wall - first_sample_wall_)) * (1.0 - fraction) / done;
        const double per_sample = taken > first_samples_ ? (sample_wall - first_sample_wall_) /
                                                               static_cast<double>(taken - first_samples_)
                                                         : 0.0;
        const double left = sampler_ && sampler_->planned() > taken ? static_cast<double>(sampler_->planned() - taken)
                                                                    : 0.0;
        eta = fmt::format("ETA {:.0f} s", engine + per_sample * left);
    }
    fmt::print(stderr, "  t = {:.4g} s  {} = {}  {:.3g} {}/s  {} = {:.3g}  {:.1f}%  {}\n", time_s, unit_, count, rate,
               unit_, energy_label_, energy_ratio, 100.0 * fraction, eta);
    last_ = now;
    last_count_ = count;
    last_fraction_ = fraction;
    printed_ = true;
}

void Progress::done(bool finished) {
    if (!quiet_ && printed_) fmt::print(stderr, "  {} after {:.2f} s\n", finished ? "finished" : "stopped", elapsed());
}

// ----------------------------------------------------------------------------------- Sampler

Sampler::Sampler(const Scene& scene, ObserverSet& observers, H5mdWriter& writer)
    : scene_(scene), observers_(observers), writer_(writer), schedule_(scene), units_(scene.units()) {
    const auto snaps = static_cast<std::size_t>(scene.output.snapshots);
    snapshot_every_ = snaps >= 2 ? std::max<std::size_t>(1, (schedule_.count() - 1) / (snaps - 1)) : 0;
    tallies_ = static_cast<std::size_t>(scene.observers.tallies_per_sample);
    next_ = next_sample_ = units_.to_reduced_time(schedule_.time(0));
}

bool Sampler::take(double time, std::span<const Vec3> position, std::span<const Vec3> velocity,
                   std::span<const Vec3> angular_velocity, std::span<const std::array<std::int32_t, 3>> image,
                   double box_side, const EngineCounters& counters, bool final_sample) {
    SampleContext ctx;
    ctx.step = static_cast<std::int64_t>(counters.events);
    ctx.time = time;
    ctx.position = position;
    ctx.velocity = velocity;
    ctx.angular_velocity = angular_velocity;
    ctx.box_side = box_side;
    ctx.counters = counters;
    ctx.index = index_;
    ctx.interval = index_ == 0 ? 0.0 : ctx.time - last_;
    // The engine's own last sample, or the schedule's last planned one (a run.duration run ends there).
    ctx.final_sample = final_sample || index_ + 1 >= schedule_.count();
    const Timer timing(*this); // engines that time their whole sample make this a no-op
    if (!final_sample && time < next_sample_) { // a tally between two samples
        observers_.tally(ctx);
        ++tally_;
        next_ = tally_time();
        return false;
    }
    if (!took_) {
        took_ = true;
        first_taken_ = std::chrono::steady_clock::now();
    }
    observers_.sample(ctx, writer_);
    const bool snap = scene_.output.snapshots > 0 &&
                      ((index_ == 0) || (snapshot_every_ > 0 && index_ % snapshot_every_ == 0) ||
                       (final_sample && scene_.output.snapshots >= 2));
    if (snap)
        writer_.snapshot(ctx.step, units_.to_si_time(ctx.time), ctx.position, image, ctx.velocity,
                         ctx.angular_velocity);
    last_ = ctx.time;
    ++index_;
    advance_past_last();
    return true;
}

void Sampler::advance_past_last() {
    // Strictly increasing sample times, whatever the schedule's rounding; a schedule that runs
    // out of doubles (a run far past its horizon) has no next sample rather than a loop.
    next_ = units_.to_reduced_time(schedule_.time(index_));
    for (int guard = 0; next_ <= last_ && guard < 1000000; ++guard) next_ = units_.to_reduced_time(schedule_.time(++index_));
    if (!std::isfinite(next_) || next_ <= last_) next_ = std::numeric_limits<double>::infinity();
    next_sample_ = next_;
    tally_ = 1;
    // The first tally of the interval; none before the sample at t = 0 or past the schedule.
    if (tallies_ > 1 && index_ > 0 && std::isfinite(next_sample_)) next_ = tally_time();
}

double Sampler::tally_time() const {
    return tally_ < tallies_ ? last_ + (next_sample_ - last_) * static_cast<double>(tally_) / static_cast<double>(tallies_)
                             : next_sample_;
}

void Sampler::save(CheckpointWriter& w) const {
    w.put("sampler.index", static_cast<std::uint64_t>(index_));
    w.put("sampler.last", last_);
    if (tallies_ > 1) w.put("sampler.tally", static_cast<std::uint64_t>(tally_));
}

void Sampler::load(const CheckpointReader& r) {
    const auto index = r.get<std::uint64_t>("sampler.index");
    last_ = r.get<double>("sampler.last");
    r.require(index <= static_cast<std::uint64_t>(1e12) && std::isfinite(last_) && last_ >= 0.0 &&
                  (index > 0 || last_ == 0.0),
              fmt::format("sampler position out of range (sample {}, t = {})", index, last_));
    index_ = static_cast<std::size_t>(index);
    // The checkpointed run's schedule, carried on to this run's horizon if the stop condition
    // changed (docs/cli.md): samples keep their spacing instead of one sample over the extension.
    const SampleSchedule saved(parse_scene(r.get_string("scene"), r.path()));
    schedule_ = saved.horizon() == schedule_.horizon() ? saved : saved.extended_to(schedule_.horizon());
    snapshot_every_ = scene_.output.snapshots >= 2
                          ? std::max<std::size_t>(1, (saved.count() - 1) / static_cast<std::size_t>(scene_.output.snapshots - 1))
                          : 0;
    if (index_ == 0) {
        next_ = next_sample_ = units_.to_reduced_time(schedule_.time(0));
        return;
    }
    advance_past_last();
    if (tallies_ > 1 && r.has("sampler.tally")) {
        const auto tally = r.get<std::uint64_t>("sampler.tally");
        r.require(tally >= 1 && tally <= tallies_, fmt::format("sampler tally {} out of range (1..{})", tally, tallies_));
        tally_ = static_cast<std::size_t>(tally);
        if (std::isfinite(next_sample_)) next_ = tally_time();
    }
}

// ------------------------------------------------------------------------------ Checkpointer

void Checkpointer::install_signal_handlers() { install_stop_handlers(); }

bool Checkpointer::signalled() { return stop_requested(); }

Checkpointer::Checkpointer(std::string path, double every_reduced, double every_wall_s, std::string_view engine,
                           const Scene& scene, ObserverSet& observers, Sampler& sampler, H5mdWriter& writer,
                           std::string run_id)
    : path_(std::move(path)), every_(every_reduced), every_wall_(every_wall_s), next_(every_reduced),
      engine_(engine), run_id_(std::move(run_id)), scene_(scene), observers_(observers), sampler_(sampler),
      writer_(writer) {}

void Checkpointer::resume_after(double t) {
    if (every_ <= 0) return;
    // The first multiple of the interval after t: O(1) whatever t / every (was a loop adding
    // `every` until it passed t, which took minutes for long runs and never ended for tiny
    // intervals). Where t / every leaves the doubles, the next check is due at once.
    const double k = std::floor(t / every_) + 1.0;
    const double next = k * every_;
    next_ = std::isfinite(next) && next > t ? next : std::nextafter(t, std::numeric_limits<double>::infinity());
}

bool Checkpointer::due(double t) const {
    if (signalled()) return true;
    const bool by_time = every_ > 0 && t >= next_;
    if (!by_time && every_wall_ <= 0) return false;
    // Checkpoints cost at most ~5 % of the run: the next one waits at least twenty times as long
    // as the last one took to write, however small the interval asked for (a run to 1e8 s with
    // --checkpoint-every 10 would otherwise write one every 1024 events).
    const double since = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_wall_).count();
    if (since < 20.0 * last_cost_) return false;
    return by_time || since >= every_wall_;
}

void Checkpointer::write_common(CheckpointWriter& w, double t) {
    w.put_string("engine", engine_);
    w.put_string("scene", scene_.resolved_toml());
    w.put_string("output", writer_.path());
    if (!run_id_.empty()) w.put_string("run_id", run_id_);
    if (!summary_.empty() && summary_ != "-") w.put_string("summary", summary_);
    w.put("time", t);
    sampler_.save(w);
    observers_.save(w);
    writer_.flush();
    writer_.save(w);
    w.commit(path_);
    ++written_;
    resume_after(t);
    last_wall_ = std::chrono::steady_clock::now();
    last_cost_ = std::chrono::duration<double>(last_wall_ - write_start_).count();
    if (signalled())
        throw Interrupted(fmt::format("interrupted by signal {}; checkpoint written to {}", stop_signal(), path_));
}

// ------------------------------------------------------------------------------- the command

namespace {

using Options = RunOptions;

// The scene a run is asked for: a file, or TOML text (the Python module's dict).
Scene load_requested(const Options& o) {
    return o.scene_text.empty() ? load_scene(o.scene, o.sets) : parse_scene(o.scene_text, o.scene_name, o.sets);
}

// key -> value of a resolved scene (comments stripped).
std::map<std::string, std::string> resolved_map(const std::string& toml) {
    std::map<std::string, std::string> m;
    std::string section, line;
    std::istringstream in(toml);
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        if (line[0] == '[') {
            section = line.substr(1, line.find(']') - 1);
            continue;
        }
        const auto eq = line.find(" = ");
        if (eq == std::string::npos) continue;
        std::string value = line.substr(eq + 3);
        if (value.front() != '"') value = value.substr(0, value.find(' '));
        m[section + "." + line.substr(0, eq)] = value;
    }
    return m;
}

// A resumed run may extend its stop condition; everything else must match the checkpoint.
void check_resume_scene(const std::string& saved, const Scene& now, const std::string& ckpt) {
    const auto a = resolved_map(saved), b = resolved_map(now.resolved_toml());
    std::string changed;
    for (const auto& [k, v] : a) {
        if (k.starts_with("run.")) continue;
        const auto it = b.find(k);
        const std::string w = it == b.end() ? "(absent)" : it->second;
        if (w != v) changed += fmt::format("{}{} ({} -> {})", changed.empty() ? "" : ", ", k, v, w);
    }
    if (!changed.empty())
        throw ConfigError(fmt::format("resume: the scene differs from checkpoint '{}' in {}; only run.duration, "
                                      "run.collisions_per_particle and run.energy_ratio may change on resume",
                                      ckpt, changed));
}

// The theory's energies at the run's sample times (J): translational, rotational.
struct TheoryCurves {
    std::vector<double> tr, rot;
};
TheoryCurves theory_curves(const analysis::CoolingTheory& th, const std::vector<double>& t) {
    TheoryCurves c;
    for (const auto& [tr, rot] : th.energies(t)) {
        c.tr.push_back(tr);
        c.rot.push_back(rot);
    }
    return c;
}

// A power law whose rms log residual exceeds this does not describe the data (for reference: the
// HCS at L < L_c fits Haff's law with ~0.02 over many tau; a 10 % wiggle is ~0.1).
constexpr double kPoorFit = 0.1;
// Sheared runs: the profile's chi^2 per layer above which the summary calls it nonlinear.
constexpr double kNonlinearProfile = 4.0;
// The transverse velocity mode at k_min in units of its equipartition value (observers.structure):
// the mean of six |j_k|^2/(N T), a Gamma(6, 1/6) variable in an uncorrelated gas, passes 5 with
// probability 2e-8 per sample. A cooling gas's shear fluctuations at k_min grow as the box nears the
// critical size (the HCS's long-range velocity correlations: van Noije, Ernst, Brito & Orza, PRL 79,
// 411 (1997)): the default scene, just below it (L/L_c = 0.99), peaks at 5.0 over its 187 Haff
// times and stays homogeneous. Past 10 the mode grows rather than fluctuates (issue 33: 0.7 -> 11
// in a rough box at L/L_c = 1.1; here 1.13 reaches 6 in 0.1 s and goes on growing).
constexpr double kLostHomogeneity = 10.0;

// Whether the cooling run stayed homogeneous, as its own transverse mode and the theory's L/L_c say;
// empty when it did (the note goes into the warnings and beside a mixture's temperature ratio).
// `ratio` is L/L_c of the theory's fastest cooling rate.
std::string homogeneity_note(const Scene& scene, const ObserverSet& obs, const analysis::CoolingTheory& theory,
                             double ratio) {
    double peak = 0.0;
    if (const auto* m = obs.transverse_mode_series())
        for (double x : *m) peak = std::max(peak, x);
    if (peak > kLostHomogeneity)
        return fmt::format("the transverse velocity mode at k_min grew to {:.3g} times its equipartition value "
                           "(observables/transverse_velocity_mode; L/L_c = {:.3g}): the shear instability broke the "
                           "homogeneous cooling state that the theory beside the measurements assumes, so measured "
                           "and theory part from there on",
                           peak, ratio);
    if (ratio > 1.0)
        return fmt::format("L/L_c = {:.3g}, L_c from the fastest cooling rate of the theory [{}] (docs/theory.md 6): "
                           "the box is shear-unstable, so the homogeneous cooling state the theory assumes decays once "
                           "the shear mode grows{}",
                           ratio, theory.name,
                           scene.observers.structure ? fmt::format(" (the transverse mode peaked at {:.3g} of "
                                                                   "equipartition in this run)", peak)
                                                     : std::string(" (observers.structure would track it)"));
    return {};
}

// Driven scenes: the steady-state means of the summary, each beside its theory (docs/theory.md 10).
void steady_state(RunSummary& s, const Scene& scene, const ObserverSet& obs, const analysis::CoolingTheory& theory) {
    const auto& t = obs.times();
    const auto* temp = obs.steady_series("temperature_translational");
    if (t.empty() || !temp) return;
    s.steady = true;
    // Rough spheres: the ratio T_rot/T_tr, whose transient (from the initial spins) may outlast T_tr's.
    const auto* rot = scene.rough() ? obs.steady_series("temperature_rotational") : nullptr;
    std::vector<double> ratio;
    if (rot)
        for (std::size_t k = 0; k < temp->size(); ++k) ratio.push_back((*temp)[k] > 0 ? (*rot)[k] / (*temp)[k] : 0.0);
    if (scene.thermostat.average_from) {
        s.steady_from = *scene.thermostat.average_from;
    } else {
        std::size_t start = analysis::mser_start(*temp);
        if (rot) start = std::max(start, analysis::mser_start(ratio));
        s.steady_from = t[start];
        s.steady_from_detected = true;
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    auto fill = [&](RunSummary::SteadyValue& v, std::string_view name, double th) {
        v.theory = th;
        v.mean = v.error = nan;
        if (const auto* y = obs.steady_series(name)) {
            // The collision rate of the first sample is a placeholder (no interval before it).
            const double from = name == "collision_rate" && t.size() > 1 ? std::max(s.steady_from, t[1]) : s.steady_from;
            const auto m = analysis::steady_mean(t, *y, from);
            v.mean = m.mean;
            v.error = m.error;
            if (name == "temperature_translational") s.steady_samples = m.samples;
        }
    };
    fill(s.steady_temperature, "temperature_translational", theory.temperature_steady);
    fill(s.steady_a2, "sonine_a2", theory.a2_steady);
    fill(s.steady_a3, "sonine_a3", nan); // no theory value in this toolkit
    fill(s.steady_collision_rate, "collision_rate", theory.collision_rate_steady);
    fill(s.steady_pressure, "pressure", theory.pressure_steady);
    if (rot) {
        s.steady_rough = true;
        const auto m = analysis::steady_mean(t, ratio, s.steady_from);
        s.steady_ratio = {m.mean, m.error, theory.ratio_asymptotic};
    }
    if (scene.output.sampling == "log")
        s.warnings.push_back("the steady-state means weight samples equally, and output.sampling = \"log\" crowds "
                             "them early in the window: use output.sampling = \"linear\" for time averages");
    // Block errors need blocks long against the temperature's correlation time: 8 blocks of at
    // least 6 of them.
    const double tau_t = theory.correlation_time;
    if (std::isfinite(tau_t) && t.back() - s.steady_from < 50.0 * tau_t)
        s.warnings.push_back(fmt::format(
            "the steady-state window ({:.4g} s) spans {:.3g} correlation times of the temperature (T_s/(3 m D) = "
            "{:.3g} s); below 50 the block-averaged error bars come out too small: run longer",
            t.back() - s.steady_from, (t.back() - s.steady_from) / tau_t, tau_t));
    if (s.steady_samples < 64)
        s.warnings.push_back(fmt::format("the steady-state window holds {} samples (from t = {:.4g} s): too few for "
                                         "block-averaged error bars; run longer or sample more (output.energy_samples)",
                                         s.steady_samples, s.steady_from));
}

// Sheared scenes: the steady-state means of the rheology, beside the theories of theory.md 12.
void shear_state(RunSummary& s, const Scene& scene, const ObserverSet& obs) {
    const auto& t = obs.times();
    const auto* temp = obs.steady_series("temperature_translational");
    if (t.empty() || !temp) return;
    s.sheared = true;
    if (scene.shear.average_from) {
        s.steady_from = *scene.shear.average_from;
    } else {
        s.steady_from = t[analysis::mser_start(*temp)];
        s.steady_from_detected = true;
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double e = scene.contact.restitution, phi = scene.box.solid_fraction, m = scene.particles.mass;
    const double sigma = scene.particles.diameter, g = scene.shear.rate;
    const bool smooth = !scene.rough() && e < 1.0; // the theories are of smooth spheres
    const auto grad = analysis::usf_enskog_grad(phi, e);
    const auto ns = analysis::usf_enskog_ns(phi, e);
    const double n = scene.derived.number_density, t_grad = grad.temperature * m * sigma * sigma * g * g;
    auto fill = [&](RunSummary::SteadyValue& v, std::string_view name, double th) {
        v.theory = smooth ? th : nan;
        v.mean = v.error = nan;
        if (const auto* y = obs.steady_series(name)) {
            // Stresses of the first sample have no interval (NaN).
            const bool stress = name != "temperature_translational" && name != "temperature_scaled" &&
                                name != "profile_chi2";
            const double from = stress && t.size() > 1 ? std::max(s.steady_from, t[1]) : s.steady_from;
            const auto mean = analysis::steady_mean(t, *y, from);
            v.mean = mean.mean;
            v.error = mean.error;
            if (name == "temperature_translational") s.steady_samples = mean.samples;
        }
    };
    s.shear_theory = smooth ? grad.theory : "none (rough spheres or e = 1)";
    s.shear_theory_ns = smooth ? ns.theory : "none (rough spheres or e = 1)";
    fill(s.shear_temperature, "temperature_translational", t_grad);
    fill(s.shear_viscosity, "shear_viscosity", scene.derived.shear_viscosity);
    fill(s.shear_temperature_scaled, "temperature_scaled", grad.temperature);
    fill(s.shear_viscosity_scaled, "viscosity_scaled", grad.viscosity_rate);
    fill(s.shear_n1, "normal_stress_difference_1", grad.n1 * n * t_grad);
    // N2 vanishes at the closure's order (collisional transfer gives the measured N2 at the next): no
    // comparison value. The pressure is the closure's first order in the gradients (theory.md 12.5
    // gives how far off it was measured).
    fill(s.shear_n2, "normal_stress_difference_2", nan);
    fill(s.shear_pressure, "pressure", grad.pressure * n * t_grad);
    s.shear_theory_accuracy = smooth ? analysis::usf_enskog_grad_accuracy() : "";
    fill(s.shear_profile_chi2, "profile_chi2", 1.0);
    s.shear_profile_chi2.theory = 1.0; // a linear profile whatever the spheres
    s.shear_temperature_ns = smooth ? scene.derived.shear_temperature_ns : nan;
    s.shear_viscosity_ns = smooth ? scene.derived.shear_viscosity_ns : nan;
    s.shear_temperature_scaled_ns = smooth ? ns.temperature : nan;
    s.shear_viscosity_scaled_ns = smooth ? ns.viscosity_rate : nan;
    if (scene.output.sampling == "log")
        s.warnings.push_back("the steady-state means weight samples equally, and output.sampling = \"log\" crowds "
                             "them early in the window: use output.sampling = \"linear\" for time averages");
    if (s.steady_samples < 64)
        s.warnings.push_back(fmt::format("the steady-state window holds {} samples (from t = {:.4g} s): too few for "
                                         "block-averaged error bars; run longer or sample more (output.energy_samples)",
                                         s.steady_samples, s.steady_from));
    // A linear profile gives chi^2 per layer ~ 1 (thermal noise; velocity correlations in dense gases
    // raise it a little); kNonlinearProfile is far beyond that (theory.md 12.3).
    if (s.shear_profile_chi2.mean > kNonlinearProfile)
        s.warnings.push_back(fmt::format(
            "the velocity profile is not linear: its chi^2 per layer against the imposed flow is {:.3g} (about 1 for a "
            "linear profile): shear banding or clustering; the box is beyond the uniform shear flow and the theory "
            "does not apply (observables/velocity_profile shows the profile)",
            s.shear_profile_chi2.mean));
}

RunSummary summarize(const Scene& scene, std::string_view engine, const EngineResult& r,
                     const ObserverSet& obs, double wall, const std::string& output,
                     const analysis::CoolingTheory& theory, const TheoryCurves& th) {
    RunSummary s;
    s.engine = engine;
    s.particles = scene.particles.count;
    s.solid_fraction = scene.box.solid_fraction;
    s.restitution = scene.contact.restitution;
    s.friction = scene.contact.friction;
    s.t_end = r.t_end;
    s.events = r.events;
    s.collisions = r.collisions;
    s.collisions_per_particle = 2.0 * static_cast<double>(r.collisions) / static_cast<double>(scene.particles.count);
    s.steps = r.steps;
    s.rescalings = r.rescalings;
    s.wall_seconds = wall;
    s.theory = theory.name;
    s.haff_tau_theory = s.haff_tau_theory_initial = theory.tau;
    s.haff_tau_sonine = theory.rough ? std::numeric_limits<double>::quiet_NaN() : scene.derived.haff_tau_sonine;
    s.cooling_exponent_theory = std::numeric_limits<double>::quiet_NaN();
    s.tails = scene.observers.velocity_tails;
    s.tail_power = theory.tail_power;
    s.tail_coefficient = theory.tail_coefficient;
    s.collisions_per_particle_theory = r.t_end > 0 ? theory.collisions_per_particle({r.t_end}).front() : 0.0;
    s.output = output;
    const auto& t = obs.times();
    const auto& tr = obs.translational();
    const auto& rot = obs.rotational();
    if (!t.empty()) {
        s.energy_initial = tr.front() + rot.front();
        s.translational_energy_final = tr.back();
        s.rotational_energy_final = rot.back();
        s.energy_final = tr.back() + rot.back();
        std::vector<double> total(t.size()), ratio(t.size());
        for (std::size_t k = 0; k < t.size(); ++k) {
            total[k] = tr[k] + rot[k];
            ratio[k] = tr.front() > 0 ? tr[k] / tr.front() : 0.0;
        }
        // The paper's fit: after the first collision time, to the end of the run.
        const double t_lo = scene.derived.mean_free_time;
        s.cooling_exponent = analysis::fit_power_law(t, total, t_lo, t.back());
        s.cooling_exponent_translational = analysis::fit_power_law(t, tr, t_lo, t.back());
        s.haff_fit = analysis::fit_haff(t, ratio, t.back());
        // The same fits of the theory's curves (th: at the same times).
        std::vector<double> th_ratio(t.size()), th_total(t.size());
        for (std::size_t k = 0; k < t.size(); ++k) {
            th_ratio[k] = th.tr[k] / th.tr.front();
            th_total[k] = th.tr[k] + th.rot[k];
        }
        const auto th_fit = analysis::fit_haff(t, th_ratio, t.back());
        s.haff_tau_theory = th_fit.ok() ? th_fit.tau : std::numeric_limits<double>::infinity();
        const auto th_n = analysis::fit_power_law(t, th_total, t_lo, t.back());
        if (th_n.ok()) s.cooling_exponent_theory = th_n.exponent;
        const auto& n = s.cooling_exponent;
        if (const auto* species_ratio = obs.ratio_series(); species_ratio && scene.species.size() == 2) {
            s.mixture = true;
            s.species_ratio_name = "T_" + scene.species[1].name + "/T_" + scene.species[0].name;
            s.mixture_ratio_theory = scene.derived.temperature_ratio;
            s.mixture_theory = scene.rough() ? "Walton's rule per pair of species, Maxwellian T_tr and T_rot per species, "
                                               "BMCSL (docs/theory.md 11.6)"
                               : scene.is_viscoelastic() ? "each pair's e(g_n), Maxwellian per species, BMCSL, the theory's "
                                                           "T_1/T_0 averaged over the same samples (no HCS: e -> 1; "
                                                           "docs/theory.md 11.7)"
                                                         : "Garzo & Dufty 1999, Maxwellian, BMCSL (docs/theory.md 11.3)";
            const auto& coll = obs.collisions_per_particle();
            double sum = 0, sum2 = 0;
            std::size_t k = 0;
            std::vector<double> at;
            for (std::size_t i = 0; i < species_ratio->size() && i < coll.size(); ++i)
                if (coll[i] >= RunSummary::kMixtureFrom) {
                    sum += (*species_ratio)[i];
                    sum2 += (*species_ratio)[i] * (*species_ratio)[i];
                    ++k;
                    at.push_back(t[i]);
                }
            if (scene.is_viscoelastic()) { // the theory's ratio drifts with T: its mean over the same samples
                double th_sum = 0;
                for (double x : theory.species_ratio(at)) th_sum += x;
                s.mixture_ratio_theory = k ? th_sum / static_cast<double>(k) : std::numeric_limits<double>::quiet_NaN();
            }
            s.mixture_samples = k;
            s.mixture_ratio = k ? sum / static_cast<double>(k) : std::numeric_limits<double>::quiet_NaN();
            s.mixture_ratio_sd = k > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / static_cast<double>(k)) /
                                                                     static_cast<double>(k - 1)))
                                       : std::numeric_limits<double>::quiet_NaN();
        }
        if (!scene.is_driven() && !scene.is_sheared()) {
            const double lc = theory.critical_box_size > 0 ? scene.derived.box_side / theory.critical_box_size : 0.0;
            s.homogeneity = homogeneity_note(scene, obs, theory, lc);
            if (!s.homogeneity.empty()) s.warnings.push_back(s.homogeneity);
            // A mixture's ratio departs from the homogeneous theory before the box is unstable: near
            // L_c the long-wavelength correlations grow (issue 33: +3 % at phi 0.1, N 1000, L/L_c 0.92).
            if (s.mixture)
                s.mixture_note = !s.homogeneity.empty() ? "not homogeneous (see the warnings): the ratio departs from the "
                                                          "homogeneous theory"
                                 : lc > 0.8 ? fmt::format("L/L_c = {:.2f}, near the shear instability: long-wavelength "
                                                          "correlations can shift the ratio by a few % from the "
                                                          "homogeneous theory",
                                                          lc)
                                            : std::string();
        }
        if (scene.is_driven()) {
            steady_state(s, scene, obs, theory);
            return s;
        }
        if (scene.is_sheared()) {
            shear_state(s, scene, obs);
            return s;
        }
        if (n.ok() && n.rms_log_residual > kPoorFit)
            s.warnings.push_back(fmt::format(
                "E_total(t) is not one power law over the fit window (rms log residual {:.2g} > {}): {} "
                "bends at t ~ tau_0 = {:.3g} s (haff_tau_theory_initial: the theory's Haff time at the start; "
                "haff_tau_theory is the Haff fit of the theory's whole curve, haff_tau_fit the run's), so n "
                "depends on the window; the local exponent n_eff(t) in the output "
                "(observables/local_exponent_total) shows how it runs",
                n.rms_log_residual, kPoorFit,
                theory.viscoelastic ? "the viscoelastic cooling (Haff-like, then t^-5/3)" : "Haff's law", theory.tau));
        if (theory.rough && s.energy_final > 0 && s.rotational_energy_final > 0.5 * s.energy_final)
            s.warnings.push_back(fmt::format(
                "rotation holds {:.0f} % of the energy at the end: E_total decays as its frozen rotational part "
                "does (small Coulomb friction dissipates spin slowly), so n of E_total ({}) is not the cooling "
                "of the translation; see cooling_exponent_translational ({})",
                100.0 * s.rotational_energy_final / s.energy_final,
                n.ok() ? fmt::format("{:.3f}", n.exponent) : "n/a",
                s.cooling_exponent_translational.ok() ? fmt::format("{:.3f}", s.cooling_exponent_translational.exponent)
                                                      : "n/a"));
        if (s.haff_fit.no_cooling) s.warnings.push_back("no cooling over the run: there is no Haff time to fit");
    }
    return s;
}

void write_summary(const RunSummary& s, const std::string& where) {
    if (where.empty()) return;
    const std::string json = s.to_json() + "\n";
    if (where == "-") {
        std::cout << json << std::flush;
        if (!std::cout) throw IoError("cannot write the summary to standard output");
        return;
    }
    // Whole or not at all: a full disk must not leave a 0-byte summary that a sweep counts as done.
    write_file_whole(where, json);
}

// The `check` lines of the scene's own cooling theory (smooth or rough), each naming it.
std::string theory_report(const Scene& scene, const analysis::CoolingTheory& th) {
    const double sigma = scene.particles.diameter;
    std::string r = fmt::format("theory                         : {}\n", th.name);
    r += fmt::format("{} = {:.6g} s at the start",
                     th.driven ? "Haff time of T_tr without the thermostat" : "Haff time of T_tr (this theory) tau  ",
                     th.tau);
    if (th.rough && th.viscoelastic)
        r += fmt::format("; mean loss per collision a = {:.5g} T_tr at T0. Late times (e -> 1): the e = 1 Walton-rule "
                         "theory, Haff's t^-2 from the tangential loss, with tau = {:.6g} s at T0 and T_rot/T_tr -> "
                         "{:.4g} (theory.md 9.5)",
                         th.loss_initial, th.tau_asymptotic, th.ratio_asymptotic);
    else if (th.rough)
        r += std::isfinite(th.ratio_asymptotic)
                 ? fmt::format(", {:.6g} s at the asymptotic T_rot/T_tr = {:.4g}", th.tau_asymptotic, th.ratio_asymptotic)
                 : fmt::format("; T_rot/T_tr grows without bound (rotation freezes), tau -> {:.6g} s",
                               th.tau_asymptotic);
    r += "\n";
    if (th.driven)
        r += std::isfinite(th.temperature_steady)
                 ? fmt::format("driven steady state (this theory)     : T = {:.6g} J (velocity std {:.6g} m/s), {}; "
                               "from T0 the gas relaxes on the time scale T_s/(3 m D) = {:.4g} s (theory.md 10)\n",
                               th.temperature_steady, std::sqrt(th.temperature_steady / scene.particles.mass),
                               th.rough          ? fmt::format("T_rot/T_tr = {:.4g} (b(R) = 0, theory.md 10.6)", th.ratio_asymptotic)
                               : th.viscoelastic ? std::string("Maxwellian (theory.md 10.7)")
                                                 : fmt::format("driven a2 = {:.4g}", th.a2_steady),
                               th.correlation_time)
                 : fmt::format("driven, no steady state (e = 1)       : T grows as T0 + 2 m D t, 2 m D = {:.6g} J/s "
                               "(theory.md 10)\n", 2.0 * scene.particles.mass * th.noise);
    if (scene.observers.velocity_tails)
        r += th.tail_power > 0
                 ? fmt::format("tails of f(c), c = |v - u|/sqrt(2T/m)   : {} with A = {:.4g} at large c (van "
                               "Noije & Ernst 1998, first Sonine order; theory.md 10.5)\n",
                               th.tail_power == 1.0 ? "exp(-A c)" : "exp(-A c^(3/2))", th.tail_coefficient)
                 : std::string("tails of f(c)                         : no theory for rough or viscoelastic spheres\n");
    if (th.viscoelastic && !th.rough && !th.driven)
        r += fmt::format("viscoelastic cooling (this theory)    : collision-averaged 1 - e^2 = {:.5g} at T0; late times "
                         "T = T0 (1 + t/tau_ve)^(-5/3) with tau_ve = {:.6g} s (first order in q, theory.md 9)\n",
                         th.loss_initial, th.tau_viscoelastic);
    if (scene.run.collisions_per_particle <= 0 && scene.run.energy_ratio <= 0)
        r += fmt::format("run duration / tau (this theory)      = {:.5g}\n", scene.run.duration / th.tau);
    r += fmt::format("critical box size (shear, this theory's fastest cooling rate) L_c = {:.6g} m = {:.5g} diameters; "
                     "L/L_c = {:.3g} ({})\n",
                     th.critical_box_size, th.critical_box_size / sigma, scene.derived.box_side / th.critical_box_size,
                     scene.derived.box_side < th.critical_box_size ? "shear-stable" : "shear-unstable");
    return r;
}

int do_check(const Options& o, const EngineInfo& engine) {
    const Scene scene = load_scene(o.scene, o.sets);
    engine.validate(scene);
    validate_placement(scene);
    fmt::print("# {} check: {} is valid\n# resolved scene\n{}\n# derived quantities\n{}{}", engine.name,
               o.scene, scene.resolved_toml(), scene.derived_report(), engine.describe(scene));
    if (scene.is_sheared())
        fmt::print("# cooling theory for this scene\nnone: a sheared gas heats to a steady state (its theory: \"steady "
                   "shear\" above)\n");
    else
        fmt::print("# cooling theory for this scene\n{}", theory_report(scene, analysis::cooling_theory(scene)));
    if (engine.warnings)
        for (const auto& w : engine.warnings(scene)) {
            fmt::print("# warning: {}\n", w);
            fmt::print(stderr, "{}: warning: {}\n", engine.name, w);
        }
    return kExitOk;
}

// The files of one run and what may happen to them (docs/cli.md, "Files").
struct RunFiles {
    std::string output, checkpoint, summary;
};

// Fresh runs never replace an existing file unless --overwrite is given.
void refuse_existing(const RunFiles& f, bool resume, bool overwrite) {
    if (overwrite) return;
    auto check = [&](const std::string& role, const std::string& path) {
        if (path.empty() || path == "-" || !is_regular_file(path)) return;
        throw ConfigError(fmt::format("{}: '{}' exists; nothing was written. Give --overwrite to replace it, "
                                      "--resume to continue its run, or another path",
                                      role, path));
    };
    if (resume) return; // a resume continues its own output and rewrites its checkpoint and summary
    check("output.file", f.output);
    check("--checkpoint", f.checkpoint);
    check("--summary", f.summary);
}

// Refuses a resume whose stop condition was already passed at the checkpoint.
void check_resume_stop(const Scene& scene, const CheckpointReader& ck) {
    const double t = scene.units().to_si_time(ck.get<double>("time"));
    const bool by_duration = scene.run.collisions_per_particle <= 0 && scene.run.energy_ratio <= 0;
    if (by_duration && scene.run.duration < t)
        throw ConfigError(fmt::format("resume: run.duration = {} s ends before checkpoint '{}' (t = {:.6g} s); "
                                      "give a longer duration or use the run's output as it is",
                                      scene.run.duration, ck.path(), t));
}

int do_run(const Options& o, const EngineInfo& engine) {
    // NaN passes "positive" checks (issue 34): the intervals must be finite numbers, or 0 (off).
    for (const auto& [flag, v] : {std::pair{"--checkpoint-every", o.checkpoint_every}, {"--checkpoint-wall", o.checkpoint_wall}})
        if (!std::isfinite(v) || v < 0)
            throw ConfigError(fmt::format("run: {} must be a finite positive number of seconds (got {})", flag, v));
    if (engine.max_threads > 0 && o.threads > engine.max_threads)
        throw ConfigError(fmt::format("--threads {}: {} runs on at most {} thread(s): {}", o.threads, engine.name,
                                      engine.max_threads, engine.serial_reason));
    // 1. Everything that can be refused is checked before any file is touched.
    std::unique_ptr<CheckpointReader> resume;
    Scene scene;
    if (!o.resume.empty()) {
        resume = std::make_unique<CheckpointReader>(o.resume);
        const std::string by = resume->get_string("engine");
        if (by != engine.name)
            throw ConfigError(fmt::format("resume: checkpoint '{}' was written by {}, not {}", o.resume, by, engine.name));
        const std::string saved = resume->get_string("scene");
        scene = o.scene.empty() && o.scene_text.empty() ? parse_scene(saved, o.resume, o.sets) : load_requested(o);
        check_resume_scene(saved, scene, o.resume);
        scene.output.file = o.output.empty() ? resume->get_string("output") : o.output;
        check_resume_stop(scene, *resume);
    } else {
        if (o.scene.empty() && o.scene_text.empty()) throw ConfigError("run: give a scene file (or --resume CHECKPOINT)");
        scene = load_requested(o);
        if (!o.output.empty()) scene.output.file = o.output;
    }
    engine.validate(scene);
    if (!resume) validate_placement(scene);
    // A resume writes the summary its run named (kept in the checkpoint) unless told otherwise.
    RunFiles files{scene.output.file,
                   !o.checkpoint.empty() ? o.checkpoint : !o.resume.empty() ? o.resume : scene.output.file + ".ckpt",
                   !o.summary.empty() || !resume || !resume->has("summary") ? o.summary : resume->get_string("summary")};
    check_distinct({{"output.file", files.output},
                    {"--checkpoint", files.checkpoint},
                    {"the checkpoint's temporary file", files.checkpoint + ".tmp"},
                    {"--summary", files.summary},
                    {"the output's lock file", files.output + ".lock"},
                    {"the scene file", o.scene},
                    {"--resume", files.checkpoint == o.resume ? std::string() : o.resume}});
    // The folders of the files written later (the summary at the end, the checkpoints during the run)
    // must exist now (issue 34: found only after the run or at the first checkpoint).
    // (A checkpoint beside the output is covered by the output's own check, which names output.file.)
    for (const auto& [role, path] : {std::pair{"--summary", files.summary}, {"--checkpoint", o.checkpoint}}) {
        if (path.empty() || path == "-") continue;
        const std::filesystem::path folder = std::filesystem::path(path).parent_path();
        std::error_code ec;
        if (!folder.empty() && !std::filesystem::is_directory(folder, ec))
            throw ConfigError(fmt::format("{} {}: the folder '{}' does not exist", role, path, folder.string()));
    }
    // 2. One run per output: a second run (or a resume of a run still going) is refused here.
    OutputLock lock(files.output);
    refuse_existing(files, resume != nullptr, o.overwrite);
    if (resume) H5mdWriter::check_resumable(files.output, *resume);
    const std::string run_id = resume ? (resume->has("run_id") ? resume->get_string("run_id") : std::string())
                                      : make_run_id(files.output);

    if (!o.quiet)
        fmt::print(stderr, "{}: {} spheres, solid fraction {}, e = {}, mu = {}; stop at {}\n", engine.name,
                   scene.particles.count, scene.box.solid_fraction, scene.contact.restitution,
                   scene.contact.friction, scene.stop_description());
    const std::vector<std::string> scene_warnings = engine.warnings ? engine.warnings(scene) : std::vector<std::string>{};
    for (const auto& w : scene_warnings) fmt::print(stderr, "{}: warning: {}\n", engine.name, w);
    Checkpointer::install_signal_handlers();
    ParticleState state;
    try {
        state = make_initial_state(scene); // may take long at N = 1e7: honours SIGINT/SIGTERM
    } catch (const Interrupted& err) {
        RunSummary summary = summarize(scene, engine.name, EngineResult{}, ObserverSet(scene), 0.0, files.output,
                                       analysis::cooling_theory(scene), TheoryCurves{});
        summary.status = "interrupted";
        summary.message = err.what();
        write_summary(summary, files.summary);
        fmt::print(stderr, "{}: run stopped: {}\n", engine.name, err.what());
        return kExitOther;
    }

    // 3. Only now is the output created (or reopened): a failed start leaves existing files alone.
    std::unique_ptr<H5mdWriter> writer;
    bool created = false; // this run made the file at the output path
    try {
        if (resume) {
            writer = std::make_unique<H5mdWriter>(files.output, scene, *resume);
        } else {
            if (is_regular_file(files.output)) std::remove(files.output.c_str()); // --overwrite
            if (is_regular_file(files.checkpoint)) std::remove(files.checkpoint.c_str());
            created = !path_exists(files.output);
            writer = std::make_unique<H5mdWriter>(files.output, scene, engine.name, run_id);
        }
    } catch (const IoError& e) {
        if (resume) throw ConfigError(fmt::format("resume: {}", e.what()));
        writer.reset();
        if (created && is_regular_file(files.output)) std::remove(files.output.c_str()); // the shell it began
        throw ConfigError(fmt::format("output.file: cannot create '{}' ({}); nothing was written", files.output,
                                      e.what()));
    }
    ObserverSet observers(scene);
    Sampler sampler(scene, observers, *writer);
    Checkpointer checkpointer(files.checkpoint, scene.units().to_reduced_time(o.checkpoint_every), o.checkpoint_wall,
                              engine.name, scene, observers, sampler, *writer, run_id);
    checkpointer.set_summary(files.summary);
    if (resume) {
        observers.load(*resume);
        sampler.load(*resume);
        checkpointer.resume_after(resume->get<double>("time"));
    }
    // Both engines report the translational energy over its initial value.
    Progress progress(o.quiet, engine.name == "edmd" ? "events" : "steps", "E_tr/E0");
    progress.watch(&sampler);
    if (resume) progress.resumed();
    EngineResult result;
    RunSetup setup{scene, state, observers, sampler, progress, result, &checkpointer, resume.get(), o.threads};
    std::string status = "ok";
    int code = kExitOk;
    std::string message;
    bool io_failed = false;
    try {
        engine.run(setup);
    } catch (const PhysicsError& err) {
        status = "failed";
        message = err.what();
        code = kExitPhysics;
    } catch (const Interrupted& err) {
        status = "interrupted";
        message = err.what();
        code = kExitOther;
    } catch (const IoError& err) {
        status = "failed";
        message = fmt::format("I/O error: {}", err.what());
        code = kExitOther;
        io_failed = true;
    }
    progress.done(status == "ok");
    const analysis::CoolingTheory theory = analysis::cooling_theory(scene);
    const TheoryCurves th = theory_curves(theory, observers.times()); // for the output and the summary
    if (!io_failed) {
        try {
            // n_eff(t) of the whole run (docs/theory.md) and the theory's energies, as series that
            // share the step and time of kinetic_energy_total.
            const auto& t = observers.times();
            std::vector<double> total(t.size());
            for (std::size_t k = 0; k < t.size(); ++k) total[k] = observers.translational()[k] + observers.rotational()[k];
            writer->replace_aligned("local_exponent_total", analysis::local_exponent(t, total), "", "kinetic_energy_total");
            writer->replace_aligned("local_exponent_translational", analysis::local_exponent(t, observers.translational()),
                                    "", "kinetic_energy_total");
            writer->replace_aligned("theory_kinetic_energy_translational", th.tr, "J", "kinetic_energy_total",
                                    theory.name);
            writer->replace_aligned("theory_kinetic_energy_rotational", th.rot, "J", "kinetic_energy_total", theory.name);
            writer->parameter("status", status == "ok" ? "ok" : status + ": " + message);
            writer->flush();
        } catch (const IoError& err) {
            status = "failed";
            message = fmt::format("I/O error while finishing the output: {}", err.what());
            code = kExitOther;
            io_failed = true;
        }
    }
    RunSummary summary = summarize(scene, engine.name, result, observers, progress.elapsed(), files.output, theory, th);
    summary.sampling_seconds = sampler.wall_seconds();
    summary.status = status;
    summary.message = message;
    summary.checkpoints = checkpointer.written();
    summary.warnings.insert(summary.warnings.begin(), scene_warnings.begin(), scene_warnings.end());
    if (io_failed) {
        // The output is left exactly as after its last successful flush (every sample is flushed,
        // so it reads like a killed run's), and no HDF5 call may touch it again: the process ends
        // here without HDF5's exit handler, which would try to flush the file once more.
        writer->abandon();
        fmt::print(stderr,
                   "{}: run stopped: {}\n  {} is readable up to its last complete sample; checkpoint {} is the "
                   "last one written completely ({} this run)\n",
                   engine.name, message, files.output, files.checkpoint, checkpointer.written());
        try {
            write_summary(summary, files.summary);
        } catch (const IoError& err) {
            fmt::print(stderr, "{}: error: summary not written: {}\n", engine.name, err.what());
        }
        lock.release();
        std::fflush(nullptr);
        std::_Exit(code);
    }
    try { // the summary goes into the output too (/parameters/summary), so the file says how its run ended
        writer->parameter("summary", summary.to_json());
    } catch (const IoError& err) {
        fmt::print(stderr, "{}: warning: the summary was not stored in {}: {}\n", engine.name, files.output, err.what());
    }
    writer.reset(); // closes the output before the summary says it is complete
    write_summary(summary, files.summary);
    if (code != kExitOk) {
        fmt::print(stderr, "{}: run stopped: {}\n  output up to t = {:.6g} s is in {}\n", engine.name, message,
                   result.t_end, files.output);
        if (status == "interrupted") // the checkpoint keeps the summary path: the resume writes it too
            fmt::print(stderr, "  continue with: {} run --resume {}{}\n", engine.name, files.checkpoint,
                       files.summary.empty() || files.summary == "-" ? std::string() : " (summary: " + files.summary + ")");
        return code;
    }
    {   // The result and the warnings are printed whatever --quiet says (it silences the progress only).
        const auto& n = summary.cooling_exponent;
        const std::string fit = n.ok() ? fmt::format("{:.3f} (fit over [{:.3g}, {:.3g}] s, rms log residual {:.2g})",
                                                     n.exponent, n.t_lo, n.t_hi, n.rms_log_residual)
                                       : std::string("n/a (fewer than two samples after the first mean free time)");
        const std::string tau = summary.haff_fit.ok()         ? fmt::format("{:.4g} s", summary.haff_fit.tau)
                                : summary.haff_fit.no_cooling ? std::string("none (no cooling over the run)")
                                                              : std::string("n/a");
        auto pm = [](const RunSummary::SteadyValue& v) { return fmt::format("{:.5g} +- {:.2g}", v.mean, v.error); };
        if (summary.sheared) {
            fmt::print(stderr,
                       "{}: done: t = {:.4g} s, {} collisions ({:.1f} per particle); steady shear from t = {:.4g} s ({} "
                       "samples): T = {} J, T/(m sigma^2 gamma^2) = {} vs {:.5g} [{}] and {:.5g} [{}]; eta = {} Pa s, eta "
                       "sigma/(m gamma) = {} vs {:.5g} and {:.5g}; N1 = {} Pa vs {:.4g}; profile chi^2 per layer {} (1: "
                       "linear); output {}\n",
                       engine.name, result.t_end, result.collisions, summary.collisions_per_particle, summary.steady_from,
                       summary.steady_samples, pm(summary.shear_temperature), pm(summary.shear_temperature_scaled),
                       summary.shear_temperature_scaled.theory, summary.shear_theory, summary.shear_temperature_scaled_ns,
                       summary.shear_theory_ns, pm(summary.shear_viscosity), pm(summary.shear_viscosity_scaled),
                       summary.shear_viscosity_scaled.theory, summary.shear_viscosity_scaled_ns, pm(summary.shear_n1),
                       summary.shear_n1.theory, pm(summary.shear_profile_chi2), files.output);
        } else if (summary.steady) {
            fmt::print(stderr,
                       "{}: done: t = {:.4g} s, {} collisions ({:.1f} per particle); driven steady state from t = {:.4g} s "
                       "({} samples): T = {} J vs {:.5g}, a2 = {} vs {:.4g}, collision rate = {} 1/s vs {:.5g} "
                       "[theory: {}]; output {}\n",
                       engine.name, result.t_end, result.collisions, summary.collisions_per_particle, summary.steady_from,
                       summary.steady_samples, pm(summary.steady_temperature), summary.steady_temperature.theory,
                       pm(summary.steady_a2), summary.steady_a2.theory, pm(summary.steady_collision_rate),
                       summary.steady_collision_rate.theory, summary.theory, files.output);
        } else
        fmt::print(stderr,
                   "{}: done: t = {:.4g} s, {} collisions ({:.1f} per particle, theory {:.1f}), E_total/E0 = {:.4g}, n = {} vs "
                   "theory {:.3f}, tau_fit = {} vs theory {:.4g} s (the same fit of the theory's E_tr(t); theory: {}); "
                   "output {}\n",
                   engine.name, result.t_end, result.collisions, summary.collisions_per_particle,
                   summary.collisions_per_particle_theory, summary.energy_initial > 0 ? summary.energy_final / summary.energy_initial : 0.0, fit,
                   summary.cooling_exponent_theory, tau, summary.haff_tau_theory, summary.theory, files.output);
        if (summary.mixture)
            fmt::print(stderr, "{}: mixture: {} = {:.4g} (sd {:.2g} over {} samples from {:g} collisions per particle) vs "
                               "theory {:.4g} ({})\n",
                       engine.name, summary.species_ratio_name, summary.mixture_ratio, summary.mixture_ratio_sd,
                       summary.mixture_samples, RunSummary::kMixtureFrom, summary.mixture_ratio_theory,
                       summary.mixture_theory + (summary.mixture_note.empty() ? "" : "; " + summary.mixture_note));
        for (const auto& w : summary.warnings) fmt::print(stderr, "{}: warning: {}\n", engine.name, w);
    }
    return kExitOk;
}

struct ExportCli {
    std::string input, format = "xyz", output;
    std::vector<std::int64_t> frames;
    bool overwrite = false;
};

int do_export(const ExportCli& x, const EngineInfo& engine) {
    ExportOptions o;
    o.input = x.input;
    o.format = x.format == "lammps-dump" ? ExportFormat::LammpsDump : ExportFormat::ExtendedXyz;
    const std::string stem = x.input.size() > 3 && x.input.ends_with(".h5") ? x.input.substr(0, x.input.size() - 3)
                                                                             : x.input;
    o.output = !x.output.empty() ? x.output : stem + (o.format == ExportFormat::LammpsDump ? ".lammpstrj" : ".xyz");
    o.frames = x.frames;
    o.overwrite = x.overwrite;
    check_distinct({{"the run", o.input}, {"--output", o.output}});
    const std::size_t n = export_trajectory(o);
    if (o.output != "-")
        fmt::print(stderr, "{}: export: {} snapshot(s) of {} written to {}\n", engine.name, n, o.input, o.output);
    return kExitOk;
}

struct ImpactCli {
    std::vector<double> angles{0, 15, 30, 45, 60, 75, 85};
    int phases = 32;
    bool json = false;
};

int do_impact(const Options& o, const ImpactCli& x, const EngineInfo& engine) {
    const Scene scene = load_scene(o.scene, o.sets);
    engine.validate(scene); // the step too: try another with --set softdem.dt=...
    const auto rows = engine.impact(scene, x.angles, x.phases);
    const double dt = scene.derived.time_step;
    if (x.json) {
        std::string out = fmt::format("{{\"engine\": \"{}\", \"dt\": {}, \"contact_duration\": {}, \"restitution\": {}, "
                                      "\"friction\": {}, \"phases\": {}, \"rows\": [",
                                      engine.name, dt, scene.derived.contact_duration, scene.contact.restitution,
                                      scene.contact.friction, x.phases);
        for (std::size_t i = 0; i < rows.size(); ++i) {
            const auto& r = rows[i];
            out += fmt::format("{}\n  {{\"angle_deg\": {}, \"steps_per_contact\": {}, \"restitution_mean\": {}, "
                               "\"restitution_rms_error\": {}, \"restitution_worst_error\": {}, \"restitution_model\": {}, \"beta_mean\": {}, "
                               "\"beta_rms_error\": {}, \"beta_worst_error\": {}, \"beta_model\": {}, "
                               "\"beta_sliding\": {}}}",
                               i ? "," : "", r.angle_deg, r.steps_per_contact, r.restitution_mean,
                               r.restitution_rms_error, r.restitution_worst_error, r.restitution_model, r.beta_mean, r.beta_rms_error,
                               r.beta_worst_error, r.beta_model, r.beta_sliding);
        }
        fmt::print("{}]}}\n", out);
        return kExitOk;
    }
    fmt::print("# {} impact: binary collisions integrated by the engine at dt = {:.4g} s ({:.3g} steps per contact "
               "of t_c = {:.4g} s), {} phases of first contact per angle\n"
               "# e: normal restitution of the contact point ({}; the model's value departs from it "
               "at grazing angles, where the line of centres turns during the contact); beta: tangential restitution of the "
               "contact point; model: the continuous {} equations (dt -> 0); sliding: "
               "Walton's gross-sliding value, docs/theory.md 5.5)\n",
               engine.name, dt, scene.derived.contact_duration / dt, scene.derived.contact_duration, x.phases,
               scene.is_viscoelastic()
                   ? fmt::format("viscoelastic: e(v) = {:.6g} at the head-on impact speed 2 velocity_std",
                                 scene.restitution_at(2.0 * scene.initial.velocity_std))
                   : fmt::format("contact.restitution = {}", scene.contact.restitution),
               scene.is_viscoelastic() ? "viscoelastic Hertz + Mindlin" : "Walton-Braun + Cundall-Strack");
    if (scene.is_mixture())
        fmt::print("# mixture: two spheres of the reference species '{}'; with Walton-Braun + Cundall-Strack every pair of "
                   "species has the same ratio of tangential to normal frequency, so the same beta at the same angle "
                   "(docs/theory.md 11.6)\n", scene.species[0].name);
    fmt::print("{:>9} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "angle_deg", "e_mean", "e_model",
               "e_rms_err", "e_worst", "beta_mean", "beta_model", "beta_rms", "beta_slide");
    for (const auto& r : rows)
        fmt::print("{:>9.4g} {:>10.6f} {:>10.6f} {:>10.2e} {:>10.2e} {:>10.6f} {:>10.6f} {:>10.2e} {:>10.5f}\n",
                   r.angle_deg, r.restitution_mean, r.restitution_model, r.restitution_rms_error,
                   r.restitution_worst_error, r.beta_mean, r.beta_model, r.beta_rms_error, r.beta_sliding);
    return kExitOk;
}

} // namespace

int run_scene(const RunOptions& options, const EngineInfo& engine) { return do_run(options, engine); }

int cli_main(int argc, char** argv, const EngineInfo& engine) {
    CLI::App app{fmt::format("{}: homogeneous cooling of granular gases (granular-gas toolkit)", engine.name)};
    app.require_subcommand(1);
    app.set_version_flag("--version", fmt::format("{} (granular-gas) {}, git {}, {} build, {}", engine.name, kVersion,
                                                  kGitRevision, kBuildType, kCompiler));
    if (argc > 1 && argv[1][0] != '-') {
        const std::string_view sub = argv[1];
        if (sub != "run" && sub != "check" && sub != "keys" && sub != "export" && !(engine.impact && sub == "impact")) {
            fmt::print(stderr, "{}: error: unknown subcommand '{}' (the subcommands are run, check, keys{}; "
                       "{} --help)\n", engine.name, sub, engine.impact ? ", export and impact" : " and export", engine.name);
            return kExitBadInput;
        }
    }
    Options o;
    auto add_common = [&](CLI::App* cmd, bool required) {
        auto* opt = cmd->add_option("scene", o.scene, "scene file (TOML, SI units)");
        if (required) opt->required();
        cmd->add_option("--set", o.sets, "override a scene key, e.g. --set contact.restitution=0.97");
    };
    auto* run = app.add_subcommand("run", "run a scene");
    add_common(run, false);
    run->add_option("--resume", o.resume, "continue the run saved in this checkpoint (appends to its output)");
    run->add_option("--checkpoint", o.checkpoint,
                    "checkpoint file (default: the output's name + .ckpt, e.g. cooling.h5.ckpt; on resume the "
                    "--resume file)");
    run->add_option("--checkpoint-every", o.checkpoint_every, "write a checkpoint every this many simulated seconds")
        ->check(CLI::PositiveNumber);
    run->add_option("--checkpoint-wall", o.checkpoint_wall, "write a checkpoint every this many wall-clock seconds")
        ->check(CLI::PositiveNumber);
    run->add_option("--output", o.output, "H5MD output file (overrides output.file)");
    run->add_flag("--overwrite", o.overwrite,
                  "replace an existing output, checkpoint and summary (without it such a run is refused)");
    run->add_option("--summary", o.summary, "write the run summary JSON to FILE, or - for stdout");
    run->add_flag("--quiet", o.quiet, "no progress on stderr");
    run->add_option("--threads", o.threads,
                    "threads for softdem's force and drift loops (results identical for any count; edmd: 1)")
        ->check(CLI::Range(1, 1024));
    auto* check = app.add_subcommand("check", "validate a scene and print resolved and derived values");
    add_common(check, true);
    auto* keys = app.add_subcommand("keys", "print every scene key (Markdown table)");
    auto* exp = app.add_subcommand("export", "write a run's particle snapshots as extended XYZ or a LAMMPS dump");
    ExportCli x;
    exp->add_option("run", x.input, "H5MD output of a run")->required();
    exp->add_option("--format", x.format, "xyz (extended XYZ: OVITO, ASE) or lammps-dump (OVITO, VMD)")
        ->check(CLI::IsMember({"xyz", "lammps-dump"}));
    exp->add_option("--output", x.output, "file to write, - for stdout (default: RUN.xyz or RUN.lammpstrj)");
    exp->add_option("--frames", x.frames, "snapshot indices to write (negative: from the end; default: all)");
    exp->add_flag("--overwrite", x.overwrite, "replace an existing output file");
    ImpactCli ix;
    CLI::App* imp = nullptr;
    if (engine.impact) {
        imp = app.add_subcommand("impact", "integrate one binary collision with the engine's step over impact angles "
                                           "and contact phases: realised restitution against the model");
        add_common(imp, true);
        imp->add_option("--angles", ix.angles, "impact angles in degrees, 0 = head on (default 0 15 30 45 60 75 85)");
        imp->add_option("--phases", ix.phases, "phases of first contact within a step per angle (default 32)")
            ->check(CLI::Range(1, 100000));
        imp->add_flag("--json", ix.json, "print JSON instead of a table");
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return kExitBadInput;
    }
    try {
        if (keys->parsed()) {
            fmt::print("{}", scene_keys_markdown());
            return kExitOk;
        }
        if (check->parsed()) return do_check(o, engine);
        if (exp->parsed()) return do_export(x, engine);
        if (imp && imp->parsed()) return do_impact(o, ix, engine);
        return do_run(o, engine);
    } catch (const ConfigError& e) {
        fmt::print(stderr, "{}: error: {}\n", engine.name, e.what());
        return kExitBadInput;
    } catch (const PhysicsError& e) {
        fmt::print(stderr, "{}: stopped: {}\n", engine.name, e.what());
        return kExitPhysics;
    } catch (const std::exception& e) {
        fmt::print(stderr, "{}: error: {}\n", engine.name, e.what());
        return kExitOther;
    }
}

} // namespace gg
