// The estimator on synthetic measurements made from a known motion: the lever arm on a turning
// boat, body velocities from speed and course, the yaw rate from a rate sensor and from heading
// differences across north, staleness and the bookkeeping of bad inputs.

#include "harbour/common/error.hpp"
#include "harbour/nav/estimator.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

namespace {

using namespace std::chrono_literals;
using harbour::nav::datum;
using harbour::nav::estimator;
using harbour::nav::estimator_settings;
using harbour::nav::ground_velocity;
using harbour::nav::heading;
using harbour::nav::heading_source;
using harbour::nav::local_frame;
using harbour::nav::position_fix;
using harbour::nav::rate_source;
using harbour::nav::wall_time;
using harbour::nav::yaw_rate;

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;
const datum harbour_datum{52.85, 5.31};
const wall_time t0 = wall_time{} + std::chrono::seconds(1'600'000'000);

wall_time at_s(double s)
{
    return t0 + std::chrono::duration_cast<wall_time::duration>(std::chrono::duration<double>(s));
}

// A fix whose antenna sits at (x, y) of the local frame.
position_fix fix_at(const local_frame& f, wall_time t, double x, double y)
{
    const auto g = f.reverse(x, y);
    position_fix p;
    p.at = t;
    p.lat_deg = g.lat_deg;
    p.lon_deg = g.lon_deg;
    p.quality = 2;
    return p;
}

// The boat: midship on a known path with known body velocities; the antenna's measurements
// made from it by rigid-body kinematics, written out independently of the estimator.
struct truth {
    double x, y, psi, u, v, r;
};

truth boat_at(double t)
{
    // Constant u, v, r: midship moves on a circle. ψ(t) = ψ0 + r t; the earth velocity is
    // R(ψ)(u, v); integrate in closed form.
    const double u = 2.0, v = 0.3, r = 0.2, psi0 = 350.0 * deg;
    const double psi = psi0 + r * t;
    // ∫ R(ψ)(u, v) dt with dψ = r dt.
    const double x
        = (u * (std::sin(psi) - std::sin(psi0)) + v * (std::cos(psi) - std::cos(psi0))) / r;
    const double y
        = (-u * (std::cos(psi) - std::cos(psi0)) + v * (std::sin(psi) - std::sin(psi0))) / r;
    return {100.0 + x, -40.0 + y, psi, u, v, r};
}

TEST(Estimator, LeverArmOnATurningBoat)
{
    const local_frame frame{harbour_datum};
    estimator_settings s;
    s.antenna = {-2.5, 0.8}; // aft of midship, to starboard
    estimator est{frame, s};
    for (int k = 0; k <= 50; ++k) {
        const double t = 0.2 * k;
        const truth b = boat_at(t);
        const double c = std::cos(b.psi), sn = std::sin(b.psi);
        // Antenna position p + R(ψ) a; velocity R(ψ)(u − r a_y, v + r a_x).
        const double ax = s.antenna.x_m, ay = s.antenna.y_m;
        const double xa = b.x + c * ax - sn * ay, ya = b.y + sn * ax + c * ay;
        const double ub = b.u - b.r * ay, vb = b.v + b.r * ax;
        const double vn = c * ub - sn * vb, ve = sn * ub + c * vb;
        est.add(fix_at(frame, at_s(t), xa, ya));
        est.add(heading{at_s(t), std::fmod(b.psi, 2.0 * pi)});
        est.add(yaw_rate{at_s(t), b.r});
        est.add(ground_velocity{at_s(t), std::hypot(vn, ve), std::atan2(ve, vn) + 2.0 * pi});

        const auto e = est.at(at_s(t + 0.05));
        ASSERT_TRUE(e.pose.valid) << t;
        ASSERT_TRUE(e.velocity.valid) << t;
        EXPECT_NEAR(e.pose.x_m, b.x, 1e-5) << t;
        EXPECT_NEAR(e.pose.y_m, b.y, 1e-5) << t;
        EXPECT_NEAR(harbour::nav::wrap_pi(e.pose.psi_rad - b.psi), 0.0, 1e-12);
        EXPECT_NEAR(e.velocity.u_mps, b.u, 1e-9) << t;
        EXPECT_NEAR(e.velocity.v_mps, b.v, 1e-9) << t;
        EXPECT_NEAR(e.velocity.r_rad_s, b.r, 1e-12);
        EXPECT_TRUE(e.velocity.course_used);
        EXPECT_TRUE(e.velocity.lever_arm_corrected);
        EXPECT_EQ(e.velocity.r_from, rate_source::yaw_rate);
        const auto st = e.state();
        ASSERT_TRUE(st.has_value());
        EXPECT_EQ(st->x, e.pose.x_m);
        EXPECT_EQ(st->u, e.velocity.u_mps);
    }
    // Without the lever arm the same measurements put midship metres off.
    estimator plain{frame};
    const truth b = boat_at(0.0);
    const double c = std::cos(b.psi), sn = std::sin(b.psi);
    plain.add(fix_at(frame, t0, b.x + c * -2.5 - sn * 0.8, b.y + sn * -2.5 + c * 0.8));
    plain.add(heading{t0, b.psi});
    EXPECT_GT(std::hypot(plain.at(t0).pose.x_m - b.x, plain.at(t0).pose.y_m - b.y), 2.6);
}

TEST(Estimator, BodyVelocityFromSpeedAndCourse)
{
    const local_frame frame{harbour_datum};
    estimator est{frame};
    est.add(heading{t0, 350.0 * deg});
    est.add(yaw_rate{t0, 0.0});
    // Course 20° to starboard of the heading, across north: u = sog cos 20°, v = sog sin 20°.
    est.add(ground_velocity{t0, 1.5, 10.0 * deg});
    auto e = est.at(t0);
    EXPECT_NEAR(e.velocity.u_mps, 1.5 * std::cos(20.0 * deg), 1e-12);
    EXPECT_NEAR(e.velocity.v_mps, 1.5 * std::sin(20.0 * deg), 1e-12);
    EXPECT_TRUE(e.velocity.course_used);
    EXPECT_TRUE(e.velocity.valid);
    EXPECT_FALSE(e.pose.valid); // no fix yet

    // Going astern: course opposite the heading.
    est.add(ground_velocity{at_s(0.1), 0.5, 170.0 * deg});
    e = est.at(at_s(0.1));
    EXPECT_NEAR(e.velocity.u_mps, -0.5, 1e-12);
    EXPECT_NEAR(e.velocity.v_mps, 0.0, 1e-12);

    // Below 0.3 m/s the course is noise: u = SOG, v = 0.
    est.add(ground_velocity{at_s(0.2), 0.25, 170.0 * deg});
    e = est.at(at_s(0.2));
    EXPECT_DOUBLE_EQ(e.velocity.u_mps, 0.25);
    EXPECT_DOUBLE_EQ(e.velocity.v_mps, 0.0);
    EXPECT_FALSE(e.velocity.course_used);
    EXPECT_TRUE(e.velocity.valid);
}

TEST(Estimator, CourseStandsInForAMissingHeadingOnlyWhenMoving)
{
    const local_frame frame{harbour_datum};
    estimator est{frame};
    est.add(fix_at(frame, t0, 10.0, 20.0));
    est.add(ground_velocity{t0, 2.0, 30.0 * deg});
    auto e = est.at(t0);
    ASSERT_TRUE(e.pose.valid);
    EXPECT_EQ(e.pose.psi_from, heading_source::course);
    EXPECT_NEAR(e.pose.psi_rad, 30.0 * deg, 1e-15);
    EXPECT_NEAR(e.velocity.u_mps, 2.0, 1e-12);
    EXPECT_NEAR(e.velocity.v_mps, 0.0, 1e-12);
    EXPECT_FALSE(e.velocity.valid); // no yaw rate, and no headings to difference

    est.add(ground_velocity{at_s(0.5), 0.2, 30.0 * deg});
    e = est.at(at_s(0.5));
    EXPECT_FALSE(e.pose.valid);
    EXPECT_EQ(e.pose.psi_from, heading_source::none);
    EXPECT_TRUE(e.geo.valid); // the antenna's fix needs no heading
}

TEST(Estimator, YawRateFromHeadingsAcrossNorth)
{
    const local_frame frame{harbour_datum};
    estimator est{frame};
    // 10 Hz headings turning at −4°/s (to port) through north: 5°, 4.6°, …, 0.2°, 359.8°, …
    const double rate = -4.0 * deg;
    for (int k = 0; k <= 30; ++k) {
        const double t = 0.1 * k;
        est.add(heading{at_s(t), harbour::nav::wrap_two_pi(5.0 * deg + rate * t)});
    }
    auto e = est.at(at_s(3.0));
    EXPECT_EQ(e.velocity.r_from, rate_source::heading_difference);
    EXPECT_NEAR(e.velocity.r_rad_s, rate, 1e-9);
    EXPECT_NEAR(e.pose.psi_rad, harbour::nav::wrap_two_pi(5.0 * deg - 12.0 * deg), 1e-12);
    // The rate rests on the oldest heading of the 2 s window.
    EXPECT_EQ(e.velocity.at, at_s(1.0));

    // A rate of turn sensor, when fresh, is preferred and used as it is.
    est.add(yaw_rate{at_s(3.0), -0.05});
    e = est.at(at_s(3.1));
    EXPECT_EQ(e.velocity.r_from, rate_source::yaw_rate);
    EXPECT_DOUBLE_EQ(e.velocity.r_rad_s, -0.05);
    // Once it is stale the headings take over again (they are fresh up to 1 s after 3.0).
    est.add(heading{at_s(4.05), harbour::nav::wrap_two_pi(5.0 * deg + rate * 4.05)});
    e = est.at(at_s(4.1));
    EXPECT_EQ(e.velocity.r_from, rate_source::heading_difference);
    EXPECT_NEAR(e.velocity.r_rad_s, rate, 1e-9);
    // And with every heading stale there is no rate at all.
    e = est.at(at_s(5.2));
    EXPECT_EQ(e.velocity.r_from, rate_source::none);
}

TEST(Estimator, NoisyHeadingsGiveAFilteredRate)
{
    const local_frame frame{harbour_datum};
    estimator est{frame};
    // A 10 Hz compass quantised to 0.1° while turning at 1.5°/s through 359° → 1°.
    for (int k = 0; k <= 40; ++k) {
        const double t = 0.1 * k;
        const double psi_deg = std::round((357.0 + 1.5 * t) * 10.0) / 10.0;
        est.add(heading{at_s(t), std::fmod(psi_deg, 360.0) * deg});
    }
    const auto e = est.at(at_s(4.0));
    EXPECT_NEAR(e.velocity.r_rad_s, 1.5 * deg, 0.02 * deg);
}

TEST(Estimator, StaleInputsAreNotValid)
{
    const local_frame frame{harbour_datum};
    estimator est{frame};
    est.add(fix_at(frame, t0, 5.0, 5.0));
    est.add(heading{at_s(0.5), 0.1});
    est.add(yaw_rate{at_s(0.5), 0.0});
    est.add(ground_velocity{at_s(0.5), 1.0, 0.1});
    auto e = est.at(at_s(0.9));
    EXPECT_TRUE(e.pose.valid);
    EXPECT_TRUE(e.geo.valid);
    EXPECT_TRUE(e.velocity.valid);
    EXPECT_EQ(e.pose.at, t0); // the fix is the older input
    EXPECT_EQ(e.velocity.at, at_s(0.5));

    e = est.at(at_s(1.1)); // the fix is 1.1 s old
    EXPECT_FALSE(e.pose.valid);
    EXPECT_FALSE(e.geo.valid);
    EXPECT_TRUE(e.velocity.valid);
    EXPECT_NEAR(e.pose.x_m, 5.0, 1e-6); // still reported, with its time
    EXPECT_EQ(e.geo.at, t0);

    e = est.at(at_s(1.6)); // everything older than 1 s
    EXPECT_FALSE(e.velocity.valid);
    EXPECT_FALSE(e.state().has_value());

    // A measurement later than now: the clocks disagree, so not valid.
    e = est.at(at_s(-0.1));
    EXPECT_FALSE(e.geo.valid);

    // A longer limit keeps it.
    estimator_settings s;
    s.position_max_age_s = 2.0;
    estimator patient{frame, s};
    patient.add(fix_at(frame, t0, 5.0, 5.0));
    EXPECT_TRUE(patient.at(at_s(1.5)).geo.valid);
}

TEST(Estimator, AccuracyAndQualityPassThrough)
{
    const local_frame frame{harbour_datum};
    estimator est{frame};
    auto f = fix_at(frame, t0, 0.0, 0.0);
    f.hdop = 1.2;
    f.alt_m = 3.5;
    est.add(f);
    auto e = est.at(t0);
    EXPECT_DOUBLE_EQ(*e.geo.h_accuracy_m, 1.2 * 5.0);
    EXPECT_DOUBLE_EQ(*e.pose.h_accuracy_m, 1.2 * 5.0);
    EXPECT_EQ(e.geo.quality, 2);
    EXPECT_EQ(*e.geo.alt_m, 3.5);
    EXPECT_EQ(e.geo.lat_deg, f.lat_deg);
    f.at = at_s(0.1);
    f.h_accuracy_m = 0.02;
    f.quality = 4;
    est.add(f);
    e = est.at(at_s(0.1));
    EXPECT_DOUBLE_EQ(*e.geo.h_accuracy_m, 0.02);
    EXPECT_EQ(e.geo.quality, 4);
}

TEST(Estimator, BadInputsAreCountedNotUsed)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const local_frame frame{harbour_datum};
    estimator est{frame};
    auto good = fix_at(frame, at_s(1.0), 1.0, 2.0);
    est.add(good);
    auto bad = good;
    bad.lat_deg = nan;
    est.add(bad);
    auto no_fix = good;
    no_fix.quality = 0;
    no_fix.at = at_s(1.1);
    est.add(no_fix);
    auto old = fix_at(frame, at_s(0.5), 50.0, 50.0);
    est.add(old);
    auto far = good;
    far.lat_deg = -52.0;
    far.at = at_s(1.2);
    est.add(far);
    est.add(heading{at_s(1.0), nan});
    est.add(ground_velocity{at_s(1.0), -1.0, 0.0});
    est.add(yaw_rate{at_s(1.0), std::numeric_limits<double>::infinity()});
    const auto& c = est.counters();
    EXPECT_EQ(c.accepted, 1u);
    EXPECT_EQ(c.non_finite, 4u);
    EXPECT_EQ(c.no_fix, 1u);
    EXPECT_EQ(c.out_of_order, 1u);
    EXPECT_EQ(c.outside_frame, 1u);
    const auto e = est.at(at_s(1.2));
    EXPECT_NEAR(e.geo.lat_deg, good.lat_deg, 0.0);

    estimator_settings s;
    s.heading_max_age_s = nan;
    EXPECT_THROW(estimator(frame, s), harbour::common::input_error);
}

} // namespace
