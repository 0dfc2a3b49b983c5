#pragma once
// A simple periodic cell list (cells at least `min_width` wide) for set-up and analysis work:
// Monte Carlo melting, overlap checks, g(r). With fewer than 3 cells per side it degenerates to
// one cell, whose members are all scanned with the minimum image. The engines have their own,
// tuned neighbour structures.
#include <algorithm>
#include <cmath>
#include <vector>

#include "box.hpp"
#include "vec3.hpp"

namespace gg {

class CellList {
public:
    CellList(double side, std::size_t n, double min_width) : box_{side} {
        cells_ = std::max(1, static_cast<int>(std::floor(side / min_width)));
        if (cells_ < 3) cells_ = 1;
        width_ = side / cells_;
        head_.assign(static_cast<std::size_t>(cells_) * cells_ * cells_, -1);
        next_.assign(n, -1);
        prev_.assign(n, -1);
        cell_of_.assign(n, -1);
    }
    int cell_index(const Vec3& r) const {
        auto c = [&](double x) { return std::clamp(static_cast<int>(x / width_), 0, cells_ - 1); };
        return (c(r.z) * cells_ + c(r.y)) * cells_ + c(r.x);
    }
    void insert(int i, int cell) {
        cell_of_[i] = cell;
        prev_[i] = -1;
        next_[i] = head_[cell];
        if (head_[cell] >= 0) prev_[head_[cell]] = i;
        head_[cell] = i;
    }
    /// Empties every cell (keeps the memory).
    void clear() {
        std::fill(head_.begin(), head_.end(), -1);
    }
    void insert_all(const std::vector<Vec3>& pos) {
        for (std::size_t i = 0; i < pos.size(); ++i) insert(static_cast<int>(i), cell_index(pos[i]));
    }
    void remove(int i) {
        const int c = cell_of_[i];
        if (prev_[i] >= 0) next_[prev_[i]] = next_[i];
        else head_[c] = next_[i];
        if (next_[i] >= 0) prev_[next_[i]] = prev_[i];
    }
    /// Calls f(j, minimum-image displacement r_j - r) for every j != skip in the 27 cells
    /// around r.
    template <class F>
    void for_neighbors(const Vec3& r, int skip, const std::vector<Vec3>& pos, F&& f) const {
        const int c = cell_index(r);
        const int cx = c % cells_, cy = (c / cells_) % cells_, cz = c / (cells_ * cells_);
        const int reach = cells_ == 1 ? 0 : 1;
        for (int dz = -reach; dz <= reach; ++dz)
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dx = -reach; dx <= reach; ++dx) {
                    const int nx = (cx + dx + cells_) % cells_, ny = (cy + dy + cells_) % cells_,
                              nz = (cz + dz + cells_) % cells_;
                    for (int j = head_[(nz * cells_ + ny) * cells_ + nx]; j >= 0; j = next_[j]) {
                        if (j == skip) continue;
                        f(j, box_.minimum_image(pos[j] - r));
                    }
                }
    }

private:
    PeriodicBox box_;
    int cells_;
    double width_;
    std::vector<int> head_, next_, prev_, cell_of_;
};

} // namespace gg
