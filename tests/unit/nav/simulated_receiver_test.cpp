// The simulated receiver: lever-arm geometry on a turning boat, SOG/COG from body velocity,
// seeded noise, latency and rates, each checked against numbers worked out here (sentences
// parsed by this file's own parser, lat/lon mapped back with GeographicLib).

#include "harbour/common/error.hpp"
#include "harbour/nav/simulated_receiver.hpp"
#include "harbour/nmea/reader.hpp"

#include <gtest/gtest.h>

#include <GeographicLib/LocalCartesian.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

namespace nav = harbour::nav;
using harbour::dynamics::state;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double knot = 1852.0 / 3600.0; // m/s

std::vector<std::string> fields(const std::string& line)
{
    const auto star = line.rfind('*');
    std::vector<std::string> f;
    std::string cur;
    for (std::size_t i = 1; i < star; ++i) {
        if (line[i] == ',') {
            f.push_back(cur);
            cur.clear();
        } else {
            cur += line[i];
        }
    }
    f.push_back(cur);
    return f;
}

double ddmm(const std::string& v, const std::string& hemi, int degree_digits)
{
    const double a
        = std::stod(v.substr(0, degree_digits)) + std::stod(v.substr(degree_digits)) / 60.0;
    return (hemi == "S" || hemi == "W") ? -a : a;
}

nav::receiver_config base()
{
    nav::receiver_config c;
    c.origin = {57.7, 11.9, 10.0};
    c.epoch = std::chrono::sys_days{std::chrono::year{2024} / 6 / 1} + std::chrono::hours{12};
    c.position_rate_hz = 10.0;
    c.heading_rate_hz = 10.0;
    return c;
}

struct local {
    double north = 0, east = 0;
};

// A sentence's position back on the datum's tangent plane.
local where(const nav::receiver_config& c, const std::vector<std::string>& rmc)
{
    GeographicLib::LocalCartesian lc(c.origin.lat_deg, c.origin.lon_deg, c.origin.alt_m);
    double e = 0, n = 0, u = 0;
    lc.Forward(ddmm(rmc[3], rmc[4], 2), ddmm(rmc[5], rmc[6], 3), c.origin.alt_m, e, n, u);
    return {n, e};
}

std::string type(const std::string& line)
{
    return line.substr(3, 3);
}

double wrap180(double a)
{
    a = std::fmod(a + 180.0, 360.0);
    return a < 0 ? a + 180.0 : a - 180.0;
}

} // namespace

TEST(SimulatedReceiver, LeverArmOnATurningBoat)
{
    auto c = base();
    c.antenna_x_m = 2.0; // 2 m ahead of midship
    c.antenna_y_m = -0.5; // 0.5 m to port
    nav::simulated_receiver rx(c);
    // Heading 30°, surge 4 m/s, sway 0.3 m/s, turning 10°/s to starboard.
    const state s{100.0, -40.0, pi / 6, 4.0, 0.3, 10.0 * pi / 180.0};
    const auto lines = rx.step(0.0, s);
    ASSERT_EQ(lines.size(), 5u); // RMC GGA VTG HDT ROT
    EXPECT_EQ(lines[0].line.substr(0, 6), "$GPRMC");
    EXPECT_EQ(lines[1].line.substr(0, 6), "$GPGGA");
    EXPECT_EQ(lines[2].line.substr(0, 6), "$GPVTG");
    EXPECT_EQ(lines[3].line.substr(0, 6), "$HCHDT");
    EXPECT_EQ(lines[4].line.substr(0, 6), "$HCROT");

    // Worked by hand: R(30°)·(2, −0.5) = (2·0.8660 + 0.5·0.5, 2·0.5 − 0.5·0.8660).
    const double n_exp = 100.0 + 2.0 * std::cos(pi / 6) + 0.5 * std::sin(pi / 6);
    const double e_exp = -40.0 + 2.0 * std::sin(pi / 6) - 0.5 * std::cos(pi / 6);
    const auto rmc = fields(lines[0].line);
    const auto p = where(c, rmc);
    EXPECT_NEAR(p.north, n_exp, 1e-3);
    EXPECT_NEAR(p.east, e_exp, 1e-3);
    // The antenna without the lever arm would be 2 m off: the test sees the arm.
    EXPECT_GT(std::hypot(p.north - 100.0, p.east + 40.0), 2.0);

    // Body velocity at the antenna: (u − r·ay, v + r·ax), then rotated by ψ.
    const double r = 10.0 * pi / 180.0;
    const double ub = 4.0 + r * 0.5, vb = 0.3 + r * 2.0;
    const double vn = ub * std::cos(pi / 6) - vb * std::sin(pi / 6);
    const double ve = ub * std::sin(pi / 6) + vb * std::cos(pi / 6);
    EXPECT_NEAR(std::stod(rmc[7]) * knot, std::hypot(vn, ve), 1e-3);
    EXPECT_NEAR(std::stod(rmc[8]), std::atan2(ve, vn) * 180.0 / pi, 2e-3);
    const auto vtg = fields(lines[2].line);
    EXPECT_EQ(vtg[1], rmc[8]);
    EXPECT_EQ(vtg[5], rmc[7]);

    EXPECT_NEAR(std::stod(fields(lines[3].line)[1]), 30.0, 1e-3);
    EXPECT_NEAR(std::stod(fields(lines[4].line)[1]), 600.0, 0.006); // 10°/s = 600°/min
}

TEST(SimulatedReceiver, CircleAtTheAntennaMatchesTheGeometry)
{
    // A steady turn: midship on a circle of radius R = u / r about a fixed centre. The antenna
    // at ax ahead then runs on a circle of radius hypot(R, ax) about the same centre, at
    // speed r·hypot(R, ax). Stepping the state by hand along the circle and checking
    // each sentence against that.
    auto c = base();
    c.antenna_x_m = 3.0;
    c.heading_output = c.rot_output = false;
    nav::simulated_receiver rx(c);
    const double u = 5.0, r = 0.2, R = u / r; // 25 m
    const double cn = 0.0, ce = R; // centre to starboard of the start, heading north
    int checked = 0;
    for (int k = 0; k <= 100; ++k) {
        const double t = 0.1 * k;
        const double psi = r * t;
        // Midship on the circle about (cn, ce), heading tangent to it.
        const double xm = cn + R * std::sin(psi);
        const double ym = ce - R * std::cos(psi);
        const state st{xm, ym, psi, u, 0.0, r};
        for (const auto& l : rx.step(t, st)) {
            if (type(l.line) != "RMC") {
                continue;
            }
            const auto f = fields(l.line);
            const auto p = where(c, f);
            EXPECT_NEAR(std::hypot(p.north - cn, p.east - ce), std::hypot(R, 3.0), 2e-3);
            EXPECT_NEAR(std::stod(f[7]) * knot, r * std::hypot(R, 3.0), 1e-3);
            // The antenna's course leads the heading by atan(ax / R).
            EXPECT_NEAR(
                wrap180(std::stod(f[8]) - psi * 180.0 / pi), std::atan2(3.0, R) * 180.0 / pi, 2e-3);
            ++checked;
        }
    }
    EXPECT_EQ(checked, 101);
}

TEST(SimulatedReceiver, RatesAndLatency)
{
    auto c = base();
    c.position_rate_hz = 2.0;
    c.heading_rate_hz = 10.0;
    c.latency_s = 0.25;
    nav::simulated_receiver rx(c);
    std::map<std::string, int> count;
    std::vector<nav::timed_line> all;
    double last_due = -1.0;
    for (int k = 0; k <= 200; ++k) { // 0 … 10 s at 20 Hz
        const double t = 0.05 * k;
        for (auto& l : rx.step(t, state{3.0 * t, 0.0, 0.0, 3.0, 0.0, 0.0})) {
            EXPECT_LE(l.due_s, t + 1e-9); // never early
            EXPECT_GT(l.due_s, t - 0.05 - 1e-9); // handed out at the first step it is due
            EXPECT_GE(l.due_s, last_due); // in order
            last_due = l.due_s;
            ++count[type(l.line)];
            all.push_back(l);
        }
    }
    // Samples at 0 … 10 s, due 0.25 s later: those of t ≤ 9.75 s are out by t = 10 s.
    EXPECT_EQ(count["RMC"], 20); // 0, 0.5, …, 9.5
    EXPECT_EQ(count["GGA"], 20);
    EXPECT_EQ(count["VTG"], 20);
    EXPECT_EQ(count["HDT"], 98); // 0, 0.1, …, 9.7
    EXPECT_EQ(count["ROT"], 98);
    EXPECT_GT(rx.pending(), 0u);
    // The sentence due at d describes time d − latency: its UTC and its position say so.
    for (const auto& l : all) {
        if (type(l.line) != "RMC") {
            continue;
        }
        const auto f = fields(l.line);
        const double sample_t = l.due_s - 0.25;
        const int cs = static_cast<int>(std::lround(sample_t * 100.0));
        char hhmmss[32];
        std::snprintf(hhmmss, sizeof hhmmss, "1200%02d.%02d", cs / 100, cs % 100);
        EXPECT_EQ(f[1], hhmmss);
        EXPECT_EQ(f[9], "010624");
        EXPECT_NEAR(where(c, f).north, 3.0 * sample_t, 1e-3);
    }
}

TEST(SimulatedReceiver, OffGridStepsAreCarriedBackToTheSampleTime)
{
    auto c = base();
    c.position_rate_hz = 1.0;
    c.heading_output = c.rot_output = false;
    nav::simulated_receiver rx(c);
    std::vector<double> norths;
    for (double t = 0.03; t < 5.0; t += 0.07) { // steps never land on whole seconds
        for (const auto& l : rx.step(t, state{3.0 * t, 0.0, 0.0, 3.0, 0.0, 0.0})) {
            if (type(l.line) == "RMC") {
                norths.push_back(where(c, fields(l.line)).north);
                EXPECT_NEAR(norths.back(), 3.0 * l.due_s, 1e-3);
                EXPECT_NEAR(l.due_s, std::round(l.due_s), 1e-9);
            }
        }
    }
    EXPECT_EQ(norths.size(), 4u); // 1, 2, 3, 4 s (the first call is at 0.03 s)
}

TEST(SimulatedReceiver, NoiseIsSeededAndHasTheSetSigma)
{
    auto c = base();
    c.noise = {0.5, 0.2, 0.05, 3.0};
    c.seed = 42;
    const auto run = [](const nav::receiver_config& cfg) {
        nav::simulated_receiver rx(cfg);
        std::vector<std::string> out;
        for (int k = 0; k < 4000; ++k) {
            const double t = 0.1 * k;
            for (auto& l : rx.step(t, state{0.0, 3.0 * t, pi / 2, 3.0, 0.0, 0.01})) {
                out.push_back(std::move(l.line));
            }
        }
        return out;
    };
    const auto a = run(c);
    EXPECT_EQ(a, run(c));
    auto other = c;
    other.seed = 43;
    EXPECT_NE(a, run(other));

    // Sample σ of each quantity against truth.
    double sn = 0, se = 0, ss = 0, sh = 0, sr = 0;
    int np = 0, nh = 0, nr = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const auto f = fields(a[i]);
        const auto ty = type(a[i]);
        if (ty == "RMC") {
            const double t = 0.1 * np;
            const auto p = where(c, f);
            // Truth: heading east at 3 m/s, the antenna at midship.
            sn += std::pow(p.north, 2);
            se += std::pow(p.east - 3.0 * t, 2);
            ss += std::pow(std::stod(f[7]) * knot - 3.0, 2);
            ++np;
        } else if (ty == "HDT") {
            sh += std::pow(wrap180(std::stod(f[1]) - 90.0), 2);
            ++nh;
        } else if (ty == "ROT") {
            sr += std::pow(std::stod(f[1]) - 0.01 * 180.0 / pi * 60.0, 2);
            ++nr;
        }
    }
    ASSERT_EQ(np, 4000);
    ASSERT_EQ(nh, 4000);
    ASSERT_EQ(nr, 4000);
    // 4000 samples: the sample σ is within ~2.2 % (1σ) of the true one; allow 8 %.
    EXPECT_NEAR(std::sqrt(sn / np), 0.5, 0.04);
    EXPECT_NEAR(std::sqrt(se / np), 0.5, 0.04);
    EXPECT_NEAR(std::sqrt(ss / np), 0.05, 0.004);
    EXPECT_NEAR(std::sqrt(sh / nh), 0.2, 0.016);
    EXPECT_NEAR(std::sqrt(sr / nr), 3.0, 0.24);
}

TEST(SimulatedReceiver, RejectsBadConfigAndState)
{
    using harbour::common::domain_error;
    using harbour::common::input_error;
    const auto bad = [](auto mutate) {
        auto c = base();
        mutate(c);
        return c;
    };
    EXPECT_THROW(
        nav::simulated_receiver(bad([](auto& c) { c.position_rate_hz = 0; })), input_error);
    EXPECT_THROW(
        nav::simulated_receiver(bad([](auto& c) { c.heading_rate_hz = -1; })), input_error);
    EXPECT_THROW(nav::simulated_receiver(bad([](auto& c) { c.latency_s = -0.1; })), input_error);
    EXPECT_THROW(
        nav::simulated_receiver(bad([](auto& c) { c.noise.position_m = -1; })), input_error);
    EXPECT_THROW(
        nav::simulated_receiver(bad([](auto& c) { c.heading_talker = "hc"; })), input_error);
    EXPECT_THROW(nav::simulated_receiver(bad([](auto& c) { c.origin.lat_deg = 90; })), input_error);
    EXPECT_THROW(nav::simulated_receiver(bad(
                     [](auto& c) { c.antenna_x_m = std::numeric_limits<double>::quiet_NaN(); })),
        input_error);

    nav::simulated_receiver rx(base());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(rx.step(nan, state{}), domain_error);
    EXPECT_THROW(rx.step(0.0, state{0, 0, nan, 0, 0, 0}), domain_error);
    EXPECT_NO_THROW(rx.step(1.0, state{}));
    EXPECT_THROW(rx.step(0.5, state{}), domain_error);
}

// What the receiver sends, harbour's own strict reader takes: every sentence within NMEA's
// length, its checksum right, its fields in range, at far-from-zero coordinates (three-digit
// west longitude, southern latitude) with a deep altitude and every sentence type on.
TEST(SimulatedReceiver, EverySentencePassesTheStrictReader)
{
    auto c = base();
    c.origin = {-37.8123456, -122.4567891, 1234.5};
    c.antenna_height_m = 3.25;
    c.noise = {0.5, 0.3, 0.05, 2.0};
    nav::simulated_receiver rx(c);
    std::map<std::string, int> types;
    harbour::dynamics::state s;
    for (int k = 0; k <= 50; ++k) {
        s.x = 812.345678 + 0.3 * k;
        s.y = -947.654321;
        s.psi = 3.1 + 0.01 * k;
        s.u = 4.2;
        s.v = -0.3;
        s.r = 0.05;
        for (const auto& l : rx.step(0.1 * k, s)) {
            const std::string text = l.line.substr(0, l.line.size() - 2); // without CR LF
            const auto parsed = harbour::nmea::parse_sentence(text);
            const auto* ok = std::get_if<harbour::nmea::sentence>(&parsed);
            ASSERT_NE(ok, nullptr)
                << text << " ("
                << harbour::nmea::to_string(std::get<harbour::nmea::rejection>(parsed).reason)
                << ")";
            ++types[ok->type];
        }
    }
    for (const char* t : {"RMC", "GGA", "VTG", "HDT", "ROT"}) {
        EXPECT_GE(types[t], 40) << t;
    }
}
