#pragma once
// H5MD 1.1 writer (units module, SI). Layout (docs/output.md):
//   /h5md                      version [1,1], author, creator, modules/units
//   /particles/all/box         dimension, boundary, edges {step,time,value}
//   /particles/all/{position,image,velocity,angular_velocity} {step,time,value} snapshots
//   /particles/all/{radius,mass,id}                          time-independent
//   /observables/<name>/{step,time,value}                    flat, one element per observable
//   /observables/<name>        (time-independent data such as bin edges: a plain dataset)
//   /parameters                scene_verbatim, scene_resolved, seed, engine, version, git_revision
// Every sample is flushed, so a killed run leaves a readable file up to the last sample.
#include <map>
#include <memory>
#include <string>

#include "io/checkpoint.hpp"
#include "io/h5.hpp"
#include "observer.hpp"
#include "particle_state.hpp"

namespace gg {

class H5mdWriter final : public ObservableSink {
public:
    /// Creates a new file (IoError if `path` exists: the driver decides what may be replaced).
    /// `run_id` names the run in /parameters/run_id, so that a resume can tell its own output.
    H5mdWriter(const std::string& path, const Scene& scene, std::string_view engine, std::string_view run_id = {});
    /// Reopens the file of an interrupted run and cuts every series back to the frame counts
    /// recorded in its checkpoint, so that appending continues exactly where it stopped.
    H5mdWriter(const std::string& path, const Scene& scene, const CheckpointReader& checkpoint);
    /// Closes the file and gives back the room reserved past its end (ensure_room).
    ~H5mdWriter() override;
    H5mdWriter(const H5mdWriter&) = delete;
    H5mdWriter& operator=(const H5mdWriter&) = delete;
    /// Refuses (ConfigError, touching nothing) an output that cannot continue the run of this
    /// checkpoint: another run's file (run id), or one with fewer frames than were checkpointed.
    static void check_resumable(const std::string& path, const CheckpointReader& checkpoint);
    /// After a failed write: gives up every HDF5 identifier without flushing or closing, so the
    /// file on disk stays as it was after the last successful flush (the process must then end
    /// without HDF5's exit handler, which would flush: see cli_main).
    void abandon();
    /// Frame counts of every series, for the checkpoint.
    void save(CheckpointWriter& w) const;

    void scalar(std::string_view name, std::int64_t step, double time, double value,
                std::string_view unit) override;
    void vector(std::string_view name, std::int64_t step, double time, std::span<const double> value,
                std::string_view unit) override;
    void fixed(std::string_view name, std::span<const double> value, std::string_view unit) override;
    void flush() override;
    /// A series of one value per sample of the series `like`, written whole at the end of a run
    /// (rewritten when a resumed run ends): its step and time are hard links to like's, as H5MD
    /// allows. `theory` (if given) names the theory on the group's "theory" attribute.
    void replace_aligned(std::string_view name, std::span<const double> value, std::string_view unit,
                         std::string_view like, std::string_view theory = {});
    /// Time-independent data that is rewritten when a resumed run finishes again.
    void replace_fixed(std::string_view name, std::span<const double> value, std::string_view unit);

    /// A particle snapshot: reduced-unit state (positions wrapped, with images) at time t [s].
    void snapshot(std::int64_t step, double time, std::span<const Vec3> position,
                  std::span<const std::array<std::int32_t, 3>> image, std::span<const Vec3> velocity,
                  std::span<const Vec3> angular_velocity);
    /// Adds a string to /parameters (e.g. the run status at the end).
    void parameter(const std::string& name, std::string_view value);
    const std::string& path() const { return path_; }

private:
    struct Series {
        h5::Handle group;
        h5::Extendible step, time, value;
    };
    Series& series(std::string_view name, std::vector<std::uint64_t> shape, std::string_view unit);
    void ensure_room();
    void open_snapshots(std::uint64_t frames);

    std::string path_;
    Units units_;
    std::size_t n_;
    h5::Handle file_, particles_, observables_, parameters_;
    std::map<std::string, Series, std::less<>> series_;
    struct Snapshots {
        h5::Handle position, image, velocity, angular, edges;
        h5::Extendible pos_step, pos_time, pos_value, img_value, vel_value, ang_value, box_value;
        // /particles/MDAnalysis (output.mdanalysis): positions and box matrix in nm, velocity and
        // step/time hard-linked to /particles/all's.
        h5::Handle md, md_box, md_position, md_edges;
        h5::Extendible md_pos_value, md_box_value;
        bool ready = false;
    } snaps_;
    bool rotation_;
    double box_side_; // m
    bool mdanalysis_ = false; // output.mdanalysis: /particles/MDAnalysis is written
    std::vector<double> buffer_;
    // Room kept ahead of the file's end (ensure_room): largest growth between two flushes seen,
    // the end of the space reserved so far, the file size at the last flush.
    std::uint64_t max_growth_ = 0, reserved_end_ = 0, last_size_ = 0;
};

} // namespace gg
