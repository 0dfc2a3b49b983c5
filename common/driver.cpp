#include "driver.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "analysis/fits.hpp"
#include "error.hpp"
#include "initial_conditions.hpp"
#include "io/summary.hpp"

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
    const double total = std::chrono::duration<double>(now - start_).count();
    const double eta = fraction > 1e-9 ? total * (1.0 - fraction) / fraction : 0.0;
    fmt::print(stderr, "  t = {:.4g} s  {} = {}  {:.3g} {}/s  E/E0 = {:.3g}  {:.1f}%  ETA {:.0f} s\n",
               time_s, unit_, count, rate, unit_, energy_ratio, 100.0 * fraction, eta);
    last_ = now;
    last_count_ = count;
    printed_ = true;
}

void Progress::done() {
    if (!quiet_ && printed_) fmt::print(stderr, "  finished after {:.2f} s\n", elapsed());
}

// ----------------------------------------------------------------------------------- Sampler

Sampler::Sampler(const Scene& scene, ObserverSet& observers, H5mdWriter& writer)
    : scene_(scene), observers_(observers), writer_(writer), schedule_(scene), units_(scene.units()) {
    const auto snaps = static_cast<std::size_t>(scene.output.snapshots);
    snapshot_every_ = snaps >= 2 ? std::max<std::size_t>(1, (schedule_.count() - 1) / (snaps - 1)) : 0;
    next_ = units_.to_reduced_time(schedule_.time(0));
}

void Sampler::take(double time, std::span<const Vec3> position, std::span<const Vec3> velocity,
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
    observers_.sample(ctx, writer_);
    const bool snap = scene_.output.snapshots > 0 &&
                      ((index_ == 0) || (snapshot_every_ > 0 && index_ % snapshot_every_ == 0) ||
                       (final_sample && scene_.output.snapshots >= 2));
    if (snap)
        writer_.snapshot(ctx.step, units_.to_si_time(ctx.time), ctx.position, image, ctx.velocity,
                         ctx.angular_velocity);
    last_ = ctx.time;
    ++index_;
    next_ = units_.to_reduced_time(schedule_.time(index_));
    // Strictly increasing sample times, whatever the schedule's rounding.
    while (next_ <= last_) next_ = units_.to_reduced_time(schedule_.time(++index_));
}

void Sampler::save(CheckpointWriter& w) const {
    w.put("sampler.index", static_cast<std::uint64_t>(index_));
    w.put("sampler.last", last_);
}

void Sampler::load(const CheckpointReader& r) {
    index_ = static_cast<std::size_t>(r.get<std::uint64_t>("sampler.index"));
    last_ = r.get<double>("sampler.last");
    std::size_t k = index_;
    while (index_ > 0 && units_.to_reduced_time(schedule_.time(k)) <= last_) ++k;
    next_ = units_.to_reduced_time(schedule_.time(k));
    index_ = k;
}

// ------------------------------------------------------------------------------ Checkpointer

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }
} // namespace

void Checkpointer::install_signal_handlers() {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
}

bool Checkpointer::signalled() { return g_signal != 0; }

Checkpointer::Checkpointer(std::string path, double every_reduced, double every_wall_s, std::string_view engine,
                           const Scene& scene, ObserverSet& observers, Sampler& sampler, H5mdWriter& writer)
    : path_(std::move(path)), every_(every_reduced), every_wall_(every_wall_s), next_(every_reduced),
      engine_(engine), scene_(scene), observers_(observers), sampler_(sampler), writer_(writer) {}

bool Checkpointer::due(double t) const {
    if (signalled()) return true;
    if (every_ > 0 && t >= next_) return true;
    return every_wall_ > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - last_wall_).count() >= every_wall_;
}

void Checkpointer::write_common(CheckpointWriter& w, double t) {
    w.put_string("engine", engine_);
    w.put_string("scene", scene_.resolved_toml());
    w.put_string("output", writer_.path());
    w.put("time", t);
    sampler_.save(w);
    observers_.save(w);
    writer_.flush();
    writer_.save(w);
    w.commit(path_);
    ++written_;
    if (every_ > 0)
        while (next_ <= t) next_ += every_;
    last_wall_ = std::chrono::steady_clock::now();
    if (signalled())
        throw Interrupted(fmt::format("interrupted by signal {}; checkpoint written to {}", static_cast<int>(g_signal),
                                      path_));
}

// ------------------------------------------------------------------------------- the command

namespace {

struct Options {
    std::string scene;
    std::vector<std::string> sets;
    std::string output, summary, checkpoint, resume;
    double checkpoint_every = 0, checkpoint_wall = 0;
    bool quiet = false;
    int threads = 1;
};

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

RunSummary summarize(const Scene& scene, std::string_view engine, const EngineResult& r,
                     const ObserverSet& obs, double wall, const std::string& output) {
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
    s.haff_tau_theory = scene.derived.haff_tau;
    s.haff_tau_sonine = scene.derived.haff_tau_sonine;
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
    }
    return s;
}

void write_summary(const RunSummary& s, const std::string& where) {
    if (where.empty()) return;
    const std::string json = s.to_json();
    if (where == "-") {
        std::cout << json << std::endl;
        return;
    }
    std::ofstream out(where);
    if (!out) throw IoError(fmt::format("cannot write summary file '{}'", where));
    out << json << '\n';
}

int do_check(const Options& o, const EngineInfo& engine) {
    const Scene scene = load_scene(o.scene, o.sets);
    engine.validate(scene);
    fmt::print("# {} check: {} is valid\n# resolved scene\n{}\n# derived quantities\n{}{}", engine.name,
               o.scene, scene.resolved_toml(), scene.derived_report(), engine.describe(scene));
    return kExitOk;
}

int do_run(const Options& o, const EngineInfo& engine) {
    if (engine.max_threads > 0 && o.threads > engine.max_threads)
        throw ConfigError(fmt::format("--threads {}: {} runs on at most {} thread(s): {}", o.threads, engine.name,
                                      engine.max_threads, engine.serial_reason));
    std::unique_ptr<CheckpointReader> resume;
    Scene scene;
    if (!o.resume.empty()) {
        resume = std::make_unique<CheckpointReader>(o.resume);
        const std::string by = resume->get_string("engine");
        if (by != engine.name)
            throw ConfigError(fmt::format("resume: checkpoint '{}' was written by {}, not {}", o.resume, by, engine.name));
        const std::string saved = resume->get_string("scene");
        scene = o.scene.empty() ? parse_scene(saved, o.resume, o.sets) : load_scene(o.scene, o.sets);
        check_resume_scene(saved, scene, o.resume);
        scene.output.file = o.output.empty() ? resume->get_string("output") : o.output;
    } else {
        if (o.scene.empty()) throw ConfigError("run: give a scene file (or --resume CHECKPOINT)");
        scene = load_scene(o.scene, o.sets);
        if (!o.output.empty()) scene.output.file = o.output;
    }
    engine.validate(scene);
    std::unique_ptr<H5mdWriter> writer;
    try {
        writer = resume ? std::make_unique<H5mdWriter>(scene.output.file, scene, *resume)
                        : std::make_unique<H5mdWriter>(scene.output.file, scene, engine.name);
    } catch (const IoError& e) {
        if (resume) throw ConfigError(fmt::format("resume: {}", e.what()));
        throw ConfigError(fmt::format("output.file: cannot create '{}' (directory missing or not writable)",
                                      scene.output.file));
    }
    if (!o.quiet)
        fmt::print(stderr, "{}: {} spheres, solid fraction {}, e = {}, mu = {}; stop at {}\n", engine.name,
                   scene.particles.count, scene.box.solid_fraction, scene.contact.restitution,
                   scene.contact.friction, scene.stop_description());
    ParticleState state = make_initial_state(scene);
    ObserverSet observers(scene);
    Sampler sampler(scene, observers, *writer);
    if (resume) {
        observers.load(*resume);
        sampler.load(*resume);
    }
    Progress progress(o.quiet, engine.name == "edmd" ? "events" : "steps");
    EngineResult result;
    const std::string ckpt_path = !o.checkpoint.empty() ? o.checkpoint
                                  : !o.resume.empty()   ? o.resume
                                                        : scene.output.file + ".ckpt";
    Checkpointer checkpointer(ckpt_path, scene.units().to_reduced_time(o.checkpoint_every), o.checkpoint_wall,
                              engine.name, scene, observers, sampler, *writer);
    Checkpointer::install_signal_handlers();
    RunSetup setup{scene, state, observers, sampler, progress, result, &checkpointer, resume.get(), o.threads};
    std::string status = "ok";
    int code = kExitOk;
    std::string message;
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
    }
    progress.done();
    {
        // n_eff(t) of the whole run (PHYSICS.md 7), aligned with the energy samples.
        const auto& t = observers.times();
        std::vector<double> total(t.size());
        for (std::size_t k = 0; k < t.size(); ++k) total[k] = observers.translational()[k] + observers.rotational()[k];
        writer->replace_fixed("local_exponent_total", analysis::local_exponent(t, total), "");
        writer->replace_fixed("local_exponent_translational", analysis::local_exponent(t, observers.translational()), "");
    }
    writer->parameter("status", status == "ok" ? "ok" : status + ": " + message);
    RunSummary summary = summarize(scene, engine.name, result, observers, progress.elapsed(), scene.output.file);
    summary.status = status;
    summary.message = message;
    writer->flush();
    write_summary(summary, o.summary);
    if (code != kExitOk) {
        fmt::print(stderr, "{}: run stopped: {}\n  output up to t = {:.6g} s is in {}\n", engine.name, message,
                   result.t_end, scene.output.file);
        if (status == "interrupted")
            fmt::print(stderr, "  continue with: {} run --resume {}\n", engine.name, ckpt_path);
        return code;
    }
    if (!o.quiet) {
        const auto& n = summary.cooling_exponent;
        fmt::print(stderr,
                   "{}: done: t = {:.4g} s, {} collisions ({:.1f} per particle), E/E0 = {:.4g}, n = {} "
                   "(fit over [{:.3g}, {:.3g}] s), tau_fit = {} s vs Haff {:.4g} s; output {}\n",
                   engine.name, result.t_end, result.collisions, summary.collisions_per_particle,
                   summary.energy_initial > 0 ? summary.energy_final / summary.energy_initial : 0.0,
                   n.ok() ? fmt::format("{:.3f}", n.exponent) : "n/a (window too short)", n.t_lo, n.t_hi,
                   summary.haff_fit.ok() ? fmt::format("{:.4g}", summary.haff_fit.tau) : "n/a",
                   scene.derived.haff_tau, scene.output.file);
    }
    return kExitOk;
}

} // namespace

int cli_main(int argc, char** argv, const EngineInfo& engine) {
    CLI::App app{fmt::format("{}: homogeneous cooling of granular gases (granular-gas toolkit)", engine.name)};
    app.require_subcommand(1);
    Options o;
    auto add_common = [&](CLI::App* cmd, bool required) {
        auto* opt = cmd->add_option("scene", o.scene, "scene file (TOML, SI units)");
        if (required) opt->required();
        cmd->add_option("--set", o.sets, "override a scene key, e.g. --set contact.restitution=0.97");
    };
    auto* run = app.add_subcommand("run", "run a scene");
    add_common(run, false);
    run->add_option("--resume", o.resume, "continue the run saved in this checkpoint (appends to its output)");
    run->add_option("--checkpoint", o.checkpoint, "checkpoint file (default: OUTPUT.ckpt, or the --resume file)");
    run->add_option("--checkpoint-every", o.checkpoint_every, "write a checkpoint every this many simulated seconds")
        ->check(CLI::PositiveNumber);
    run->add_option("--checkpoint-wall", o.checkpoint_wall, "write a checkpoint every this many wall-clock seconds")
        ->check(CLI::PositiveNumber);
    run->add_option("--output", o.output, "H5MD output file (overrides output.file)");
    run->add_option("--summary", o.summary, "write the run summary JSON to FILE, or - for stdout");
    run->add_flag("--quiet", o.quiet, "no progress on stderr");
    run->add_option("--threads", o.threads,
                    "threads for softdem's force and drift loops (results identical for any count; edmd: 1)")
        ->check(CLI::Range(1, 1024));
    auto* check = app.add_subcommand("check", "validate a scene and print resolved and derived values");
    add_common(check, true);
    auto* keys = app.add_subcommand("keys", "print every scene key (Markdown table)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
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
