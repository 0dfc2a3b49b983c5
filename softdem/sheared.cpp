// The sheared loops (Lees-Edwards boundaries, theory.md 12), in their own translation unit so that
// the unsheared loops of engine.cpp compile exactly as before.
#include "sheared.hpp"

#include "engine_impl.hpp"

namespace gg::softdem {

std::unique_ptr<Simulation> make_sheared(const Scene& s, ParticleState initial, const ContactModel& model, double dt,
                                         double skin, double max_overlap, double dt_si, int threads) {
    const LeesEdwards le{initial.box_side, s.shear.rate * s.units().time()};
    if (s.rough())
        return std::make_unique<Loop<true, WaltonBraun, CundallStrack, NoForcing, EqualSpheres, LeesEdwards>>(
            s, std::move(initial), model, dt, skin, max_overlap, s.derived.contact_duration, dt_si, threads, NoForcing{},
            EqualSpheres{}, le);
    return std::make_unique<Loop<false, WaltonBraun, CundallStrack, NoForcing, EqualSpheres, LeesEdwards>>(
        s, std::move(initial), model, dt, skin, max_overlap, s.derived.contact_duration, dt_si, threads, NoForcing{},
        EqualSpheres{}, le);
}

} // namespace gg::softdem
