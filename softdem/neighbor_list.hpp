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
#include <cmath>
#include <vector>

#include "box.hpp"
#include "lees_edwards.hpp"
#include "vec3.hpp"

namespace gg::softdem {

template <class History> class NeighborList {
public:
    static constexpr int kLive = static_cast<int>(0x80000000u); // the sign bit
    static constexpr int index(int entry) { return entry & 0x7fffffff; }
    static constexpr bool live(int entry) { return entry < 0; }

    NeighborList(double side, double cutoff, std::size_t n) : box_{side}, cutoff_(cutoff), n_(n) {
        start_.assign(n + 1, 0);
        new_start_.assign(n + 1, 0);
    }

    /// Builds the list for wrapped positions x (all pairs closer than the cutoff), carrying the
    /// history of pairs already listed. A new cutoff may be given (adaptive skin).
    void build(const std::vector<Vec3>& x, double cutoff = 0.0) {
        if (cutoff > 0.0) cutoff_ = cutoff;
        find_pairs(x);
        assemble();
    }
    /// The same under Lees-Edwards boundaries at image offset o (theory.md 12.2).
    void build_sheared(const std::vector<Vec3>& x, double cutoff, const LeesEdwards& le, double o) {
        cutoff_ = cutoff;
        find_pairs_sheared(x, le, o);
        assemble();
    }

private:
    void assemble() {
        // Pairs (a < b) into CSR by a, each row sorted by b.
        std::fill(new_start_.begin(), new_start_.end(), 0);
        for (const auto& p : found_) ++new_start_[p.a + 1];
        for (std::size_t i = 0; i < n_; ++i) new_start_[i + 1] += new_start_[i];
        row_fill_.assign(new_start_.begin(), new_start_.end() - 1);
        new_j_.resize(found_.size());
        for (const auto& p : found_) new_j_[row_fill_[p.a]++] = p.b;
        new_hist_.resize(found_.size());
        for (std::size_t i = 0; i < n_; ++i) {
            const int r0 = new_start_[i], r1 = new_start_[i + 1];
            for (int r = r0 + 1; r < r1; ++r) // insertion sort: rows are short
                for (int q = r; q > r0 && new_j_[q - 1] > new_j_[q]; --q) std::swap(new_j_[q - 1], new_j_[q]);
            // Merge with the old sorted partners of i to carry the history over.
            int k = start_[i];
            const int k_end = start_[i + 1];
            for (int r = r0; r < r1; ++r) {
                const int j = new_j_[r];
                while (k < k_end && index(j_[k]) < j) ++k;
                const bool same = k < k_end && index(j_[k]) == j;
                if (same) new_j_[r] = j_[k]; // with its live bit
                new_hist_[r] = same ? hist_[k] : History{};
            }
        }
        // Swap rather than reallocate: the old buffers are reused by the next build.
        std::swap(start_, new_start_);
        std::swap(j_, new_j_);
        std::swap(hist_, new_hist_);
        fill_owners();
        ++builds_;
    }

public:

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
        fill_owners();
    }

    /// Replaces the list and its history (a resumed run).
    void restore(std::vector<int> start, std::vector<int> partners, std::vector<History> history) {
        start_ = std::move(start);
        j_ = std::move(partners);
        hist_ = std::move(history);
        fill_owners();
    }
    std::size_t pairs() const { return j_.size(); }
    /// The partner of list entry k (without the live bit).
    int partner(std::size_t k) const { return index(j_[k]); }
    std::size_t builds() const { return builds_; }
    const std::vector<int>& start() const { return start_; }
    /// The first particle (the row) of each list entry.
    const std::vector<int>& owners() const { return owner_; }
    const std::vector<int>& partners() const { return j_; } // with live bits
    std::vector<int>& partners() { return j_; }
    std::vector<History>& history() { return hist_; }
    const std::vector<History>& history() const { return hist_; }

    double cutoff() const { return cutoff_; }
    void set_cutoff(double c) { cutoff_ = c; }
    /// Pairs of the last build closer than 1 (one diameter: in contact).
    std::size_t touching() const { return touching_; }

private:
    void fill_owners() {
        owner_.resize(j_.size());
        for (std::size_t i = 0; i < n_; ++i)
            std::fill(owner_.begin() + start_[i], owner_.begin() + start_[i + 1], static_cast<int>(i));
    }

    struct Pair {
        int a, b; // a < b
    };

    /// Particles sorted into m^3 cells (a counting sort, positions copied in cell order).
    void sort_into_cells(const std::vector<Vec3>& x, int m) {
        const double inv_w = m / box_.side;
        const std::size_t cells = static_cast<std::size_t>(m) * m * m;
        cell_start_.assign(cells + 1, 0);
        cell_of_.resize(n_);
        for (std::size_t i = 0; i < n_; ++i) {
            auto c = [&](double v) { return std::clamp(static_cast<int>(v * inv_w), 0, m - 1); };
            const int cell = (c(x[i].z) * m + c(x[i].y)) * m + c(x[i].x);
            cell_of_[i] = cell;
            ++cell_start_[cell + 1];
        }
        for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
        row_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
        sorted_id_.resize(n_);
        sorted_x_.resize(n_);
        for (std::size_t i = 0; i < n_; ++i) {
            const int slot = row_fill_[cell_of_[i]]++;
            sorted_id_[slot] = static_cast<int>(i);
            sorted_x_[slot] = x[i];
        }
    }

    /// All pairs closer than the cutoff into found_: particles sorted into cells at least one
    /// cutoff wide (a counting sort, positions copied in cell order), then each cell against
    /// itself and its 13 "forward" neighbours, with the periodic shift of each neighbour cell
    /// known in advance (no minimum image per candidate). Fewer than 3 cells per side: all pairs
    /// with the minimum image.
    void find_pairs(const std::vector<Vec3>& x) { find_pairs_in<false>(x, LeesEdwards{}, 0.0); }
    /// The same under Lees-Edwards boundaries at image offset o: neighbours across the sliding
    /// boundary y = 0 / L are not the cells above but, for a cell of the top layer, the 4 x 3 cells
    /// of the bottom layer that the offset brings within reach (x cells cx - 2 - s to cx + 1 - s for
    /// s = floor(o / w)): each such pair is found once, from the top cell, with the sheared minimum
    /// image. Needs 4 cells per side (else all pairs).
    void find_pairs_sheared(const std::vector<Vec3>& x, const LeesEdwards& le, double o) {
        find_pairs_in<true>(x, le, o);
    }
    template <bool kSheared> void find_pairs_in(const std::vector<Vec3>& x, const LeesEdwards& le, double o) {
        found_.clear();
        touching_ = 0;
        const double rc2 = cutoff_ * cutoff_;
        const double L = box_.side;
        const int m = static_cast<int>(std::floor(L / cutoff_));
        auto image = [&](Vec3 d) {
            if constexpr (kSheared) le.minimum_image(d, o);
            else d = box_.minimum_image(d);
            return d;
        };
        if (m < (kSheared ? 4 : 3)) {
            for (std::size_t i = 0; i < n_; ++i)
                for (std::size_t j = i + 1; j < n_; ++j)
                    if (const double r2 = norm2(image(x[j] - x[i])); r2 < rc2) {
                        found_.push_back({static_cast<int>(i), static_cast<int>(j)});
                        if (r2 < 1.0) ++touching_;
                    }
            return;
        }
        sort_into_cells(x, m);
        auto emit = [&](int p, int q, double r2) {
            const int a = sorted_id_[p], b = sorted_id_[q];
            found_.push_back(a < b ? Pair{a, b} : Pair{b, a});
            if (r2 < 1.0) ++touching_;
        };
        for (int cz = 0; cz < m; ++cz)
            for (int cy = 0; cy < m; ++cy)
                for (int cx = 0; cx < m; ++cx) {
                    const int c = (cz * m + cy) * m + cx;
                    const int p0 = cell_start_[c], p1 = cell_start_[c + 1];
                    if (p0 == p1) continue;
                    for (int p = p0; p < p1; ++p)
                        for (int q = p + 1; q < p1; ++q)
                            if (const double r2 = norm2(sorted_x_[q] - sorted_x_[p]); r2 < rc2) emit(p, q, r2);
                    for (const auto& off : kForward) {
                        int nx = cx + off[0], ny = cy + off[1], nz = cz + off[2];
                        if constexpr (kSheared)
                            if (ny < 0 || ny >= m) continue; // across the sliding boundary: below
                        Vec3 shift{};
                        auto wrap = [&](int& v, double& sh) {
                            if (v < 0) v += m, sh = -L;
                            else if (v >= m) v -= m, sh = L;
                        };
                        wrap(nx, shift.x);
                        wrap(ny, shift.y);
                        wrap(nz, shift.z);
                        const int nc = (nz * m + ny) * m + nx;
                        const int q0 = cell_start_[nc], q1 = cell_start_[nc + 1];
                        for (int p = p0; p < p1; ++p) {
                            const Vec3 xp = sorted_x_[p] - shift; // the image next to cell nc
                            for (int q = q0; q < q1; ++q)
                                if (const double r2 = norm2(sorted_x_[q] - xp); r2 < rc2) emit(p, q, r2);
                        }
                    }
                    if constexpr (kSheared) {
                        if (cy != m - 1) continue;
                        const int s = std::clamp(static_cast<int>(std::floor(o * m / L)), 0, m - 1);
                        for (int dz = -1; dz <= 1; ++dz)
                            for (int dx = -2; dx <= 1; ++dx) {
                                const int nx = ((cx + dx - s) % m + m) % m, nz = (cz + dz + m) % m;
                                const int nc = nz * m * m + nx; // the bottom layer, cy = 0
                                for (int p = p0; p < p1; ++p)
                                    for (int q = cell_start_[nc], q1 = cell_start_[nc + 1]; q < q1; ++q)
                                        if (const double r2 = norm2(image(sorted_x_[q] - sorted_x_[p])); r2 < rc2)
                                            emit(p, q, r2);
                            }
                    }
                }
    }

    /// Half of the 26 neighbour offsets: each pair of adjacent cells is visited once.
    static constexpr int kForward[13][3] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0},  {-1, -1, 1},
                                            {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1},  {1, 0, 1},
                                            {-1, 1, 1}, {0, 1, 1},  {1, 1, 1}};

    PeriodicBox box_;
    double cutoff_;
    std::size_t n_;
    std::vector<int> start_, j_, new_start_, new_j_, owner_;
    std::vector<History> hist_, new_hist_;
    std::vector<Pair> found_;
    std::vector<int> cell_start_, cell_of_, row_fill_, sorted_id_;
    std::vector<Vec3> sorted_x_;
    std::size_t builds_ = 0, touching_ = 0;
};

/// All pairs i < j within the cutoff, by brute force (the twin of NeighborList::build), with the
/// sheared minimum image if le is given (offset o).
inline std::vector<std::pair<int, int>> all_pairs_within(const std::vector<Vec3>& x, double side, double cutoff,
                                                         const LeesEdwards* le = nullptr, double o = 0.0) {
    const PeriodicBox box{side};
    std::vector<std::pair<int, int>> out;
    for (std::size_t i = 0; i < x.size(); ++i)
        for (std::size_t j = i + 1; j < x.size(); ++j) {
            Vec3 d = x[j] - x[i];
            if (le) le->minimum_image(d, o);
            else d = box.minimum_image(d);
            if (norm2(d) < cutoff * cutoff) out.emplace_back(static_cast<int>(i), static_cast<int>(j));
        }
    return out;
}

} // namespace gg::softdem
