// The docking criterion, angle wrapping and the signs of the demonstrator (docs/pilot.md).

#include "harbour/common/error.hpp"
#include "harbour/guidance/docking.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace g = harbour::guidance;
using harbour::dynamics::state;

namespace {
constexpr double pi = std::numbers::pi;
double deg(double d)
{
    return d * pi / 180.0;
}
state at(double x, double y, double psi)
{
    state s;
    s.x = x;
    s.y = y;
    s.psi = psi;
    return s;
}
} // namespace

TEST(wrap_pi, half_open_interval)
{
    EXPECT_DOUBLE_EQ(g::wrap_pi(0.0), 0.0);
    EXPECT_DOUBLE_EQ(g::wrap_pi(pi), pi);
    EXPECT_DOUBLE_EQ(g::wrap_pi(-pi), pi); // −π maps to +π: the interval is (−π, π]
    EXPECT_NEAR(g::wrap_pi(3 * pi), pi, 1e-12);
    EXPECT_NEAR(g::wrap_pi(deg(370)), deg(10), 1e-12);
    EXPECT_NEAR(g::wrap_pi(deg(-190)), deg(170), 1e-12);
    EXPECT_NEAR(g::wrap_pi(deg(181)), deg(-179), 1e-12);
    EXPECT_NEAR(g::wrap_pi(1000.0 * pi + 0.5), 0.5, 1e-9);
    EXPECT_TRUE(std::isnan(g::wrap_pi(std::numeric_limits<double>::quiet_NaN())));
}

TEST(docking, default_goal_is_the_paper_berth)
{
    const g::docking_goal goal;
    EXPECT_TRUE(g::is_docked(at(75, 35, deg(15)), goal));
    EXPECT_TRUE(g::is_docked(at(75 + 3.7, 35 - 1.7, deg(15.7)), goal));
    EXPECT_FALSE(g::is_docked(at(75 + 3.8, 35, deg(15)), goal)); // 3.75 m allowed in x
    EXPECT_FALSE(g::is_docked(at(75, 35 + 1.8, deg(15)), goal)); // 1.75 m in y
    EXPECT_FALSE(g::is_docked(at(75, 35, deg(15.8)), goal)); // 0.75° in ψ
    EXPECT_FALSE(g::is_docked(at(0, 0, 0), goal));
}

TEST(docking, exactly_at_the_tolerance_boundary_is_docked)
{
    // Binary-exact numbers, so the boundary is hit exactly: tolerance 0.25 of 80 m, 40 m, 1 rad.
    g::docking_goal goal{80.0, 40.0, 1.0, 0.25};
    EXPECT_TRUE(g::is_docked(at(100.0, 30.0, 1.25), goal));
    EXPECT_TRUE(g::is_docked(at(60.0, 50.0, 0.75), goal));
    EXPECT_FALSE(g::is_docked(at(std::nextafter(100.0, 200.0), 30.0, 1.0), goal));
    EXPECT_FALSE(g::is_docked(at(80.0, std::nextafter(50.0, 100.0), 1.0), goal));
    EXPECT_FALSE(g::is_docked(at(80.0, 40.0, std::nextafter(1.25, 2.0)), goal));
}

TEST(docking, absolute_tolerances_replace_the_fraction_component_by_component)
{
    // A berth at 0° heading: 5 % of 0° would allow no heading error at all; the absolute
    // 0.75° (the paper's box at its own berth) does. x keeps its fraction (5 % of 80 m = 4 m).
    g::docking_goal goal{80.0, 40.0, 0.0, 0.05};
    goal.tolerance_y_m = 1.75;
    goal.tolerance_psi_rad = deg(0.75);
    const auto b = g::bounds_of(goal);
    EXPECT_DOUBLE_EQ(b.x_m, 4.0);
    EXPECT_DOUBLE_EQ(b.y_m, 1.75);
    EXPECT_DOUBLE_EQ(b.psi_rad, deg(0.75));
    EXPECT_TRUE(g::is_docked(at(83.9, 41.7, deg(0.7)), goal));
    EXPECT_TRUE(g::is_docked(at(76.1, 38.3, deg(-0.7)), goal));
    EXPECT_FALSE(g::is_docked(at(84.1, 40.0, 0.0), goal)); // x: the fraction, 4 m
    EXPECT_FALSE(g::is_docked(at(80.0, 41.8, 0.0), goal)); // y: 1.75 m, not 2 m
    EXPECT_FALSE(g::is_docked(at(80.0, 40.0, deg(0.8)), goal));
    // Without them, the same berth can never be docked in heading except exactly.
    const g::docking_goal fraction_only{80.0, 40.0, 0.0, 0.05};
    EXPECT_FALSE(g::is_docked(at(80.0, 40.0, deg(0.01)), fraction_only));
    EXPECT_DOUBLE_EQ(g::bounds_of(fraction_only).psi_rad, 0.0);
    // A negative or NaN absolute tolerance never widens the box: the fraction stays.
    g::docking_goal odd{80.0, 40.0, 1.0, 0.25};
    odd.tolerance_x_m = -100.0;
    odd.tolerance_y_m = std::numeric_limits<double>::quiet_NaN();
    EXPECT_DOUBLE_EQ(g::bounds_of(odd).x_m, 20.0);
    EXPECT_DOUBLE_EQ(g::bounds_of(odd).y_m, 10.0);
}

TEST(docking, heading_error_is_wrapped)
{
    // Berth heading 179°: a boat at −179° is 2° off, not 358°.
    g::docking_goal goal{75.0, 35.0, deg(179), 0.05}; // 8.95° allowed
    EXPECT_TRUE(g::is_docked(at(75, 35, deg(-179)), goal));
    EXPECT_TRUE(g::is_docked(at(75, 35, deg(179) + 2 * pi), goal));
    const auto e = g::error_to(at(76, 34, deg(-179)), goal);
    EXPECT_DOUBLE_EQ(e.x_m, 1.0);
    EXPECT_DOUBLE_EQ(e.y_m, -1.0);
    EXPECT_NEAR(e.psi_rad, deg(2), 1e-12);
}

TEST(docking, non_finite_state_never_docks)
{
    const g::docking_goal goal;
    EXPECT_FALSE(g::is_docked(at(std::numeric_limits<double>::quiet_NaN(), 35, deg(15)), goal));
    EXPECT_FALSE(g::is_docked(at(75, 35, std::numeric_limits<double>::infinity()), goal));
}

TEST(pilot, boat_right_of_the_line_steers_back_to_port)
{
    // Berth line along north (ψ_T = 0) through (75, 0). A boat heading north but 2 m east
    // (starboard of the line) must turn to port: positive δ.
    const g::docking_goal goal{75.0, 0.0, 0.0, 0.05};
    const g::pilot_gains k;
    const double dmax = deg(35);
    const auto right = g::pilot_command(at(0, 2, 0), goal, k, dmax);
    EXPECT_GT(right.rudder_rad, 0.0);
    const auto left = g::pilot_command(at(0, -2, 0), goal, k, dmax);
    EXPECT_LT(left.rudder_rad, 0.0);
    EXPECT_DOUBLE_EQ(left.rudder_rad, -right.rudder_rad); // symmetric law
    // ψ_d = −atan2(2, 12); δ = −2 (ψ_d − 0), inside the 35° limit
    EXPECT_NEAR(right.rudder_rad, 2.0 * std::atan2(2.0, 12.0), 1e-12);
    // Far off the line the rudder saturates.
    EXPECT_DOUBLE_EQ(g::pilot_command(at(0, 30, 0), goal, k, dmax).rudder_rad, dmax);
    // On the line, heading along it, not turning: no rudder.
    EXPECT_DOUBLE_EQ(g::pilot_command(at(0, 0, 0), goal, k, dmax).rudder_rad, 0.0);
}

TEST(pilot, heading_error_and_yaw_rate_signs)
{
    const g::docking_goal goal{75.0, 0.0, 0.0, 0.05};
    const g::pilot_gains k;
    const double dmax = deg(35);
    // On the line but pointing 10° to starboard: turn to port (δ > 0), δ = 2·10°.
    EXPECT_NEAR(g::pilot_command(at(0, 0, deg(10)), goal, k, dmax).rudder_rad, deg(20), 1e-12);
    // Turning to starboard at 1°/s on course: the damping term counters it, δ = 8 s · r.
    state s = at(0, 0, 0);
    s.r = deg(1);
    EXPECT_NEAR(g::pilot_command(s, goal, k, dmax).rudder_rad, deg(8), 1e-12);
    // Large errors saturate at the limit.
    EXPECT_DOUBLE_EQ(g::pilot_command(at(0, 0, deg(90)), goal, k, dmax).rudder_rad, dmax);
    EXPECT_DOUBLE_EQ(g::pilot_command(at(0, 0, deg(-90)), goal, k, dmax).rudder_rad, -dmax);
    // Pointing almost backwards across ±180°: wrapped, so the turn is the short way.
    const auto back = g::pilot_command(at(0, 0, deg(-179)), goal, k, dmax);
    EXPECT_DOUBLE_EQ(back.rudder_rad, -dmax);
}

TEST(pilot, rpm_schedule_along_the_track)
{
    const g::docking_goal goal{75.0, 35.0, deg(15), 0.05};
    const g::pilot_gains k;
    const double dmax = deg(35);
    const double c = std::cos(goal.psi_rad), sn = std::sin(goal.psi_rad);
    const auto on_line = [&](double to_go) {
        return at(goal.x_m - to_go * c, goal.y_m - to_go * sn, goal.psi_rad);
    };
    EXPECT_DOUBLE_EQ(g::pilot_command(on_line(100), goal, k, dmax).rpm, 600.0);
    EXPECT_DOUBLE_EQ(g::pilot_command(on_line(40), goal, k, dmax).rpm, 600.0);
    EXPECT_NEAR(g::pilot_command(on_line(30), goal, k, dmax).rpm, 450.0, 1e-9);
    EXPECT_NEAR(g::pilot_command(on_line(20), goal, k, dmax).rpm, 300.0, 1e-9);
    EXPECT_DOUBLE_EQ(g::pilot_command(on_line(5), goal, k, dmax).rpm, 250.0);
    EXPECT_DOUBLE_EQ(g::pilot_command(on_line(-0.5), goal, k, dmax).rpm, 0.0); // past the berth
    // Cross-track offset does not change the along-track distance.
    const state off = at(goal.x_m - 30 * c - 5 * sn, goal.y_m - 30 * sn + 5 * c, goal.psi_rad);
    EXPECT_NEAR(g::pilot_command(off, goal, k, dmax).rpm, 450.0, 1e-9);
}

TEST(pilot, rejects_non_finite_state)
{
    const g::docking_goal goal;
    EXPECT_THROW(
        g::pilot_command(at(std::nan(""), 0, 0), goal, {}, deg(35)), harbour::common::domain_error);
}
