#pragma once
// The soft-sphere contact model: a normal part (Walton-Braun or viscoelastic Hertz) and, for
// frictional scenes, a tangential part (Cundall-Strack beside Walton-Braun, the Mindlin-type
// spring beside the Hertz contact). Each part declares the per-contact history it needs; the
// force loop (engine_impl.hpp) is a template on `kFriction`, so a frictionless scene compiles
// without tangential history, torques or angular velocities.
#include "models/cundall_strack.hpp"
#include "models/hertz_viscoelastic.hpp"
#include "models/mindlin.hpp"
#include "models/walton_braun.hpp"

namespace gg::softdem {

/// Per-contact history of the normal part.
/// Whether the pair is in contact lives in the neighbour list (NeighborList::live).
struct NormalHistory {
    double max_overlap = 0.0; // Walton-Braun; the viscoelastic Hertz contact keeps its previous force here
};
/// The parts are the loop's template parameters: Walton-Braun with Cundall-Strack (the paper's),
/// or the viscoelastic Hertz contact with the Mindlin-type spring (contact.model = "viscoelastic").
/// The tangential part's per-contact history is its own `History` (frictional scenes only).
template <class Normal, class Tangential = CundallStrack> struct ContactModelOf {
    Normal normal;
    Tangential tangential;
};
using ContactModel = ContactModelOf<WaltonBraun>;

} // namespace gg::softdem
