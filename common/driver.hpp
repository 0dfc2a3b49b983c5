#pragma once
// The command line shared by both engines (docs/cli.md):
//   ENGINE run SCENE.toml [--set KEY=VALUE]... [--output FILE.h5] [--summary FILE|-] [--quiet]
//   ENGINE check SCENE.toml [--set ...]    validate, print the resolved scene and derived values
//   ENGINE keys                             print every scene key as a Markdown table
// Exit codes: 0 done, 2 bad input, 3 physical/numerical failure, 1 anything else.
#include <chrono>
#include <csignal>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "io/checkpoint.hpp"
#include "io/h5md_writer.hpp"
#include "observer.hpp"
#include "particle_state.hpp"
#include "sample_schedule.hpp"
#include "scene.hpp"

namespace gg {

/// What an engine reports; kept current by the engine so that a failed run still reports it.
struct EngineResult {
    std::uint64_t events = 0, collisions = 0, steps = 0, rescalings = 0;
    double t_end = 0.0; // s
};

/// Progress line on stderr: simulated time, events or steps, rate, E/E0, ETA.
class Progress {
public:
    /// `energy_label` names the energy ratio the engine passes (E_tr/E0 or E_kin/E0).
    Progress(bool quiet, std::string_view unit, std::string_view energy_label = "E/E0")
        : quiet_(quiet), unit_(unit), energy_label_(energy_label) {}
    /// fraction in [0, 1] of the run done; cheap to call often (checks the clock every call).
    void update(double time_s, std::uint64_t count, double energy_ratio, double fraction);
    /// Last progress line: "finished" for a completed run, "stopped" otherwise.
    void done(bool finished);
    double elapsed() const;
    /// The run's sampler: its measured cost per sample and remaining samples enter the ETA.
    void watch(const class Sampler* sampler) { sampler_ = sampler; }
    /// A resumed run: the ETA is measured from the first update on (the progress before the
    /// checkpoint was not made by this process).
    void resumed() { resumed_ = true; }

private:
    bool quiet_;
    std::string unit_, energy_label_;
    double last_fraction_ = 0.0;
    const class Sampler* sampler_ = nullptr;
    bool started_ = false, resumed_ = false;
    std::chrono::steady_clock::time_point first_ = std::chrono::steady_clock::now();
    double first_fraction_ = 0.0, first_sample_wall_ = 0.0; // at the first update (a resume starts late)
    std::size_t first_samples_ = 0;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
    std::uint64_t last_count_ = 0;
    bool printed_ = false;
};

/// Sampling bookkeeping shared by the engines: next sample time, observers, snapshots.
class Sampler {
public:
    Sampler(const Scene& scene, ObserverSet& observers, H5mdWriter& writer);
    /// Reduced time of the next sample, or of the next tally between samples
    /// (observers.tallies_per_sample > 1).
    double next_time() const { return next_; }
    /// Runs the observers on a state brought to exactly next_time() (reduced units, positions
    /// wrapped, in the user's particle order) and advances the schedule. Returns false when that
    /// time was a tally, which only the accumulating observers see; after a true sample (only)
    /// the engine resets its interval accumulators (virial).
    [[nodiscard]] bool take(double time, std::span<const Vec3> position, std::span<const Vec3> velocity,
              std::span<const Vec3> angular_velocity, std::span<const std::array<std::int32_t, 3>> image,
              double box_side, const EngineCounters& counters, bool final_sample = false);
    std::size_t taken() const { return index_; }
    double last_time() const { return last_; }
    /// Samples planned up to the schedule's horizon, and the wall time spent taking them so far.
    std::size_t planned() const { return schedule_.count(); }
    double wall_seconds() const { return wall_; }
    /// Times an engine's whole sample (streaming or interpolating the state, then take()) into
    /// wall_seconds(): hold the returned object for the duration; nested timers count once.
    class Timer {
    public:
        explicit Timer(Sampler& s) : s_(s), outer_(!s.timing_), t0_(std::chrono::steady_clock::now()) {
            s_.timing_ = true;
        }
        ~Timer() {
            if (!outer_) return;
            s_.timing_ = false;
            s_.wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
        }
        Timer(const Timer&) = delete;
        Timer& operator=(const Timer&) = delete;

    private:
        Sampler& s_;
        bool outer_;
        std::chrono::steady_clock::time_point t0_;
    };
    [[nodiscard]] Timer timer() { return Timer(*this); }
    /// When this process took its first sample (the engine's set-up is done by then).
    std::chrono::steady_clock::time_point first_taken() const { return first_taken_; }
    void save(CheckpointWriter& w) const;
    /// Continues after the last sample taken before the checkpoint. When the stop condition
    /// changed on resume, the checkpointed run's spacing is carried on to the new horizon.
    void load(const CheckpointReader& r);

private:
    void advance_past_last();
    double tally_time() const; // of tally number tally_ in the current interval
    const Scene& scene_;
    ObserverSet& observers_;
    H5mdWriter& writer_;
    SampleSchedule schedule_;
    Units units_;
    std::size_t index_ = 0, snapshot_every_ = 1;
    double next_ = 0.0, last_ = 0.0, wall_ = 0.0;
    std::size_t tallies_ = 1, tally_ = 0; // tallies per sample interval; the next one's number
    double next_sample_ = 0.0;
    std::chrono::steady_clock::time_point first_taken_{};
    bool took_ = false, timing_ = false;
};

/// Writes checkpoints on a simulated-time or wall-clock schedule and on SIGINT/SIGTERM.
/// Engines call due() every few thousand events or steps (cheap) and, when it says so, write()
/// with their own part of the state; after a signal write() throws Interrupted.
class Checkpointer {
public:
    Checkpointer(std::string path, double every_reduced, double every_wall_s, std::string_view engine,
                 const Scene& scene, ObserverSet& observers, Sampler& sampler, H5mdWriter& writer,
                 std::string run_id = {});
    bool due(double t_reduced) const;
    template <class F> void write(double t_reduced, F&& engine_part) {
        write_start_ = std::chrono::steady_clock::now();
        CheckpointWriter w;
        engine_part(w);
        write_common(w, t_reduced);
    }
    std::size_t written() const { return written_; }
    const std::string& path() const { return path_; }
    /// The run's --summary path, kept in each checkpoint so that a resume writes the same summary.
    void set_summary(std::string path) { summary_ = std::move(path); }
    /// Continues the simulated-time schedule after a checkpoint at t (reduced) on resume.
    void resume_after(double t_reduced);
    static void install_signal_handlers();
    static bool signalled();

private:
    void write_common(CheckpointWriter& w, double t_reduced);
    std::string path_;
    double every_ = 0, every_wall_ = 0, next_ = 0, last_cost_ = 0; // last_cost_: s the last write took
    std::string engine_, run_id_, summary_;
    const Scene& scene_;
    ObserverSet& observers_;
    Sampler& sampler_;
    H5mdWriter& writer_;
    std::chrono::steady_clock::time_point last_wall_ = std::chrono::steady_clock::now(), write_start_ = last_wall_;
    std::size_t written_ = 0;
};

struct RunSetup {
    const Scene& scene;
    ParticleState& state;
    ObserverSet& observers;
    Sampler& sampler;
    Progress& progress;
    EngineResult& result;
    Checkpointer* checkpointer = nullptr;   // null: no checkpoints
    const CheckpointReader* resume = nullptr; // non-null: continue from this checkpoint
    int threads = 1;                          // --threads (engines with max_threads > 1)
};

/// One impact angle of `ENGINE impact`: a binary collision integrated by the engine, over the
/// phases of first contact within a step, against the contact model's own outcome.
struct ImpactRow {
    double angle_deg = 0;           // between the relative velocity and the line of centres
    double restitution_mean = 0, restitution_rms_error = 0, restitution_worst_error = 0;
    double beta_mean = 0, beta_rms_error = 0, beta_worst_error = 0;
    double restitution_model = 0;   // the model's restitution (dt -> 0)
    double beta_model = 0;          // the model's beta (dt -> 0)
    double beta_sliding = 0;        // Walton's gross-sliding beta (-1 when smooth)
    double steps_per_contact = 0;   // t_c / dt
};

struct EngineInfo {
    std::string_view name;
    void (*run)(RunSetup&);
    /// Engine-specific validation of a parsed scene (throws ConfigError).
    void (*validate)(const Scene&);
    /// Engine-specific lines for `check`.
    std::string (*describe)(const Scene&);
    /// The most threads `run --threads` may ask for (0: no limit), and why not more.
    int max_threads = 1;
    std::string_view serial_reason = "it is serial";
    /// Engine-specific warnings about a valid scene (an under-resolved step), for check and run.
    std::vector<std::string> (*warnings)(const Scene&) = nullptr;
    /// `impact`: binary collisions at these angles (degrees) and phases, at the scene's step;
    /// null when the engine has no step to resolve a contact with.
    std::vector<ImpactRow> (*impact)(const Scene&, const std::vector<double>&, int) = nullptr;
};

/// What `ENGINE run` is asked to do: the command line's options, and the Python module's.
struct RunOptions {
    std::string scene;            // scene file, or
    std::string scene_text;       // the scene itself, TOML (when scene is empty)
    std::string scene_name = "<scene>"; // what errors call scene_text
    std::vector<std::string> sets; // KEY=VALUE overrides, in order
    std::string output, summary, checkpoint, resume;
    double checkpoint_every = 0, checkpoint_wall = 0;
    bool quiet = false, overwrite = false;
    int threads = 1;
};

/// Runs a scene exactly as `ENGINE run` does (same validation, files, output and summary) and
/// returns its exit code: 0 done, 3 a physical/numerical failure, 1 interrupted or an I/O
/// failure (the summary says which). Bad input throws ConfigError before any file is touched.
/// SIGINT/SIGTERM handlers are installed for the run (the caller restores its own).
int run_scene(const RunOptions& options, const EngineInfo& engine);

int cli_main(int argc, char** argv, const EngineInfo& engine);

} // namespace gg
