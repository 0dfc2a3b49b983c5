#pragma once
// Observers: what both engines report, measured by the same code.
//
// An observer declares its Needs; the engine provides only what some observer asked for (the
// collision virial, rotation). At each scheduled time the engine brings the full state to that
// exact time (without changing its own trajectory) and calls sample(). Everything handed over is
// in reduced units (Units converts); observers write SI values to an ObservableSink.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "io/checkpoint.hpp"
#include "scene.hpp"
#include "units.hpp"
#include "vec3.hpp"

namespace gg {

struct Needs {
    bool virial = false; // collision (edmd) or contact (softdem) virial per sample interval
    Needs& operator|=(const Needs& o) {
        virial |= o.virial;
        return *this;
    }
};

/// Counters the engines keep for observers (reduced units, physical scale).
struct EngineCounters {
    std::uint64_t events = 0;     // edmd events or softdem steps
    std::uint64_t collisions = 0; // binary collisions (edmd) or contacts begun (softdem)
    double dissipated_energy = 0; // cumulative
    double contact_energy = 0;    // recoverable elastic energy stored in contacts (softdem)
    double virial = 0;            // sum of r_ij . impulse_ij (edmd) or dt r_ij . F_ij (softdem)
                                  // since the previous sample; reset by the engine after sampling
    double injected_energy = 0;   // cumulative energy given by the thermostat or the sheared boundaries (0 without)
    std::array<double, 9> stress{}; // sheared runs: sum of r_ij (x) impulse_i (edmd) or dt r_ij (x) F_i (softdem)
                                    // since the previous sample, row-major; reset like the virial
    std::span<const std::uint64_t> pair_collisions; // mixtures: cumulative collisions per pair of species
                                                    // (SpeciesTable::pair_index); empty otherwise
};

struct SampleContext {
    std::size_t index = 0;   // sample number
    std::int64_t step = 0;   // events or steps, the H5MD "step"
    double time = 0.0;       // reduced
    double interval = 0.0;   // reduced time since the previous sample
    std::span<const Vec3> position;         // wrapped into [0, L)
    std::span<const Vec3> velocity;         // sheared runs: the peculiar velocity (theory.md 12.3)
    std::span<const Vec3> angular_velocity; // empty without rotation
    std::span<const Vec3> lab_velocity;     // sheared runs: the velocity in the box frame; empty otherwise
    double box_side = 0.0;
    EngineCounters counters;
    bool final_sample = false; // the run's last sample (accumulating observers write there too)
};

/// Destination of observables (the H5MD writer, or an in-memory sink in tests).
class ObservableSink {
public:
    virtual ~ObservableSink() = default;
    virtual void scalar(std::string_view name, std::int64_t step, double time, double value,
                        std::string_view unit) = 0;
    virtual void vector(std::string_view name, std::int64_t step, double time,
                        std::span<const double> value, std::string_view unit) = 0;
    /// Time-independent data (bin edges, r grid).
    virtual void fixed(std::string_view name, std::span<const double> value, std::string_view unit) = 0;
    virtual void flush() {}
};

class Observer {
public:
    virtual ~Observer() = default;
    virtual std::string_view name() const = 0;
    virtual Needs needs() const { return {}; }
    virtual void sample(const SampleContext& ctx, ObservableSink& sink) = 0;
    /// Observers that also accumulate between samples (observers.tallies_per_sample): tally() gets
    /// the state at each extra time, writes nothing, and must not depend on ctx.interval or the
    /// engine's interval counters (they are not reset there).
    virtual bool tallies() const { return false; }
    virtual void tally(const SampleContext&) {}
    /// Accumulators that a resumed run needs (prefix: "observer.<name>.").
    virtual void save(CheckpointWriter&) const {}
    virtual void load(const CheckpointReader&) {}
};

/// Every observer of a run; the factory reads the scene's [observers] switches.
class ObserverSet {
public:
    ObserverSet(const Scene& scene);
    Needs needs() const { return needs_; }
    void sample(const SampleContext& ctx, ObservableSink& sink);
    /// The state at a tally time between samples, for the observers that accumulate there.
    void tally(const SampleContext& ctx);
    /// The energy series kept for the end-of-run fits (time s, E_tr J, E_rot J).
    const std::vector<double>& times() const { return times_; }
    const std::vector<double>& translational() const { return e_tr_; }
    const std::vector<double>& rotational() const { return e_rot_; }
    const std::vector<double>& collisions_per_particle() const { return coll_; }
    /// Driven scenes (thermostat): the series of one of kSteadySeries, kept for the summary's
    /// steady-state averages (nullptr otherwise, or if its observer is off).
    const std::vector<double>* steady_series(std::string_view name) const;
    static constexpr std::string_view kSteadySeries[] = {"temperature_translational", "sonine_a2", "sonine_a3",
                                                         "pressure", "collision_rate", "temperature_rotational",
                                                         "temperature_ratio", "shear_viscosity",
                                                         "normal_stress_difference_1", "normal_stress_difference_2",
                                                         "temperature_scaled", "viscosity_scaled", "profile_chi2",
                                                         "shear_stress", "transverse_velocity_mode"};
    /// The transverse velocity mode at k_min in units of its equipartition value (observers.structure), kept
    /// in every scene: the summary warns when it grows, the homogeneous state lost (nullptr if off).
    const std::vector<double>* transverse_mode_series() const { return steady_series("transverse_velocity_mode"); }
    /// Mixtures: the series of T_1/T_0 (two species; nullptr otherwise), for the summary.
    const std::vector<double>* ratio_series() const { return steady_series("temperature_ratio"); }
    std::size_t size() const { return observers_.size(); }
    void save(CheckpointWriter& w) const;
    void load(const CheckpointReader& r);

private:
    std::vector<std::unique_ptr<Observer>> observers_;
    Needs needs_;
    Units units_;
    double n_ = 1.0;
    std::vector<double> times_, e_tr_, e_rot_, coll_;
    bool driven_ = false;
    std::vector<double> mass_; // mixtures: each sphere's reduced mass (empty: all 1)
    std::vector<double> inertia_; // mixtures: each sphere's reduced moment of inertia (empty: all 1/10)
    std::vector<std::vector<double>> steady_; // one per kSteadySeries (driven and sheared scenes, mixtures)
    double shear_rate_ = 0.0;                 // reduced; 0 without shear
    std::vector<Vec3> peculiar_;              // sheared runs: the peculiar velocities of the sample
    SampleContext peculiar(const SampleContext& in);
    std::vector<char> steady_seen_;
    std::vector<char> steady_wanted_; // which of kSteadySeries this scene keeps
};

} // namespace gg
