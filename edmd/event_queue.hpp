#pragma once
// Priority queue of the next event time of every particle: an indexed 4-ary min-heap with one
// entry per particle (its earliest event) and decrease/increase-key in place. Ties are broken
// by particle index, so the event order is deterministic. The slow twin used by the tests is
// ReferenceEventQueue (reference_event_queue.hpp).
//
// Measured against Boost.Heap's mutable d_ary_heap (which keeps values in a std::list) in
// tests/bench/bench_queue.cpp: see docs/benchmarks.md.
#include <limits>
#include <vector>

namespace gg::edmd {

class EventQueue {
public:
    explicit EventQueue(std::size_t n = 0) { reset(n); }

    void reset(std::size_t n) {
        heap_.resize(n);
        pos_.resize(n);
        key_.assign(n, std::numeric_limits<double>::infinity());
        for (std::size_t k = 0; k < n; ++k) {
            heap_[k] = static_cast<int>(k);
            pos_[k] = static_cast<int>(k);
        }
    }
    std::size_t size() const { return heap_.size(); }
    int top() const { return heap_[0]; }
    double top_time() const { return key_[heap_[0]]; }
    double time(int i) const { return key_[i]; }

    /// Sets particle i's event time.
    void update(int i, double t) {
        const double old = key_[i];
        key_[i] = t;
        if (t < old) sift_up(pos_[i]);
        else sift_down(pos_[i]);
    }

private:
    static constexpr int kArity = 4;
    bool before(int a, int b) const { return key_[a] < key_[b] || (key_[a] == key_[b] && a < b); }
    void place(int slot, int i) {
        heap_[slot] = i;
        pos_[i] = slot;
    }
    void sift_up(int slot) {
        const int i = heap_[slot];
        while (slot > 0) {
            const int parent = (slot - 1) / kArity;
            if (!before(i, heap_[parent])) break;
            place(slot, heap_[parent]);
            slot = parent;
        }
        place(slot, i);
    }
    void sift_down(int slot) {
        const int n = static_cast<int>(heap_.size());
        const int i = heap_[slot];
        while (true) {
            const int first = kArity * slot + 1;
            if (first >= n) break;
            int best = first;
            const int last = std::min(first + kArity, n);
            for (int c = first + 1; c < last; ++c)
                if (before(heap_[c], heap_[best])) best = c;
            if (!before(heap_[best], i)) break;
            place(slot, heap_[best]);
            slot = best;
        }
        place(slot, i);
    }
    std::vector<int> heap_, pos_;
    std::vector<double> key_;
};

} // namespace gg::edmd
