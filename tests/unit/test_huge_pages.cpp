// The engines' allocator for large arrays: alignment (whole cache lines for every array, 2 MiB
// for those large enough to go on huge pages) and ordinary vector behaviour.
#include <gtest/gtest.h>

#include <cstdint>

#include "huge_pages.hpp"

TEST(HugePageAllocator, SmallArraysStartOnACacheLineLargeOnesOnAHugePage) {
    gg::BigVector<double> small(3, 1.5);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(small.data()) % 64, 0u);
    gg::BigVector<double> large((std::size_t{3} << 20) / sizeof(double) + 1, 2.5); // 3 MiB
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(large.data()) % (std::size_t{2} << 20), 0u);
    EXPECT_EQ(large.back(), 2.5);
    large.resize(10); // shrinks in place; the storage stays a huge-page block
    large.shrink_to_fit(); // now a small block
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(large.data()) % 64, 0u);
    EXPECT_EQ(large[9], 2.5);
    gg::BigVector<double> copy = small; // copies use the same allocator
    EXPECT_EQ(copy, small);
}
