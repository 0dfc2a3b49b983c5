#pragma once
// Forcing policies of the event loop, its second template parameter (engine_impl.hpp): none (free
// cooling; the loop compiles exactly as without the parameter), or the white-noise thermostat as
// pair kicks (docs/theory.md 10.1).
//
// Pair kicks in rounds: at regular times, every `interval`, a pair (i, j) of distinct spheres gets
// velocity changes +d and -d, d Gaussian with standard deviation `sigma` per component. The pairs
// are drawn from a stream of random permutations of the N spheres taken two at a time, so every
// sphere is kicked exactly once per round of N/2 kicks (its kicks come at intervals between 0 and
// two rounds, never in Poisson bunches): over a time t a sphere receives t/round kicks to within
// one, so its velocity increment is Gaussian (a sum of Gaussians of a nearly fixed count), as
// Gaussian white noise gives. Drawing each pair at random instead makes the count Poisson and the
// increment a compound Poisson variable whose excess kurtosis ~ 3/(kicks per collision) biases
// the steady a2 upward (+0.010 at e = 0.5 and 10 kicks per collision; docs/theory.md 10.1).
// Momentum is conserved kick by kick; every velocity component diffuses with
// D = sigma^2 / (N interval) in the limit of many kicks per collision; the flight between kicks
// stays exact. Only the two spheres' predictions change, as after a collision: a kick costs what a
// collision costs, where kicking all N spheres at once would rebuild every prediction.
#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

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
    std::vector<int> order; // the current round's permutation of the spheres (internal indices)
    std::size_t pos = 0;    // the next sphere of the round to be kicked

    /// The next pair of the stream. An odd N lets a pair straddle two rounds; should the new
    /// round open with the sphere just drawn, its first two entries swap (a sphere never
    /// kicks itself), which keeps the count per round exact.
    std::pair<int, int> next_pair() {
        const int i = draw();
        if (pos == order.size()) {
            shuffle();
            if (order[0] == i) std::swap(order[0], order[1]);
        }
        return {i, draw()};
    }
    /// Internal renumbering (edmd reorders spheres in cell order): `old_of_new[k]` is the old index
    /// of the sphere now at k.
    void renumber(const std::vector<int>& old_of_new) {
        std::vector<int> new_of_old(old_of_new.size());
        for (std::size_t k = 0; k < old_of_new.size(); ++k) new_of_old[static_cast<std::size_t>(old_of_new[k])] = static_cast<int>(k);
        for (int& s : order) s = new_of_old[static_cast<std::size_t>(s)];
    }
    /// A fresh round for n spheres (the first is drawn at the first kick).
    void start(std::size_t n) {
        order.resize(n);
        for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<int>(k);
        pos = n;
    }

private:
    int draw() {
        if (pos == order.size()) shuffle();
        return order[pos++];
    }
    void shuffle() { // Fisher-Yates with the toolkit's own generator (reproducible across toolchains)
        for (std::size_t k = order.size() - 1; k > 0; --k) std::swap(order[k], order[rng.below(k + 1)]);
        pos = 0;
    }
};

} // namespace gg::edmd
