// The indexed 4-ary heap and the calendar queue against their slow twin on random update
// sequences.
#include <gtest/gtest.h>

#include "calendar_queue.hpp"
#include "event_queue.hpp"
#include "reference_event_queue.hpp"
#include "rng.hpp"

template <class Queue> void match_reference(std::size_t keep_in_heap = 1) {
    for (std::size_t n : {1u, 2u, 5u, 64u, 1000u}) {
        Queue q(n);
        if constexpr (std::is_same_v<Queue, gg::edmd::CalendarQueue>)
            if (keep_in_heap > 1) { // as the engine sets the queue up for large systems
                q.keep_in_heap(keep_in_heap);
                q.set_events_per_block(32);
                q.reset(n);
            }
        gg::edmd::ReferenceEventQueue ref(n);
        gg::Rng rng(n);
        double now = 0;
        for (int step = 0; step < 20000; ++step) {
            ASSERT_EQ(q.top_time(), ref.top_time());
            if (std::isfinite(ref.top_time())) {
                ASSERT_EQ(q.top(), ref.top()) << "n " << n << " step " << step;
            }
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

TEST(EventQueue, MatchesReferenceOnRandomUpdates) { match_reference<gg::edmd::EventQueue>(); }
TEST(CalendarQueue, MatchesReferenceOnRandomUpdates) { match_reference<gg::edmd::CalendarQueue>(); }
TEST(CalendarQueue, MatchesReferenceWhenKeepingBlocksAhead) {
    match_reference<gg::edmd::CalendarQueue>(3);
}

TEST(CalendarQueue, SurvivesGapsRewindsAndFarFuture) {
    // Events far beyond the ring (the overflow list), a long gap with nothing in the ring (the
    // jump), huge times (the rebase), a reset to a new origin as at an engine rescaling, and a
    // block width far from the event rate (the retuning): the order must stay exact.
    // Both with the plain heap and with blocks taken in early (the engine's prefetch mode).
    for (std::size_t keep : {1u, 3u}) {
        const std::size_t n = 300;
        gg::edmd::CalendarQueue q(n);
        if (keep > 1) { // as the engine sets the queue up for large systems
            q.keep_in_heap(keep);
            q.set_events_per_block(32);
            q.reset(n);
        }
        gg::edmd::ReferenceEventQueue ref(n);
        gg::Rng rng(11);
        double now = 0;
        auto both = [&](int i, double t) {
            q.update(i, t);
            ref.update(i, t);
        };
        for (int phase = 0; phase < 4; ++phase) {
            const double spread = phase == 0 ? 1e-6 : phase == 1 ? 1.0 : phase == 2 ? 1e6 : 1e30;
            for (std::size_t i = 0; i < n; ++i)
                both(static_cast<int>(i), now + spread * rng.uniform());
            for (int step = 0; step < 20000; ++step) {
                ASSERT_EQ(q.top_time(), ref.top_time()) << "phase " << phase << " step " << step;
                ASSERT_EQ(q.top(), ref.top());
                now = ref.top_time();
                const double gap = rng.uniform() < 0.001 ? 1e4 * spread : spread;
                both(ref.top(), now + gap * rng.uniform());
            }
            if (phase == 1) {
                q.reset(n, 0.0);
                ref.reset(n);
                now = 0;
            }
        }
    }
}

TEST(CalendarQueue, UpcomingFirstIsTheNextTopWhenTheTopLeaves) {
    // upcoming().first: whenever it names a particle, that particle's event is the earliest
    // once the top's event is gone.
    const std::size_t n = 500;
    gg::edmd::CalendarQueue q(n);
    gg::Rng rng(5);
    double now = 0;
    for (std::size_t i = 0; i < n; ++i)
        q.update(static_cast<int>(i), rng.uniform());
    int named = 0;
    for (int step = 0; step < 20000; ++step) {
        const int top = q.top();
        now = q.top_time();
        const int second = q.upcoming().first;
        q.update(top, std::numeric_limits<double>::infinity());
        if (second >= 0) {
            ASSERT_EQ(q.top(), second) << "step " << step;
            ++named;
        }
        q.update(top, now + rng.uniform());
    }
    EXPECT_GT(named, 10000); // the hint is there most of the time
}

TEST(CalendarQueue, UpcomingNamesTheNextTwoTopsWhenNothingNewComesFirst) {
    // upcoming() is the engine's two-deep prefetch hint: when it names particles, they are the
    // tops once the top's event, and then the second's, are gone (nothing rescheduled earlier).
    const std::size_t n = 500;
    gg::edmd::CalendarQueue q(n);
    q.keep_in_heap(3); // as the engine sets it when it prefetches
    gg::Rng rng(7);
    for (std::size_t i = 0; i < n; ++i)
        q.update(static_cast<int>(i), rng.uniform());
    int named = 0;
    for (int step = 0; step < 20000; ++step) {
        const int top = q.top();
        const double now = q.top_time();
        const auto [second, third] = q.upcoming();
        q.update(top, std::numeric_limits<double>::infinity());
        if (third >= 0) {
            ASSERT_EQ(q.top(), second) << "step " << step;
            const double t2 = q.top_time();
            q.update(second, std::numeric_limits<double>::infinity());
            ASSERT_EQ(q.top(), third) << "step " << step;
            q.update(second, t2 + rng.uniform());
            ++named;
        }
        q.update(top, now + rng.uniform());
    }
    EXPECT_GT(named, 19000); // with three events kept in the heap, nearly always
}
