#pragma once
// The soft-sphere DEM engine: Walton-Braun normal + Cundall-Strack tangential contacts,
// velocity Verlet for translation and rotation, Verlet list with skin. One templated loop
// (engine_impl.hpp) on whether the scene has friction.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "driver.hpp"
#include "particle_state.hpp"
#include "scene.hpp"

namespace gg::softdem {

/// Counters and accumulators in reduced units.
struct Stats {
    std::uint64_t steps = 0, contacts = 0, rebuilds = 0;
    double skin = 0;            // of the current Verlet list (diameters)
    double dissipated = 0;      // cumulative
    double contact_energy = 0;  // recoverable elastic energy now
    double virial_total = 0;    // sum over steps of dt * sum_pairs r_ij . F_ij
    double max_overlap = 0;     // largest overlap seen (diameters)
};

struct Options {
    int threads = 1;           // OpenMP threads of the drift and pair-check loops
    double dt = 0.0;           // reduced; 0 = from the scene
    double skin = 0.0;         // diameters; 0 = from the scene (absent there: adaptive)
    double max_overlap = 0.05; // diameters
};

class Simulation {
public:
    virtual ~Simulation() = default;
    virtual void advance_steps(std::uint64_t n) = 0;
    virtual double time() const = 0;                 // reduced
    virtual ParticleState state() const = 0;
    virtual const Stats& stats() const = 0;
    /// Energy the thermostat has given the gas (reduced units; 0 without one).
    virtual double injected_energy() const { return 0.0; }
    virtual double time_step() const = 0;            // reduced
    virtual void run(RunSetup& setup) = 0;
    /// The complete dynamic state: load() after save() continues bit for bit.
    virtual void save(CheckpointWriter& w) const = 0;
    virtual void load(const CheckpointReader& r) = 0;
};

std::unique_ptr<Simulation> make_simulation(const Scene& scene, ParticleState initial, Options options = {});

/// The largest Verlet skin the box allows (the minimum image needs side > 2 (1 + skin)).
double max_skin(const Scene& scene);

void run(RunSetup& setup);
/// 0 (any number) when built with OpenMP, else 1.
int max_threads();
void validate(const Scene& scene);
/// The engine as the command line and the Python module drive it.
const EngineInfo& engine_info();
std::string describe(const Scene& scene);

/// A head-on binary collision integrated with the engine's step and normal model, over the
/// phases of first contact within a step: the realised restitution and its worst error.
struct BinaryCollision {
    double mean_restitution = 0, worst_error = 0, steps_per_contact = 0;
    bool integrated = true; // false above kIntegratedStepsPerContact (error < 1e-6)
};
inline constexpr double kIntegratedStepsPerContact = 2000.0;
BinaryCollision binary_collision(const Scene& scene);
/// The restitution binary_collision() aims at: contact.restitution, or the viscoelastic e at the
/// reference speed.
double binary_collision_target(const Scene& scene);
/// A restitution error above this is "under-resolved" (check and run warn).
inline constexpr double kResolvedRestitution = 1e-3;
/// Steps per contact that the warning recommends (measured to keep the error below the above).
inline constexpr double kResolvedStepsPerContact = 50.0;
/// A step coarser than this many steps per contact, or whose binary collision's mean realised e is
/// off by more than kMaxRestitutionBias, is refused unless softdem.coarse_step = true
/// (docs/theory.md 5.4: 0.01 in e is 6 % in the cooling rate 1 - e^2 at e = 0.85, the paper's middle
/// restitution, and ten times the error at which check and run already warn).
inline constexpr double kMinStepsPerContact = 5.0;
inline constexpr double kMaxRestitutionBias = 0.01;
/// Under shear, a contact longer than this fraction of the mean free time (or than this strain,
/// gamma t_c) is warned of: at 0.03 softdem's steady T was 1.8 % below edmd's (studies/shear).
inline constexpr double kShearContactFraction = 0.01;
/// Warnings about the scene (an under-resolved step), for check and run.
std::vector<std::string> warnings(const Scene& scene);

} // namespace gg::softdem
