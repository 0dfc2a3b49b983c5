// The indexed 4-ary heap against its slow twin on random update sequences.
#include <gtest/gtest.h>

#include "event_queue.hpp"
#include "reference_event_queue.hpp"
#include "rng.hpp"

TEST(EventQueue, MatchesReferenceOnRandomUpdates) {
    for (std::size_t n : {1u, 2u, 5u, 64u, 1000u}) {
        gg::edmd::EventQueue q(n);
        gg::edmd::ReferenceEventQueue ref(n);
        gg::Rng rng(n);
        double now = 0;
        for (int step = 0; step < 20000; ++step) {
            ASSERT_EQ(q.top(), ref.top());
            ASSERT_EQ(q.top_time(), ref.top_time());
            // EDMD-like: pop the minimum, reschedule it and two random others; ties happen.
            const int i = q.top();
            now = std::isfinite(q.top_time()) ? q.top_time() : now;
            const double t = now + std::floor(rng.uniform() * 8) * 0.125;
            q.update(i, t);
            ref.update(i, t);
            for (int k = 0; k < 2; ++k) {
                const int j = static_cast<int>(rng.below(n));
                const double tj = rng.uniform() < 0.1 ? std::numeric_limits<double>::infinity()
                                                      : now + rng.uniform();
                q.update(j, tj);
                ref.update(j, tj);
            }
        }
    }
}
