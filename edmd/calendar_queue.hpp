#pragma once
// Priority queue of the next event time of every particle, after Paul (J. Comput. Phys. 221,
// 615 (2007)): time is cut into blocks of width w; the events of the current block (and any
// scheduled before its end) sit in a small indexed 4-ary heap, the events of the next B blocks
// in unsorted per-block lists (O(1) insert and removal), later ones in an overflow list that is
// sorted into the blocks once per turn of the ring (B the power of two at or above
// 4 N / (events per block)). Most new events of an EDMD lie blocks ahead, so they never touch
// the heap. One entry per particle; ties broken by particle index, so the pop order is exactly
// that of EventQueue and ReferenceEventQueue (tests).
//
// The block width tunes itself: once per turn of the ring it is rescaled if the events popped
// per block strayed by more than a factor 4 from the target (8 by default), and at once if one block
// holds more than 16 times that. Times must not run backwards
// by more than the current block (an EDMD schedules at or after now); reset() starts afresh
// from a new time origin (the engine calls it when it restarts its clock).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "huge_pages.hpp"

namespace gg::edmd {

class CalendarQueue {
public:
    explicit CalendarQueue(std::size_t n = 0) { reset(n); }

    /// n particles, all at time infinity; blocks start at `origin`.
    void reset(std::size_t n, double origin = 0.0) {
        node_.assign(n, Node{});
        heap_.clear();
        // The ring spans 4-8 N events (target_ per block): a few times the mean time
        // between two events of one particle, so few events overflow.
        // (A power of two: the block's list is then a mask, not a division.)
        buckets_ = 64;
        while (buckets_ < 4.0 * static_cast<double>(n) / target_) buckets_ *= 2;
        mask_ = buckets_ - 1;
        overflow_ = buckets_;
        head_.assign(static_cast<std::size_t>(buckets_) + 1, -1); // the last list is the overflow
        for (std::size_t i = n; i-- > 0;) link(static_cast<int>(i), overflow_);
        origin_ = origin;
        block_ = 0;
        finite_ = bucketed_ = 0;
        pops_ = 0;
        blocks_ = 0;
        pops_in_block_ = 0;
    }
    std::size_t size() const { return node_.size(); }
    int top() const { return heap_.empty() ? head_[overflow_] : heap_[0].id; }
    double top_time() const { return heap_.empty() ? kInf : heap_[0].time; }
    double time(int i) const { return node_[i].time; }
    /// The particles whose events are most likely the next two after top(): the second and
    /// third in the heap's order (hints for prefetching: they are the next two tops unless an
    /// update schedules something earlier), -1 where the heap holds too few.
    std::pair<int, int> upcoming() const {
        const std::size_t n = heap_.size();
        if (n < 2) return {-1, -1};
        const std::size_t s = min_child(0, std::size_t(-1));
        // The third is the rest of the root's children or the second's earliest child.
        std::size_t t = min_child(0, s);
        if (kArity * s + 1 < n) {
            const std::size_t c = min_child(s, std::size_t(-1));
            if (t >= n || before(heap_[c], heap_[t])) t = c;
        }
        return {heap_[s].id, t < n ? heap_[t].id : -1};
    }
    /// Where particle i's entry lives (a prefetch hint for the engine).
    const void* entry_address(int i) const { return &node_[i]; }

    /// Sets particle i's event time.
    void update(int i, double t) {
        const bool was_top = !heap_.empty() && heap_[0].id == i;
        if (std::isfinite(node_[i].time)) --finite_;
        if (std::isfinite(t)) ++finite_;
        node_[i].time = t;
        const std::int64_t b = block_of(t);
        if (node_[i].where == kHeap && b <= block_) {
            change_key(i, t);
        } else {
            detach(i);
            place(i, b);
        }
        if (was_top) { // the event at the top was processed and replaced
            ++pops_;
            if (++pops_in_block_ > 16 * target_ && std::isfinite(top_time())) {
                // Blocks far too wide: everything piles up in the heap. Narrow them now.
                width_ *= target_ / static_cast<double>(pops_in_block_);
                inv_width_ = 1.0 / width_;
                rebase(top_time());
            }
        }
        if (heap_.size() < min_heap_) advance();
    }
    /// Keeps at least k events in the heap where the queue has them (k = 3 makes upcoming()
    /// name both particles nearly always; k = 1, the default, pulls a block in only when the
    /// heap is empty). The pop order does not depend on k.
    void keep_in_heap(std::size_t k) { min_heap_ = std::max<std::size_t>(k, 1); }
    /// The number of events per block the width is tuned for (8 by default; more makes the heap
    /// deeper and the ring shorter, which suits large systems). Takes effect at the next reset().
    void set_events_per_block(double target) { target_ = std::max(target, 1.0); }

private:
    static constexpr double kInf = std::numeric_limits<double>::infinity();
    static constexpr int kHeap = -1; // Node::where of an entry in the heap
    static constexpr int kArity = 4;
    struct Entry {
        double time;
        int id;
    };

    std::int64_t block_of(double t) const {
        const double b = floor((t - origin_) * inv_width_);
        // The past goes to the heap (the current block); the far future and infinity to the
        // overflow list (block_ + buckets_ or more). Both keep the cast to an integer in range.
        if (!(b > static_cast<double>(block_))) return std::isnan(b) ? block_ + buckets_ : block_;
        return b < static_cast<double>(block_ + buckets_) ? static_cast<std::int64_t>(b) : block_ + buckets_;
    }
    /// std::floor(x) (up to the sign of a zero): baseline x86-64 has no rounding instruction,
    /// and the library's costs about 20 instructions, once per update.
    static double floor(double x) {
        if (!(std::fabs(x) < 0x1p52)) return std::floor(x); // huge, infinite or NaN
        const auto b = static_cast<std::int64_t>(x);          // exact: |x| < 2^52
        return static_cast<double>(b - (static_cast<double>(b) > x));
    }
    void place(int i, std::int64_t b) {
        if (b <= block_) {
            heap_push(i);
        } else if (b < block_ + buckets_) {
            link(i, static_cast<int>(b & mask_));
            ++bucketed_;
        } else {
            link(i, overflow_);
        }
    }
    void detach(int i) {
        if (node_[i].where == kHeap) {
            heap_erase(i);
            return;
        }
        if (node_[i].where != overflow_) --bucketed_;
        const Node& me = node_[i];
        if (me.prev >= 0) node_[me.prev].next = me.next;
        else head_[me.where] = me.next;
        if (me.next >= 0) node_[me.next].prev = me.prev;
    }
    void link(int i, int list) {
        node_[i].where = list;
        node_[i].prev = -1;
        node_[i].next = head_[list];
        if (head_[list] >= 0) node_[head_[list]].prev = i;
        head_[list] = i;
    }

    /// Moves to the next block with events while the heap is empty, and takes the next
    /// blocks in early while it holds fewer than min_heap_ events (upcoming()'s hints; the
    /// heap then spans more than one block, which leaves the pop order as it is).
    void advance() {
        while (finite_ > 0 && (heap_.empty() || (heap_.size() < min_heap_ && bucketed_ > 0))) {
            if (bucketed_ == 0) {
                // Nothing in the ring: jump to the block of the earliest overflow event.
                double first = kInf;
                for (int i = head_[overflow_]; i >= 0; i = node_[i].next)
                    first = std::min(first, std::floor((node_[i].time - origin_) * inv_width_));
                if (first > 1e18) { // events so far ahead that blocks cannot count to them
                    rebase(node_[earliest()].time);
                    continue;
                }
                block_ = static_cast<std::int64_t>(first) - 1;
                redistribute();
            }
            ++block_;
            ++blocks_;
            pops_in_block_ = 0;
            if ((block_ & mask_) == 0) {
                if (retune()) continue;
                redistribute();
            }
            const int list = static_cast<int>(block_ & mask_);
            for (int i = head_[list], next; i >= 0; i = next) {
                next = node_[i].next;
                --bucketed_;
                heap_push(i);
            }
            head_[list] = -1;
        }
    }
    /// Sorts the overflow events that now fall inside the ring into their blocks.
    void redistribute() {
        for (int i = head_[overflow_], next; i >= 0; i = next) {
            next = node_[i].next;
            const std::int64_t b = block_of(node_[i].time);
            if (b < block_ + buckets_) {
                detach(i);
                place(i, b);
            }
        }
    }
    /// Once per turn: a new width if the events per block strayed far from the target; then
    /// every event is placed again from a new origin at the current block's start.
    bool retune() {
        if (blocks_ < static_cast<std::uint64_t>(buckets_) || pops_ == 0) return false;
        const double per_block = static_cast<double>(pops_) / static_cast<double>(blocks_);
        pops_ = blocks_ = 0;
        if (per_block < target_ / 4 || per_block > 4 * target_) {
            const double start = origin_ + static_cast<double>(block_) * width_;
            width_ *= std::clamp(target_ / per_block, 1e-3, 1e3);
            inv_width_ = 1.0 / width_;
            rebase(start);
            // The new block 0 is in the heap already; go on from it.
            return !heap_.empty();
        }
        return false;
    }
    /// Block 0 starts at `start`; every event is placed again.
    void rebase(double start) {
        pops_in_block_ = 0;
        origin_ = start;
        block_ = 0;
        heap_.clear();
        std::fill(head_.begin(), head_.end(), -1);
        bucketed_ = 0;
        for (std::size_t i = 0; i < node_.size(); ++i) place(static_cast<int>(i), block_of(node_[i].time));
    }
    int earliest() const {
        int best = 0;
        for (std::size_t i = 1; i < node_.size(); ++i)
            if (node_[i].time < node_[best].time) best = static_cast<int>(i);
        return best;
    }

    // ----------------------------------------------------------------- the current block's heap
    static bool before(const Entry& a, const Entry& b) {
        return a.time < b.time || (a.time == b.time && a.id < b.id);
    }
    /// The earliest child of heap slot `slot` other than slot `skip`, or heap_.size() if none.
    std::size_t min_child(std::size_t slot, std::size_t skip) const {
        const std::size_t n = heap_.size(), first = kArity * slot + 1, last = std::min(first + kArity, n);
        std::size_t best = n;
        for (std::size_t c = first; c < last; ++c)
            if (c != skip && (best == n || before(heap_[c], heap_[best]))) best = c;
        return best;
    }
    void put(std::size_t slot, const Entry& e) {
        heap_[slot] = e;
        node_[e.id].pos = static_cast<int>(slot);
    }
    void heap_push(int i) {
        node_[i].where = kHeap;
        heap_.push_back({node_[i].time, i});
        node_[i].pos = static_cast<int>(heap_.size() - 1);
        sift_up(heap_.size() - 1);
    }
    void heap_erase(int i) {
        const std::size_t slot = static_cast<std::size_t>(node_[i].pos);
        const Entry last = heap_.back();
        heap_.pop_back();
        node_[i].pos = -1;
        if (slot == heap_.size()) return;
        put(slot, last);
        sift_up(slot);
        sift_down(static_cast<std::size_t>(node_[last.id].pos));
    }
    void change_key(int i, double t) {
        const std::size_t slot = static_cast<std::size_t>(node_[i].pos);
        const double old = heap_[slot].time;
        heap_[slot].time = t;
        if (t < old) sift_up(slot);
        else sift_down(slot);
    }
    void sift_up(std::size_t slot) {
        const Entry e = heap_[slot];
        while (slot > 0) {
            const std::size_t parent = (slot - 1) / kArity;
            if (!before(e, heap_[parent])) break;
            put(slot, heap_[parent]);
            slot = parent;
        }
        put(slot, e);
    }
    void sift_down(std::size_t slot) {
        const std::size_t n = heap_.size();
        const Entry e = heap_[slot];
        while (true) {
            const std::size_t first = kArity * slot + 1;
            if (first >= n) break;
            std::size_t best = first;
            const std::size_t last = std::min(first + kArity, n);
            for (std::size_t c = first + 1; c < last; ++c)
                if (before(heap_[c], heap_[best])) best = c;
            if (!before(heap_[best], e)) break;
            put(slot, heap_[best]);
            slot = best;
        }
        put(slot, e);
    }

    // Everything about one particle's entry in one place (one cache line in large systems).
    struct Node {
        double time = kInf;
        int where = -1; // list index (overflow_ last), or kHeap
        int next = -1, prev = -1; // in its list
        int pos = -1;             // in the heap
    };
    BigVector<Node> node_;
    BigVector<int> head_;
    int buckets_ = 64, overflow_ = 64;
    std::int64_t mask_ = 63; // buckets_ - 1
    std::vector<Entry> heap_;
    std::size_t min_heap_ = 1;
    double target_ = 8.0; // events per block
    double origin_ = 0.0, width_ = 1e-3, inv_width_ = 1e3;
    std::int64_t block_ = 0;
    std::int64_t finite_ = 0, bucketed_ = 0;
    std::uint64_t pops_ = 0, blocks_ = 0, pops_in_block_ = 0;
};

} // namespace gg::edmd
