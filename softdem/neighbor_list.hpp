#pragma once
// Verlet list over a cell grid: all pairs i < j closer than cutoff = sigma + skin, in CSR form
// (for each i its partners j > i, sorted). Per-pair contact history lives beside the pair list
// and survives rebuilds: the new list is merged with the old one per i. The engine rebuilds when
// any particle has moved more than skin/2 since the last build. Positions are wrapped; pairs use
// the minimum image, which needs a box side > 2 cutoff (checked by the engine set-up).
// A partner entry carries, in its sign bit, whether the pair is in contact (its history is
// live): the force loop skips a non-touching pair without reading its history.
// The slow twin for the tests is all_pairs_within().
#include <algorithm>
#include <vector>

#include "box.hpp"
#include "cell_list.hpp"
#include "vec3.hpp"

namespace gg::softdem {

template <class History> class NeighborList {
public:
    static constexpr int kLive = static_cast<int>(0x80000000u); // the sign bit
    static constexpr int index(int entry) { return entry & 0x7fffffff; }
    static constexpr bool live(int entry) { return entry < 0; }

    NeighborList(double side, double cutoff, std::size_t n)
        : box_{side}, cutoff_(cutoff), n_(n), cells_(side, n, cutoff) {
        start_.assign(n + 1, 0);
        new_start_.assign(n + 1, 0);
    }

    void build(const std::vector<Vec3>& x) {
        cells_.clear();
        cells_.insert_all(x);
        const double rc2 = cutoff_ * cutoff_;
        new_j_.clear();
        new_hist_.clear();
        for (std::size_t i = 0; i < n_; ++i) {
            mine_.clear();
            cells_.for_neighbors(x[i], static_cast<int>(i), x, [&](int j, const Vec3& d) {
                if (static_cast<std::size_t>(j) > i && norm2(d) < rc2) mine_.push_back(j);
            });
            std::sort(mine_.begin(), mine_.end());
            // Merge with the old sorted partners of i to carry the history over.
            int k = start_[i];
            const int k_end = start_[i + 1];
            for (int j : mine_) {
                while (k < k_end && index(j_[k]) < j) ++k;
                const bool same = k < k_end && index(j_[k]) == j;
                new_j_.push_back(same ? j_[k] : j); // with its live bit
                new_hist_.push_back(same ? hist_[k] : History{});
            }
            new_start_[i + 1] = static_cast<int>(new_j_.size());
        }
        // Swap rather than reallocate: the old buffers are reused by the next build.
        std::swap(start_, new_start_);
        std::swap(j_, new_j_);
        std::swap(hist_, new_hist_);
        ++builds_;
    }

    /// Renumbers the particles: particle i becomes new_index[i]. Pairs in contact survive with
    /// their history (the next build() merges them as usual).
    void renumber(const std::vector<int>& new_index) {
        struct Entry {
            int a, b;
            History h;
        };
        std::vector<Entry> kept;
        for (std::size_t i = 0; i < n_; ++i)
            for (int k = start_[i]; k < start_[i + 1]; ++k)
                if (live(j_[k])) {
                    const int a = new_index[i], b = new_index[index(j_[k])];
                    kept.push_back({std::min(a, b), std::max(a, b) | kLive, hist_[k]});
                }
        std::sort(kept.begin(), kept.end(), [](const Entry& x, const Entry& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
        std::fill(start_.begin(), start_.end(), 0);
        j_.clear();
        hist_.clear();
        for (const auto& e : kept) {
            ++start_[e.a + 1];
            j_.push_back(e.b);
            hist_.push_back(e.h);
        }
        for (std::size_t i = 0; i < n_; ++i) start_[i + 1] += start_[i];
    }

    /// Replaces the list and its history (a resumed run).
    void restore(std::vector<int> start, std::vector<int> partners, std::vector<History> history) {
        start_ = std::move(start);
        j_ = std::move(partners);
        hist_ = std::move(history);
    }
    std::size_t pairs() const { return j_.size(); }
    /// The partner of list entry k (without the live bit).
    int partner(std::size_t k) const { return index(j_[k]); }
    std::size_t builds() const { return builds_; }
    const std::vector<int>& start() const { return start_; }
    const std::vector<int>& partners() const { return j_; } // with live bits
    std::vector<int>& partners() { return j_; }
    std::vector<History>& history() { return hist_; }
    const std::vector<History>& history() const { return hist_; }

private:
    PeriodicBox box_;
    double cutoff_;
    std::size_t n_;
    CellList cells_;
    std::vector<int> start_, j_, new_start_, new_j_, mine_;
    std::vector<History> hist_, new_hist_;
    std::size_t builds_ = 0;
};

/// All pairs i < j within the cutoff, by brute force (the twin of NeighborList::build).
inline std::vector<std::pair<int, int>> all_pairs_within(const std::vector<Vec3>& x, double side, double cutoff) {
    const PeriodicBox box{side};
    std::vector<std::pair<int, int>> out;
    for (std::size_t i = 0; i < x.size(); ++i)
        for (std::size_t j = i + 1; j < x.size(); ++j)
            if (norm2(box.minimum_image(x[j] - x[i])) < cutoff * cutoff)
                out.emplace_back(static_cast<int>(i), static_cast<int>(j));
    return out;
}

} // namespace gg::softdem
