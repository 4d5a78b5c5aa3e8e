// The model's check figures (docs/model.md), which come from an independent implementation of
// exactly these equations: steady speeds at 300/600/900/1200 rpm and the steady yaw rate at
// 600 rpm, δ = +20°, each to 3 significant figures.

#include "harbour/dynamics/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace {

using harbour::dynamics::body_force;
using harbour::dynamics::command;
using harbour::dynamics::plant_model;
using harbour::dynamics::ship_params;
using harbour::dynamics::state;

constexpr double deg = std::numbers::pi / 180.0;

// Runs the default boat from rest under a constant command until it has settled, checking on
// the way that it really has (the last 10 s change the speed and yaw rate by < 1e-6).
state settle(const command& c, double duration_s)
{
    plant_model model{ship_params{}};
    state s{};
    state ten_s_before{};
    const int steps = static_cast<int>(duration_s / 0.1);
    for (int k = 0; k < steps; ++k) {
        if (k == steps - 100) {
            ten_s_before = s;
        }
        s = model.step(s, c, body_force{}, 0.1, 10);
    }
    EXPECT_NEAR(s.u, ten_s_before.u, 1e-6) << "not settled";
    EXPECT_NEAR(s.r, ten_s_before.r, 1e-8) << "not settled";
    return s;
}

// Rounds to 3 significant figures, as the figures are quoted.
double sig3(double a)
{
    if (a == 0.0) {
        return 0.0;
    }
    const double scale = std::pow(10.0, 2 - std::floor(std::log10(std::fabs(a))));
    return std::round(a * scale) / scale;
}

TEST(CheckFigures, SteadySpeedsStraightAhead)
{
    const double rpm[] = {300, 600, 900, 1200};
    const double expected[] = {0.724, 1.023, 1.253, 1.447};
    for (int i = 0; i < 4; ++i) {
        const state s = settle(command{0.0, rpm[i]}, 300.0);
        EXPECT_EQ(sig3(s.u), sig3(expected[i])) << rpm[i] << " rpm: u = " << s.u;
        EXPECT_NEAR(s.u, expected[i], 0.0015) << rpm[i] << " rpm";
        EXPECT_EQ(s.v, 0.0);
        EXPECT_EQ(s.r, 0.0);
        EXPECT_EQ(s.y, 0.0);
    }
}

TEST(CheckFigures, SteadyYawRateAt600RpmRudderPlus20)
{
    const state s = settle(command{20.0 * deg, 600.0}, 600.0);
    const double r_deg_s = s.r / deg;
    EXPECT_EQ(sig3(r_deg_s), sig3(-1.564)) << "r = " << r_deg_s << " deg/s";
    EXPECT_NEAR(r_deg_s, -1.564, 0.0015);
}

} // namespace
