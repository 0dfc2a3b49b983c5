#pragma once
// Cell-order renumbering shared by both engines: neighbours close in memory for large systems.
#include <algorithm>
#include <numeric>
#include <vector>

namespace gg {

/// The order that sorts particles by their cell key (stable: ties keep their index order).
inline std::vector<int> order_by_key(const std::vector<int>& key) {
    std::vector<int> order(key.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
    return order;
}

/// v[k] = old v[order[k]] for every per-particle array of the right length (others untouched).
template <class... V> void permute(const std::vector<int>& order, V&... arrays) {
    auto one = [&](auto& v) {
        if (v.size() != order.size()) return;
        auto copy = v;
        for (std::size_t k = 0; k < order.size(); ++k) v[k] = copy[order[k]];
    };
    (one(arrays), ...);
}

} // namespace gg
