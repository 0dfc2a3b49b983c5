#pragma once
// The soft-sphere contact model: a normal part (Walton-Braun) and, for frictional scenes, a
// tangential part (Cundall-Strack). Each part declares the per-contact history it needs; the
// force loop (engine_impl.hpp) is a template on `kFriction`, so a frictionless scene compiles
// without tangential history, torques or angular velocities.
#include "models/cundall_strack.hpp"
#include "models/walton_braun.hpp"

namespace gg::softdem {

/// Per-contact history of the normal part.
/// Whether the pair is in contact lives in the neighbour list (NeighborList::live).
struct NormalHistory {
    double max_overlap = 0.0;
};
/// Per-contact history of the tangential part (frictional scenes only).
struct TangentialHistory {
    Vec3 xi{};
};

struct ContactModel {
    WaltonBraun normal;
    CundallStrack tangential;
};

} // namespace gg::softdem
