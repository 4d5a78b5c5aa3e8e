// The NMEA → measurement mapping on hand-written sentences (through harbour's NMEA reader):
// validity rules, units, magnetic to true with deviation and variation signs, HDM with and
// without a known variation, and both time sources.

#include "harbour/nav/sentence_mapper.hpp"
#include "harbour/nmea/reader.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace {

using namespace std::chrono_literals;
using harbour::nav::ground_velocity;
using harbour::nav::heading;
using harbour::nav::measurement;
using harbour::nav::position_fix;
using harbour::nav::sentence_mapper;
using harbour::nav::time_source;
using harbour::nav::wall_time;
using harbour::nav::yaw_rate;

constexpr double deg = std::numbers::pi / 180.0;
const wall_time rx = wall_time{} + std::chrono::seconds(1'700'000'000);

// "$BODY*HH" with the checksum computed here.
harbour::nmea::sentence parse(const std::string& body)
{
    unsigned sum = 0;
    for (const char c : body) {
        sum ^= static_cast<unsigned char>(c);
    }
    char hex[4];
    std::snprintf(hex, sizeof hex, "%02X", sum & 0xFFu);
    const auto r = harbour::nmea::parse_sentence("$" + body + "*" + hex);
    if (const auto* s = std::get_if<harbour::nmea::sentence>(&r)) {
        return *s;
    }
    ADD_FAILURE() << "the reader refused " << body;
    return {};
}

std::vector<measurement> map(sentence_mapper& m, const std::string& body, wall_time t = rx)
{
    return m.map(parse(body), t);
}

double psi_of(const std::vector<measurement>& ms)
{
    EXPECT_EQ(ms.size(), 1u);
    if (ms.size() != 1 || !std::holds_alternative<heading>(ms[0])) {
        ADD_FAILURE() << "no heading";
        return std::nan("");
    }
    return std::get<heading>(ms[0]).psi_rad;
}

TEST(SentenceMapper, RmcGivesFixAndVelocityOnlyWhenValid)
{
    sentence_mapper m;
    auto ms = map(m, "GPRMC,094737,A,5251.0093,N,00518.8170,E,5.6,230.5,200818,1.4,E,D");
    ASSERT_EQ(ms.size(), 2u);
    const auto& f = std::get<position_fix>(ms[0]);
    EXPECT_NEAR(f.lat_deg, 52.0 + 51.0093 / 60.0, 1e-12);
    EXPECT_NEAR(f.lon_deg, 5.0 + 18.8170 / 60.0, 1e-12);
    EXPECT_EQ(f.quality, 2); // mode D
    EXPECT_EQ(f.at, rx);
    const auto& g = std::get<ground_velocity>(ms[1]);
    EXPECT_DOUBLE_EQ(g.sog_mps, 5.6 * 1852.0 / 3600.0);
    EXPECT_NEAR(*g.cog_rad, 230.5 * deg, 1e-12);
    EXPECT_EQ(m.variation_deg(), 1.4);

    EXPECT_TRUE(map(m, "GPRMC,094738,V,5251.0093,N,00518.8170,E,5.6,230.5,200818,,,N").empty());
    EXPECT_TRUE(map(m, "GPRMC,094738,A,5251.0093,N,00518.8170,E,5.6,230.5,200818,,,N").empty());
    EXPECT_EQ(m.counters().no_fix, 2u);
    EXPECT_EQ(m.counters().no_velocity, 2u);
}

TEST(SentenceMapper, FixSentences)
{
    sentence_mapper m;
    auto ms = map(m, "GPGGA,130711,5012.7908,N,00806.8796,W,4,12,0.8,3.5,M,46.8,M,,");
    ASSERT_EQ(ms.size(), 1u);
    const auto& f = std::get<position_fix>(ms[0]);
    EXPECT_EQ(f.quality, 4);
    EXPECT_NEAR(f.lon_deg, -(8.0 + 6.8796 / 60.0), 1e-12);
    EXPECT_EQ(*f.hdop, 0.8);
    EXPECT_EQ(*f.alt_m, 3.5);
    EXPECT_TRUE(map(m, "GPGGA,130711,5012.7908,N,00806.8796,W,0,,,,,,,,").empty());

    EXPECT_EQ(
        std::get<position_fix>(map(m, "GPGLL,5012.7908,N,00806.8796,W,130711,A,D")[0]).quality, 2);
    EXPECT_TRUE(map(m, "GPGLL,5012.7908,N,00806.8796,W,130711,V,N").empty());

    ms = map(m, "GNGNS,130711,5012.7908,N,00806.8796,W,ADN,14,0.9,3.0,46.8,,");
    ASSERT_EQ(ms.size(), 1u);
    EXPECT_EQ(std::get<position_fix>(ms[0]).quality, 2); // the best of A, D, N
    EXPECT_TRUE(map(m, "GNGNS,130711,5012.7908,N,00806.8796,W,NN,0,,,,,").empty());
}

TEST(SentenceMapper, VtgSpeedInKnotsOrKmh)
{
    sentence_mapper m;
    auto ms = map(m, "GPVTG,3.0,T,,,1.0,N,1.9,K,A");
    EXPECT_DOUBLE_EQ(std::get<ground_velocity>(ms.at(0)).sog_mps, 1852.0 / 3600.0);
    ms = map(m, "GPVTG,,T,,,,N,3.6,K,A");
    EXPECT_DOUBLE_EQ(std::get<ground_velocity>(ms.at(0)).sog_mps, 1.0);
    EXPECT_FALSE(std::get<ground_velocity>(ms.at(0)).cog_rad.has_value());
    EXPECT_TRUE(map(m, "GPVTG,3.0,T,,,1.0,N,1.9,K,N").empty());
}

TEST(SentenceMapper, TrueHeadings)
{
    sentence_mapper m;
    EXPECT_NEAR(psi_of(map(m, "HEHDT,359.9,T")), 359.9 * deg, 1e-12);
    EXPECT_NEAR(psi_of(map(m, "GPTHS,12.5,A")), 12.5 * deg, 1e-12);
    EXPECT_NEAR(psi_of(map(m, "GPTHS,12.5,E")), 12.5 * deg, 1e-12);
    EXPECT_TRUE(map(m, "GPTHS,12.5,V").empty());
    EXPECT_TRUE(map(m, "GPTHS,12.5,M").empty());
    EXPECT_NEAR(
        psi_of(map(m, "PASHR,085335.000,224.19,T,-01.26,+00.83,+00.00,0.101,0.113,0.267,1,0")),
        224.19 * deg, 1e-12);
    EXPECT_TRUE(
        map(m, "PASHR,085335.000,224.19,,-01.26,+00.83,+00.00,0.101,0.113,0.267,1,0").empty());
    EXPECT_EQ(m.counters().invalid_heading, 3u);
}

TEST(SentenceMapper, MagneticToTrueSigns)
{
    sentence_mapper m;
    // magnetic = 100 + 2 (E) = 102; true = 102 − 5 (W) = 97.
    EXPECT_NEAR(psi_of(map(m, "HCHDG,100.0,2.0,E,5.0,W")), 97.0 * deg, 1e-12);
    // magnetic = 100 − 2 (W) = 98; true = 98 + 5 (E) = 103.
    EXPECT_NEAR(psi_of(map(m, "HCHDG,100.0,2.0,W,5.0,E")), 103.0 * deg, 1e-12);
    // Across north: 358 + 1.3 E + 1.0 E = 360.3 → 0.3°.
    EXPECT_NEAR(psi_of(map(m, "HCHDG,358.0,1.0,E,1.3,E")), 0.3 * deg, 1e-12);
    // No deviation: the sensor is taken as magnetic; the variation the sentence gives is used.
    EXPECT_NEAR(psi_of(map(m, "SDHDG,229.8,,,1.3,E")), 231.1 * deg, 1e-12);
}

TEST(SentenceMapper, HdmNeedsAKnownVariation)
{
    sentence_mapper m;
    EXPECT_TRUE(map(m, "HCHDM,45.0,M").empty());
    EXPECT_EQ(m.counters().no_variation, 1u);
    // A magnetic sensor without a variation of its own, nor one known: not used either.
    EXPECT_TRUE(map(m, "HCHDG,45.0,,,,").empty());
    EXPECT_EQ(m.counters().no_variation, 2u);
    // An RMC brings one (3.5° W).
    map(m, "GPRMC,120000,A,5012.0,N,00806.0,W,0.5,3.0,010611,3.5,W,A");
    EXPECT_EQ(m.variation_deg(), -3.5);
    EXPECT_NEAR(psi_of(map(m, "HCHDM,45.0,M")), 41.5 * deg, 1e-12);
    EXPECT_NEAR(psi_of(map(m, "HCHDG,45.0,,,,")), 41.5 * deg, 1e-12);
    // The latest variation wins, from an HDG as well.
    map(m, "HCHDG,10.0,,,2.0,E");
    EXPECT_NEAR(psi_of(map(m, "HCHDM,45.0,M")), 47.0 * deg, 1e-12);
}

TEST(SentenceMapper, RateOfTurn)
{
    sentence_mapper m;
    auto ms = map(m, "HEROT,-90.0,A");
    ASSERT_EQ(ms.size(), 1u);
    // −90°/min = −1.5°/s, bow to port.
    EXPECT_NEAR(std::get<yaw_rate>(ms[0]).r_rad_s, -1.5 * deg, 1e-15);
    EXPECT_TRUE(map(m, "HEROT,12.0,V").empty());
    EXPECT_TRUE(map(m, "HEROT,,A").empty());
    EXPECT_EQ(m.counters().invalid_rate, 2u);
}

TEST(SentenceMapper, SentenceUtcTime)
{
    using namespace std::chrono;
    sentence_mapper m{time_source::sentence_utc};
    // No date yet: nothing can be stamped.
    EXPECT_TRUE(map(m, "GPGGA,235959.5,5012.7908,N,00806.8796,W,1,8,1.0,3.0,M,,,,").empty());
    EXPECT_TRUE(map(m, "HEHDT,10.0,T").empty());
    EXPECT_EQ(m.counters().no_time, 2u);

    auto ms = map(m, "GPRMC,235959.50,A,5012.7908,N,00806.8796,W,0.5,3.0,311218,,,A", rx);
    const wall_time expected = sys_days{2018y / December / 31} + 23h + 59min + 59s + 500ms;
    EXPECT_EQ(std::get<position_fix>(ms.at(0)).at, expected);
    // An untimed sentence 0.2 s of receive time later: the latest UTC + 0.2 s.
    ms = map(m, "HEHDT,10.0,T", rx + 200ms);
    EXPECT_EQ(std::get<heading>(ms.at(0)).at, expected + 200ms);
    // Past midnight before the next date: the next day.
    ms = map(m, "GPGGA,000000.5,5012.7908,N,00806.8796,W,1,8,1.0,3.0,M,,,,", rx + 1s);
    EXPECT_EQ(
        std::get<position_fix>(ms.at(0)).at, wall_time{sys_days{2019y / January / 1} + 500ms});
    // ZDA sets date and time.
    EXPECT_TRUE(map(m, "GPZDA,120000,01,06,2011,00,00", rx).empty());
    ms = map(m, "HEROT,6.0,A", rx);
    EXPECT_EQ(std::get<yaw_rate>(ms.at(0)).at, wall_time{sys_days{2011y / June / 1} + 12h});

    // Receive time mode ignores the sentence's own time.
    sentence_mapper live;
    ms = map(live, "GPGGA,000000.5,5012.7908,N,00806.8796,W,1,8,1.0,3.0,M,,,,", rx);
    EXPECT_EQ(std::get<position_fix>(ms.at(0)).at, rx);
}

} // namespace
