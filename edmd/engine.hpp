#pragma once
// The event-driven hard-sphere engine. One templated loop (engine_impl.hpp) per collision rule;
// the rule is chosen once per run from the scene by the table in engine.cpp.
#include <cstdint>
#include <memory>
#include <vector>

#include "driver.hpp"
#include "particle_state.hpp"
#include "scene.hpp"

namespace gg::edmd {

struct CollisionRecord {
    double time; // reduced physical time
    int i, j;
};

/// Counters and accumulators in reduced physical units.
struct Stats {
    std::uint64_t events = 0, collisions = 0, crossings = 0, invalid = 0, rescalings = 0;
    double dissipated = 0;   // cumulative energy loss
    double virial_total = 0; // cumulative collision virial sum J.r_ij
};

class Simulation {
public:
    virtual ~Simulation() = default;
    /// Processes events up to reduced physical time t (no sampling); the state is then at t.
    virtual void advance_to(double t) = 0;
    /// Processes exactly n more collisions.
    virtual void advance_collisions(std::uint64_t n) = 0;
    /// Current reduced physical time.
    virtual double time() const = 0;
    /// The state streamed to time(), velocities in physical scale.
    virtual ParticleState state() const = 0;
    virtual const Stats& stats() const = 0;
    /// Energy the thermostat has given the gas (reduced units; 0 without one).
    virtual double injected_energy() const { return 0.0; }
    /// Records every collision (time, i, j) into `log` (nullptr: stop recording).
    virtual void record_collisions(std::vector<CollisionRecord>* log) = 0;
    /// The full run with sampling, stop conditions, collapse detection and progress.
    virtual void run(RunSetup& setup) = 0;
    /// The complete dynamic state: load() after save() continues bit for bit.
    virtual void save(CheckpointWriter& w) const = 0;
    virtual void load(const CheckpointReader& r) = 0;
};

struct Options {
    double rescale_threshold = 1e-6; // 0: never rescale
    double collapse_rate_ratio = 1e3;
    bool virial = true;
};

/// Builds the simulation for a scene and its initial state (reduced units).
std::unique_ptr<Simulation> make_simulation(const Scene& scene, ParticleState initial, Options options);
std::unique_ptr<Simulation> make_simulation(const Scene& scene, ParticleState initial);

/// Names of the instantiated loops, for `check` and the docs: "smooth", "rough", "smooth+tc", ...
const char* loop_name(const Scene& scene);

void run(RunSetup& setup);
void validate(const Scene& scene);
/// The engine as the command line and the Python module drive it.
const EngineInfo& engine_info();
std::string describe(const Scene& scene);

} // namespace gg::edmd
