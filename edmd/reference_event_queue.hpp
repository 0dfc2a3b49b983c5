#pragma once
// The obviously-correct twin of EventQueue: an ordered std::set of (time, particle).
#include <limits>
#include <set>
#include <utility>
#include <vector>

namespace gg::edmd {

class ReferenceEventQueue {
public:
    explicit ReferenceEventQueue(std::size_t n = 0) { reset(n); }
    void reset(std::size_t n) {
        set_.clear();
        key_.assign(n, std::numeric_limits<double>::infinity());
        for (std::size_t i = 0; i < n; ++i) set_.insert({key_[i], static_cast<int>(i)});
    }
    std::size_t size() const { return key_.size(); }
    int top() const { return set_.begin()->second; }
    double top_time() const { return set_.begin()->first; }
    double time(int i) const { return key_[i]; }
    void update(int i, double t) {
        set_.erase({key_[i], i});
        key_[i] = t;
        set_.insert({t, i});
    }

private:
    std::set<std::pair<double, int>> set_;
    std::vector<double> key_;
};

} // namespace gg::edmd
