#pragma once
// Trajectories for viewers: the particle snapshots of an H5MD output written frame by frame as
// extended XYZ (OVITO, ASE, VMD's plugin read it) or as a LAMMPS text dump (OVITO, VMD, LAMMPS'
// own read_dump). SI units throughout, as in the H5MD file (docs/output.md, "Export").
#include <cstdint>
#include <string>
#include <vector>

namespace gg {

enum class ExportFormat { ExtendedXyz, LammpsDump };

struct ExportOptions {
    ExportFormat format = ExportFormat::ExtendedXyz;
    std::string input, output; // output "-": stdout
    /// Which snapshots: empty = all; negative indices count from the end (-1 = last).
    std::vector<std::int64_t> frames;
    bool overwrite = false; // replace an existing output file
};

/// Writes the snapshots; returns how many frames were written. IoError if the input cannot be
/// read as the project's H5MD or the output cannot be written; ConfigError for a frame index
/// out of range.
std::size_t export_trajectory(const ExportOptions& options);

} // namespace gg
