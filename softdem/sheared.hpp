#pragma once
// The sheared loops of softdem (sheared.cpp): Walton-Braun (and Cundall-Strack) spheres of one
// size between Lees-Edwards boundaries (theory.md 12).
#include <memory>

#include "contact_model.hpp"
#include "engine.hpp"

namespace gg::softdem {

std::unique_ptr<Simulation> make_sheared(const Scene& s, ParticleState initial, const ContactModel& model, double dt,
                                         double skin, double max_overlap, double dt_si, int threads);

} // namespace gg::softdem
