// Real receiver logs through harbour's NMEA reader, the sentence mapper and the estimator: the
// heading and rate of turn the estimator reports are checked against the raw sentences, read
// here with sscanf, independently of the NMEA library and the mapper.
//   gpsd_saab-r4.log: a gyro (HEHDT) and a rate-of-turn sensor (HEROT), replayed on the
//     sentences' own UTC.
//   gpsd_bundg_zeus_9.log: a magnetic compass at 10 Hz (SDHDG with variation, no deviation), no
//     rate of turn: r from heading differences; replayed on receive times spread over the log.

#include "harbour/nav/estimator.hpp"
#include "harbour/nav/sentence_mapper.hpp"
#include "harbour/nmea/reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace std::chrono_literals;
namespace nav = harbour::nav;

constexpr double deg = std::numbers::pi / 180.0;

std::string log_text(const std::string& name)
{
    const std::filesystem::path p = std::filesystem::path(HARBOUR_TEST_NAV_LOGS) / name;
    std::ifstream in(p, std::ios::binary);
    if (!in) {
        return {};
    }
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// ddmm.mmmm,H → degrees, read from the raw text.
double raw_angle(const char* field, char hemisphere)
{
    const double v = std::atof(field);
    const double d = std::floor(v / 100.0) + std::fmod(v, 100.0) / 60.0;
    return hemisphere == 'S' || hemisphere == 'W' ? -d : d;
}

double wrapped_diff(double a, double b)
{
    return std::remainder(a - b, 2.0 * std::numbers::pi);
}

TEST(Replay, SaabGyroAndRateOfTurn)
{
    const std::string text = log_text("gpsd_saab-r4.log");
    if (text.empty()) {
        GTEST_SKIP() << "no " << HARBOUR_TEST_NAV_LOGS << "/gpsd_saab-r4.log (the shared logs)";
    }
    std::optional<nav::estimator> est;
    nav::sentence_mapper mapper{nav::time_source::sentence_utc};
    const nav::wall_time rx{}; // no receive times: untimed sentences take the latest UTC
    double raw_psi = std::nan(""), raw_r = std::nan(""), raw_lat = 0, raw_lon = 0, raw_sog = 0;
    int epochs = 0;
    harbour::nmea::reader reader;
    reader.feed(text, [&](const harbour::nmea::reader::result& r) {
        const auto* s = std::get_if<harbour::nmea::sentence>(&r.outcome);
        if (s == nullptr) {
            return;
        }
        const std::string line(r.text);
        char lat[32], lon[32], ns = 0, ew = 0;
        double sog = 0;
        if (std::sscanf(line.c_str(), "$HEHDT,%lf,T", &raw_psi) == 1) {
        } else if (std::sscanf(line.c_str(), "$HEROT,%lf,A", &raw_r) == 1) {
        } else if (std::sscanf(line.c_str(), "$GPRMC,%*[^,],A,%31[^,],%c,%31[^,],%c,%lf", lat, &ns,
                       lon, &ew, &sog)
            == 5) {
            raw_lat = raw_angle(lat, ns);
            raw_lon = raw_angle(lon, ew);
            raw_sog = sog;
        }
        for (const auto& m : mapper.map(*s, rx)) {
            if (!est) {
                const auto& f = std::get<nav::position_fix>(m); // the first is a fix (GLL)
                est.emplace(nav::local_frame{nav::datum{f.lat_deg, f.lon_deg}});
            }
            est->add(m);
            if (!std::holds_alternative<nav::yaw_rate>(m)) {
                continue;
            }
            // The ROT closes each second's burst: the state at its time.
            const auto at = std::get<nav::yaw_rate>(m).at;
            const auto e = est->at(at);
            ++epochs;
            ASSERT_TRUE(e.pose.valid) << line;
            ASSERT_TRUE(e.velocity.valid) << line;
            EXPECT_EQ(e.pose.psi_from, nav::heading_source::heading);
            EXPECT_NEAR(wrapped_diff(e.pose.psi_rad, raw_psi * deg), 0.0, 1e-12);
            EXPECT_EQ(e.velocity.r_from, nav::rate_source::yaw_rate);
            EXPECT_NEAR(e.velocity.r_rad_s, raw_r * deg / 60.0, 1e-15);
            const auto p = est->frame().forward(raw_lat, raw_lon);
            EXPECT_NEAR(e.pose.x_m, p.x_m, 1e-6);
            EXPECT_NEAR(e.pose.y_m, p.y_m, 1e-6);
            // 0.5 kn is below the course threshold: u = SOG, v = 0.
            EXPECT_FALSE(e.velocity.course_used);
            EXPECT_NEAR(e.velocity.u_mps, raw_sog * 1852.0 / 3600.0, 1e-12);
            EXPECT_EQ(e.velocity.v_mps, 0.0);
            // Every input of the epoch carries the epoch's UTC: 2011-06-01 13:07:xx.
            EXPECT_EQ(std::chrono::floor<std::chrono::days>(at),
                std::chrono::sys_days{std::chrono::year{2011} / 6 / 1});
            EXPECT_EQ(e.pose.at, at);
        }
    });
    EXPECT_EQ(epochs, 12);
    EXPECT_EQ(mapper.counters().no_time, 0u);
}

TEST(Replay, ZeusMagneticCompassRateFromHeadings)
{
    const std::string text = log_text("gpsd_bundg_zeus_9.log");
    if (text.empty()) {
        GTEST_SKIP() << "no " << HARBOUR_TEST_NAV_LOGS
                     << "/gpsd_bundg_zeus_9.log (the shared logs)";
    }
    // The log holds 148 s in about 5000 lines: one line every 148/5000 s of receive time.
    std::size_t lines = 0;
    for (const char c : text) {
        lines += c == '\n' ? 1 : 0;
    }
    const double line_s = 148.0 / static_cast<double>(lines);
    const nav::wall_time t0 = nav::wall_time{} + std::chrono::seconds(1'534'758'456);
    const auto received = [&](std::size_t line) {
        return t0
            + std::chrono::duration_cast<nav::wall_clock::duration>(
                std::chrono::duration<double>(line_s * static_cast<double>(line)));
    };

    // A datum on the IJsselmeer, where the log was recorded, so that every heading from the
    // first line on reaches the estimator.
    nav::estimator est{nav::local_frame{nav::datum{52.85, 5.31}}};
    nav::sentence_mapper mapper; // receive times
    std::deque<std::pair<double, double>> raw; // (t s, true heading rad) of the last 2 s
    int epochs = 0, worst_line = 0;
    double worst = 0.0, max_rate = 0.0;
    harbour::nmea::reader reader;
    reader.feed(text, [&](const harbour::nmea::reader::result& r) {
        const auto* s = std::get_if<harbour::nmea::sentence>(&r.outcome);
        if (s == nullptr) {
            return;
        }
        const std::string line(r.text);
        const nav::wall_time t = received(r.line);
        const double ts = std::chrono::duration<double>(t - t0).count();
        double sensor = 0, variation = 0;
        char ew = 0;
        // No deviation in these HDGs: true = sensor + variation (east positive).
        if (std::sscanf(line.c_str(), "$SDHDG,%lf,,,%lf,%c", &sensor, &variation, &ew) == 3) {
            raw.emplace_back(ts, (sensor + (ew == 'E' ? variation : -variation)) * deg);
            while (raw.front().first < ts - 2.0) {
                raw.pop_front();
            }
        }
        for (const auto& m : mapper.map(*s, t)) {
            est.add(m);
        }
        if (s->type != "RMC" || raw.size() < 10) {
            return;
        }
        const auto e = est.at(t);
        ++epochs;
        ASSERT_TRUE(e.pose.valid) << line;
        ASSERT_TRUE(e.velocity.valid) << line;
        EXPECT_NEAR(wrapped_diff(e.pose.psi_rad, raw.back().second), 0.0, 1e-12) << line;
        EXPECT_EQ(e.velocity.r_from, nav::rate_source::heading_difference);
        // The rate over the same 2 s from the raw headings: unwrapped step by step, then the
        // least-squares slope, written out here.
        double turned = 0.0, st = 0.0, sp = 0.0;
        std::vector<double> unwrapped;
        for (std::size_t i = 0; i < raw.size(); ++i) {
            if (i > 0) {
                turned += wrapped_diff(raw[i].second, raw[i - 1].second);
            }
            unwrapped.push_back(turned);
            st += raw[i].first;
            sp += turned;
        }
        const double n = static_cast<double>(raw.size());
        double num = 0.0, den = 0.0;
        for (std::size_t i = 0; i < raw.size(); ++i) {
            num += (raw[i].first - st / n) * (unwrapped[i] - sp / n);
            den += (raw[i].first - st / n) * (raw[i].first - st / n);
        }
        const double r_ref = num / den;
        const double err = std::abs(e.velocity.r_rad_s - r_ref);
        if (err > worst) {
            worst = err;
            worst_line = static_cast<int>(r.line);
        }
        EXPECT_LT(err, 1e-9) << line << ": r " << e.velocity.r_rad_s / deg << " °/s, raw "
                             << r_ref / deg << " °/s";
        // And it is a rate of turn a yacht sails with (the compass swings with the waves).
        EXPECT_LT(std::abs(e.velocity.r_rad_s), 5.0 * deg) << line;
        max_rate = std::max(max_rate, std::abs(r_ref));
        // A sailing yacht at 5-7 kn on a steady course: the sway from course and heading is a
        // leeway of a few degrees, never more than a quarter of the speed.
        EXPECT_LT(std::abs(e.velocity.v_mps), 0.25 * std::abs(e.velocity.u_mps)) << line;
    });
    EXPECT_GT(epochs, 140);
    EXPECT_EQ(mapper.counters().no_variation, 0u);
    // The log turns: a rate of zero everywhere would not test the differences.
    EXPECT_GT(max_rate, 0.5 * deg);
    std::printf(
        "zeus: %d epochs, worst |r - r_raw| = %.3g deg/s (line %d), largest |r| %.2f deg/s\n",
        epochs, worst / deg, worst_line, max_rate / deg);
}

} // namespace
