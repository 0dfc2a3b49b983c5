#pragma once
// Forcing policies of the event loop, its second template parameter (engine_impl.hpp): none (free
// cooling; the loop compiles exactly as without the parameter), or the white-noise thermostat as
// pair kicks (docs/theory.md 10).
//
// Pair kicks: at regular times, every `interval`, a random pair (i, j) of distinct spheres gets
// velocity changes +d and -d, d Gaussian with standard deviation `sigma` per component. Momentum
// is conserved kick by kick, and each sphere is kicked at the rate 2/(N interval), so every
// velocity component diffuses with D = sigma^2 / (N interval) (the thermostat's noise) in the
// white-noise limit of many small kicks per collision; the flight between kicks stays exact. Only
// the two spheres' predictions change, as after a collision: a kick costs what a collision
// costs, where kicking all N spheres at once would rebuild every prediction.
#include <array>
#include <cstdint>

#include "rng.hpp"

namespace gg::edmd {

struct NoForcing {
    static constexpr bool kActive = false;
};

struct PairKicks {
    static constexpr bool kActive = true;
    double interval = 0; // reduced time between pair kicks
    double sigma = 0;    // reduced velocity: std of each component of a kick
    Rng rng{0};
    double next = 0;     // reduced time of the next kick
    double injected = 0; // reduced energy given to the gas (m = 1)
};

} // namespace gg::edmd
