#pragma once
// Priority queue of the next event time of every particle: an indexed 4-ary min-heap with one
// entry per particle (its earliest event) and decrease/increase-key in place. Ties are broken
// by particle index, so the event order is deterministic. The slow twin used by the tests is
// ReferenceEventQueue (reference_event_queue.hpp). The engine uses CalendarQueue
// (calendar_queue.hpp), which keeps only the current time block in such a heap; this one is
// the baseline it is measured against (bench_edmd, BM_Queue).
#include <algorithm>
#include <limits>
#include <vector>

namespace gg::edmd {

class EventQueue {
public:
    explicit EventQueue(std::size_t n = 0) { reset(n); }

    void reset(std::size_t n) {
        heap_.resize(n);
        pos_.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
            heap_[k] = {std::numeric_limits<double>::infinity(), static_cast<int>(k)};
            pos_[k] = static_cast<int>(k);
        }
    }
    std::size_t size() const { return heap_.size(); }
    int top() const { return heap_[0].id; }
    double top_time() const { return heap_[0].time; }
    double time(int i) const { return heap_[pos_[i]].time; }

    /// Sets particle i's event time.
    void update(int i, double t) {
        const int slot = pos_[i];
        const double old = heap_[slot].time;
        heap_[slot].time = t;
        if (t < old) sift_up(slot);
        else sift_down(slot);
    }

private:
    // Keys live in the heap array itself (no indirection per comparison).
    struct Entry {
        double time;
        int id;
    };
    static constexpr int kArity = 4;
    static bool before(const Entry& a, const Entry& b) {
        return a.time < b.time || (a.time == b.time && a.id < b.id);
    }
    void place(int slot, const Entry& e) {
        heap_[slot] = e;
        pos_[e.id] = slot;
    }
    void sift_up(int slot) {
        const Entry e = heap_[slot];
        while (slot > 0) {
            const int parent = (slot - 1) / kArity;
            if (!before(e, heap_[parent])) break;
            place(slot, heap_[parent]);
            slot = parent;
        }
        place(slot, e);
    }
    void sift_down(int slot) {
        const int n = static_cast<int>(heap_.size());
        const Entry e = heap_[slot];
        while (true) {
            const int first = kArity * slot + 1;
            if (first >= n) break;
            int best = first;
            const int last = std::min(first + kArity, n);
            for (int c = first + 1; c < last; ++c)
                if (before(heap_[c], heap_[best])) best = c;
            if (!before(heap_[best], e)) break;
            place(slot, heap_[best]);
            slot = best;
        }
        place(slot, e);
    }
    std::vector<Entry> heap_;
    std::vector<int> pos_;
};

} // namespace gg::edmd
