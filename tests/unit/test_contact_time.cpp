// Two-body contact-time cases: head-on, oblique, grazing, receding, overlapping by 1e-12; and
// the cell-face crossing time.
#include <gtest/gtest.h>

#include <cmath>

#include "contact_time.hpp"

using gg::Vec3;
using gg::edmd::contact_time;
using gg::edmd::face_time;
using gg::edmd::kNever;

TEST(ContactTime, HeadOn) {
    // j at distance 3 approaching at speed 2: contact when the gap of 2 closes, t = 1.
    EXPECT_DOUBLE_EQ(contact_time({3, 0, 0}, {-2, 0, 0}, 1.0), 1.0);
}
TEST(ContactTime, Oblique) {
    // Impact parameter b = 0.6: contact at x = sqrt(1 - 0.36) = 0.8, travel 5 - 0.8 at speed 1.
    EXPECT_NEAR(contact_time({5, 0.6, 0}, {-1, 0, 0}, 1.0), 4.2, 1e-14);
}
TEST(ContactTime, GrazingAndMiss) {
    EXPECT_NEAR(contact_time({5, 1.0 - 1e-9, 0}, {-1, 0, 0}, 1.0), 5.0, 1e-4);
    EXPECT_EQ(contact_time({5, 1.0 + 1e-9, 0}, {-1, 0, 0}, 1.0), kNever);
}
TEST(ContactTime, RecedingOrParallel) {
    EXPECT_EQ(contact_time({3, 0, 0}, {1, 0, 0}, 1.0), kNever);
    EXPECT_EQ(contact_time({3, 0, 0}, {0, 1, 0}, 1.0), kNever);
    EXPECT_EQ(contact_time({3, 0, 0}, {0, 0, 0}, 1.0), kNever);
}
TEST(ContactTime, OverlappingByRoundOff) {
    // Found overlapping and approaching: collide at once, never tunnel.
    EXPECT_EQ(contact_time({1.0 - 1e-12, 0, 0}, {-1, 0, 0}, 1.0), 0.0);
    // Overlapping but receding: no event.
    EXPECT_EQ(contact_time({1.0 - 1e-12, 0, 0}, {1, 0, 0}, 1.0), kNever);
}
TEST(ContactTime, StableRootForTinyGap) {
    // Gap 1e-10 at speed 1: the cancellation-free root loses nothing beyond the rounding of dr.
    const double t = contact_time({1.0 + 1e-10, 0, 0}, {-1, 0, 0}, 1.0);
    EXPECT_NEAR(t, 1e-10, 1e-15); // limited by the representation of 1 + 1e-10
}

// face_time() (the cell-crossing time): exit through the face the velocity points at, at
// (face - x) / v exactly; never for a sphere at rest in that dimension; at once (not a negative
// time) for a coordinate that round-off left just outside its cell.
TEST(FaceTime, LeavesThroughTheFaceItMovesTowards) {
    int dir = 7;
    EXPECT_EQ(face_time(0.25, 0.5, 0.0, 1.0, dir), (1.0 - 0.25) / 0.5);
    EXPECT_EQ(dir, 1);
    EXPECT_EQ(face_time(0.25, -0.5, 0.0, 1.0, dir), (0.0 - 0.25) / -0.5);
    EXPECT_EQ(dir, -1);
    EXPECT_EQ(face_time(0.3, 0.0, 0.0, 1.0, dir), kNever);
    EXPECT_EQ(dir, 0);
    EXPECT_EQ(face_time(1.0 + 1e-15, 2.0, 0.0, 1.0, dir), 0.0);
    EXPECT_EQ(dir, 1);
    EXPECT_EQ(face_time(-1e-15, -2.0, 0.0, 1.0, dir), 0.0);
    EXPECT_EQ(dir, -1);
}
