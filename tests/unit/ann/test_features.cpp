// The input recipes a model and its controller share: names, units and the berth frame.

#include "harbour/ann/features.hpp"
#include "harbour/common/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ann = harbour::ann;

TEST(ann_features, paper_is_x_y_and_a_wrapped_heading)
{
    const auto q = ann::feature_quantities(ann::feature_set::paper);
    ASSERT_EQ(q.size(), 3u);
    EXPECT_EQ(q[2].name, "psi");
    EXPECT_EQ(q[2].unit, "rad");
    ann::motion_state s;
    s.x_m = 12.0;
    s.y_m = -3.0;
    s.psi_rad = 2.0 * std::numbers::pi + 0.25; // one turn too many
    const auto f = ann::compute_features(ann::feature_set::paper, s, {});
    EXPECT_DOUBLE_EQ(f(0), 12.0);
    EXPECT_DOUBLE_EQ(f(1), -3.0);
    EXPECT_NEAR(f(2), 0.25, 1e-15);
    s.psi_rad = -std::numbers::pi; // (−π, π]: −π becomes π
    EXPECT_DOUBLE_EQ(ann::compute_features(ann::feature_set::paper, s, {})(2), std::numbers::pi);
}

TEST(ann_features, berth_frame_is_along_and_starboard_of_the_berth_line)
{
    // Berth heading east (90°): along-track is east, starboard of the line is south.
    const ann::berth_pose b{75.0, 35.0, std::numbers::pi / 2};
    ann::motion_state s;
    s.x_m = 75.0 - 10.0; // 10 m south of the berth
    s.y_m = 35.0 - 4.0; // 4 m west: short of it
    s.psi_rad = std::numbers::pi / 2 + 0.1;
    s.u_mps = 1.5;
    s.v_mps = -0.2;
    s.r_radps = 0.03;
    const auto f = ann::compute_features(ann::feature_set::berth, s, b);
    ASSERT_EQ(f.size(), 6);
    EXPECT_NEAR(f(0), -4.0, 1e-12); // along: 4 m short
    EXPECT_NEAR(f(1), 10.0, 1e-12); // cross: 10 m to starboard (south when heading east)
    EXPECT_NEAR(f(2), 0.1, 1e-15); // Δψ
    EXPECT_DOUBLE_EQ(f(3), 1.5);
    EXPECT_DOUBLE_EQ(f(5), 0.03);
    // At the berth, on its heading: all zero pose errors.
    s.x_m = 75.0;
    s.y_m = 35.0;
    s.psi_rad = b.psi_rad;
    const auto z = ann::compute_features(ann::feature_set::berth, s, b);
    EXPECT_NEAR(z.head(3).norm(), 0.0, 1e-12);
}

TEST(ann_features, names_parse_and_unknown_ones_are_refused)
{
    for (auto f : {ann::feature_set::paper, ann::feature_set::kinematic, ann::feature_set::berth}) {
        EXPECT_EQ(ann::feature_set_from_string(ann::to_string(f)), f);
    }
    EXPECT_EQ(ann::feature_quantities(ann::feature_set::kinematic).size(), 6u);
    EXPECT_EQ(ann::target_quantities()[0].name, "rudder");
    EXPECT_THROW(ann::feature_set_from_string("lidar"), harbour::common::input_error);
}
