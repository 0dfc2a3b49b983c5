// H5MD writer round trip through the C API (h5py round trip: tests/regression/test_cli.py).
#include <gtest/gtest.h>

#include <filesystem>

#include "io/h5.hpp"
#include "error.hpp"
#include "io/h5md_writer.hpp"
#include "test_support.hpp"

using namespace gg;

TEST(H5md, LayoutAndRoundTrip) {
    const auto path = test::temp_path("h5md_test.h5").string();
    const auto sc = test::scene("[particles]\ncount = 4\n[contact]\nfriction = 0.1\n");
    {
        H5mdWriter w(path, sc, "edmd");
        w.scalar("kinetic_energy_translational", 0, 0.0, 1.5, "J");
        w.scalar("kinetic_energy_translational", 10, 0.5, 0.75, "J");
        const double hist[3] = {1, 2, 3};
        w.vector("speed_distribution", 10, 0.5, hist, "");
        const double edges[4] = {0, 1, 2, 3};
        w.fixed("speed_edges", edges, "");
        std::vector<Vec3> pos{{0.1, 0.2, 0.3}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}}, vel(4, Vec3{1, 0, 0}), ang(4);
        std::vector<std::array<std::int32_t, 3>> img(4, {0, 1, -1});
        w.snapshot(0, 0.0, pos, img, vel, ang);
        w.snapshot(7, 0.25, pos, img, vel, ang);
    }
    auto f = h5::open_file_readonly(path);
    EXPECT_TRUE(h5::exists(f, "/h5md/author"));
    EXPECT_TRUE(h5::exists(f, "/h5md/modules/units"));
    EXPECT_TRUE(h5::exists(f, "/particles/all/box/edges/value"));
    EXPECT_TRUE(h5::exists(f, "/particles/all/angular_velocity/value"));
    const auto e = h5::read_doubles(f, "/observables/kinetic_energy_translational/value");
    ASSERT_EQ(e.size(), 2u);
    EXPECT_EQ(e[1], 0.75);
    EXPECT_EQ(h5::read_ints(f, "/observables/kinetic_energy_translational/step")[1], 10);
    std::vector<std::uint64_t> dims;
    const auto pos = h5::read_doubles(f, "/particles/all/position/value", &dims);
    ASSERT_EQ(dims, (std::vector<std::uint64_t>{2, 4, 3}));
    EXPECT_DOUBLE_EQ(pos[0], 0.1 * sc.particles.diameter); // stored in metres
    const auto time = h5::read_doubles(f, "/particles/all/box/edges/time"); // hard link
    EXPECT_EQ(time[1], 0.25);
    EXPECT_NE(h5::read_string(f, "/parameters/scene_resolved").find("friction = 0.1"), std::string::npos);
}

TEST(H5md, UnwritablePathThrows) {
    const auto sc = test::scene("");
    EXPECT_THROW(H5mdWriter("/nonexistent-dir/x.h5", sc, "edmd"), IoError);
}
