// The NMEA writer: checksums computed here independently, fields parsed back by a parser of
// this file's own, positions round-tripped to well below a millimetre.

#include "harbour/common/error.hpp"
#include "harbour/nmea/writer.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace nmea = harbour::nmea;
using namespace std::chrono;

namespace {

// Splits "$BODY*HH\r\n", checks its frame and checksum, and returns BODY's comma fields.
std::vector<std::string> parse(const std::string& s)
{
    EXPECT_GE(s.size(), 6u);
    EXPECT_EQ(s.front(), '$');
    EXPECT_EQ(s.substr(s.size() - 2), "\r\n");
    const auto star = s.rfind('*');
    EXPECT_NE(star, std::string::npos);
    EXPECT_EQ(star, s.size() - 5) << s;
    const std::string body = s.substr(1, star - 1);
    int x = 0;
    for (const char c : body) {
        x ^= static_cast<unsigned char>(c);
    }
    char hex[3];
    std::snprintf(hex, sizeof hex, "%02X", x);
    EXPECT_EQ(s.substr(star + 1, 2), std::string(hex)) << s;
    std::vector<std::string> f;
    std::string cur;
    for (const char c : body) {
        if (c == ',') {
            f.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    f.push_back(cur);
    return f;
}

// ddmm.mmmm (or dddmm.mmmm) and a hemisphere letter back to signed degrees.
double ddmm(const std::string& v, const std::string& hemi, int degree_digits)
{
    const double deg = std::stod(v.substr(0, degree_digits));
    const double min = std::stod(v.substr(degree_digits));
    EXPECT_LT(min, 60.0);
    const double a = deg + min / 60.0;
    return (hemi == "S" || hemi == "W") ? -a : a;
}

// 2024-06-01 12:34:56.78 UTC
nmea::out::utc_time when()
{
    return sys_days{year{2024} / June / 1} + hours{12} + minutes{34} + seconds{56}
    + milliseconds{780};
}

} // namespace

TEST(NmeaWriter, ChecksumIsXorOfTheBody)
{
    // The textbook GGA example; its checksum 47 is the one printed in the standard's examples.
    EXPECT_EQ(
        nmea::checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), "47");
    EXPECT_EQ(nmea::checksum(""), "00");
    EXPECT_EQ(
        nmea::frame("GPHDT,1.000,T"), "$GPHDT,1.000,T*" + nmea::checksum("GPHDT,1.000,T") + "\r\n");
    EXPECT_THROW(nmea::frame("GP*HDT"), harbour::common::input_error);
    EXPECT_THROW(nmea::frame("GPHDT\r\n"), harbour::common::input_error);
}

TEST(NmeaWriter, RmcFields)
{
    nmea::out::rmc r;
    r.utc = when();
    r.lat_deg = 59.5;
    r.lon_deg = -10.25;
    r.sog_kn = 5.8315;
    r.cog_deg = 84.4;
    const auto line = nmea::out::format_rmc("GN", r);
    const auto f = parse(line);
    ASSERT_EQ(f.size(), 13u) << line;
    EXPECT_EQ(f[0], "GNRMC");
    EXPECT_EQ(f[1], "123456.78");
    EXPECT_EQ(f[2], "A");
    EXPECT_EQ(f[3], "5930.0000000");
    EXPECT_EQ(f[4], "N");
    EXPECT_EQ(f[5], "01015.0000000");
    EXPECT_EQ(f[6], "W");
    EXPECT_NEAR(std::stod(f[7]), 5.8315, 5e-4);
    EXPECT_NEAR(std::stod(f[8]), 84.4, 1e-3);
    EXPECT_EQ(f[9], "010624");
    EXPECT_EQ(f[12], "A");

    r.valid = false;
    r.cog_deg.reset();
    const auto g = parse(nmea::out::format_rmc("GP", r));
    EXPECT_EQ(g[2], "V");
    EXPECT_EQ(g[8], "");
}

TEST(NmeaWriter, GgaVtgHdtRotFields)
{
    nmea::out::gga g;
    g.utc = when();
    g.lat_deg = -33.5;
    g.lon_deg = 151.125;
    g.quality = 4;
    g.satellites = 7;
    g.hdop = 1.25;
    g.altitude_m = 12.3456;
    auto f = parse(nmea::out::format_gga("GP", g));
    ASSERT_EQ(f.size(), 15u);
    EXPECT_EQ(f[0], "GPGGA");
    EXPECT_EQ(f[1], "123456.78");
    EXPECT_NEAR(ddmm(f[2], f[3], 2), -33.5, 1e-12);
    EXPECT_NEAR(ddmm(f[4], f[5], 3), 151.125, 1e-12);
    EXPECT_EQ(f[6], "4");
    EXPECT_EQ(std::stoi(f[7]), 7);
    EXPECT_NEAR(std::stod(f[8]), 1.25, 0.051);
    EXPECT_NEAR(std::stod(f[9]), 12.3456, 1e-3);
    EXPECT_EQ(f[10], "M");

    nmea::out::vtg v;
    v.cog_deg = -0.5; // wrapped into [0, 360)
    v.sog_kn = 10.0;
    f = parse(nmea::out::format_vtg("GP", v));
    ASSERT_EQ(f.size(), 10u);
    EXPECT_NEAR(std::stod(f[1]), 359.5, 1e-9);
    EXPECT_EQ(f[2], "T");
    EXPECT_NEAR(std::stod(f[5]), 10.0, 1e-9);
    EXPECT_NEAR(std::stod(f[7]), 18.52, 1e-9);
    EXPECT_EQ(f[9], "A");

    f = parse(nmea::out::format_hdt("HC", {359.9999}));
    EXPECT_EQ(f[0], "HCHDT");
    EXPECT_EQ(f[1], "0.000"); // never 360.000
    EXPECT_EQ(f[2], "T");
    f = parse(nmea::out::format_hdt("HC", {720.0 + 12.3456}));
    EXPECT_NEAR(std::stod(f[1]), 12.3456, 5e-4);

    f = parse(nmea::out::format_rot("HE", {-12.345, true}));
    EXPECT_EQ(f[0], "HEROT");
    EXPECT_NEAR(std::stod(f[1]), -12.345, 0.005 + 1e-12);
    EXPECT_EQ(f[2], "A");
}

TEST(NmeaWriter, PositionRoundTripsBelowAMillimetre)
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> lat(-89.9, 89.9), lon(-180.0, 180.0);
    constexpr double metres_per_deg = 1852.0 * 60.0; // on a meridian; along a parallel less
    double worst_m = 0.0;
    for (int i = 0; i < 20000; ++i) {
        nmea::out::gga g;
        g.utc = when();
        g.lat_deg = lat(rng);
        g.lon_deg = lon(rng);
        const auto f = parse(nmea::out::format_gga("GP", g));
        const double dlat = (ddmm(f[2], f[3], 2) - g.lat_deg) * metres_per_deg;
        const double dlon = (ddmm(f[4], f[5], 3) - g.lon_deg) * metres_per_deg;
        worst_m = std::max({worst_m, std::fabs(dlat), std::fabs(dlon)});
    }
    EXPECT_LT(worst_m, 1e-3);
    EXPECT_GT(worst_m, 0.0); // the round trip is really quantised, i.e. this test measures it
}

TEST(NmeaWriter, MinutesRoundingCarriesIntoTheDegree)
{
    nmea::out::gga g;
    g.utc = when();
    g.lat_deg = 10.0 - 1e-12; // 9°59.99999999…'
    g.lon_deg = -(20.0 - 1e-12);
    const auto f = parse(nmea::out::format_gga("GP", g));
    EXPECT_EQ(f[2], "1000.0000000");
    EXPECT_EQ(f[4], "02000.0000000");
    EXPECT_EQ(f[5], "W");
}

TEST(NmeaWriter, TimeRoundingCarriesIntoTheDate)
{
    nmea::out::rmc r;
    r.utc = sys_days{year{2023} / December / 31} + hours{23} + minutes{59} + seconds{59}
        + milliseconds{996};
    const auto f = parse(nmea::out::format_rmc("GP", r));
    EXPECT_EQ(f[1], "000000.00");
    EXPECT_EQ(f[9], "010124");
}

TEST(NmeaWriter, RejectsWhatItCannotWrite)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    nmea::out::rmc r;
    r.utc = when();
    EXPECT_THROW(nmea::out::format_rmc("G", r), harbour::common::input_error);
    EXPECT_THROW(nmea::out::format_rmc("gp", r), harbour::common::input_error);
    EXPECT_THROW(nmea::out::format_rmc("GP,", r), harbour::common::input_error);
    r.lat_deg = nan;
    EXPECT_THROW(nmea::out::format_rmc("GP", r), harbour::common::domain_error);
    r.lat_deg = 91.0;
    EXPECT_THROW(nmea::out::format_rmc("GP", r), harbour::common::domain_error);
    r.lat_deg = 0.0;
    r.lon_deg = -180.5;
    EXPECT_THROW(nmea::out::format_rmc("GP", r), harbour::common::domain_error);
    r.lon_deg = 0.0;
    r.sog_kn = -1.0;
    EXPECT_THROW(nmea::out::format_rmc("GP", r), harbour::common::domain_error);
    r.sog_kn = 1.0;
    r.cog_deg = std::numeric_limits<double>::infinity();
    EXPECT_THROW(nmea::out::format_rmc("GP", r), harbour::common::domain_error);
    r.cog_deg.reset();
    r.mode = 'x';
    EXPECT_THROW(nmea::out::format_rmc("GP", r), harbour::common::domain_error);
    EXPECT_THROW(nmea::out::format_hdt("HC", {nan}), harbour::common::domain_error);
    EXPECT_THROW(nmea::out::format_rot("HC", {nan, true}), harbour::common::domain_error);
    nmea::out::gga g;
    g.quality = 10;
    EXPECT_THROW(nmea::out::format_gga("GP", g), harbour::common::domain_error);
    g.quality = 1;
    g.satellites = 100;
    EXPECT_THROW(nmea::out::format_gga("GP", g), harbour::common::domain_error);
}
