// Harbour files: the shipped example loads, a berth given by latitude and longitude lands where
// the local frame puts it, and every bad file is refused with its file, line and key. The
// antenna's lever arm in ship files: optional, defaulting to midship, bounded by the hull.

#include "harbour/common/error.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/nav/harbour_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

namespace {

using harbour::common::config_error;
using harbour::nav::parse_harbour;

constexpr double deg = std::numbers::pi / 180.0;

config_error refused(const std::string& text)
{
    try {
        parse_harbour(text, "h.toml");
    } catch (const config_error& e) {
        return e;
    }
    ADD_FAILURE() << "accepted:\n" << text;
    return config_error("", 0, "", "");
}

const std::string head = "[harbour]\nname = \"t\"\n[datum]\nlat_deg = 52.85\nlon_deg = 5.31\n";

TEST(HarbourFile, ExampleLoads)
{
    const auto h = harbour::nav::load_harbour_file(HARBOUR_TEST_HARBOUR_FILE);
    EXPECT_FALSE(h.name.empty());
    EXPECT_GT(h.origin.lat_deg, -90.0);
    EXPECT_DOUBLE_EQ(h.dock.x_m, 75.0);
    EXPECT_DOUBLE_EQ(h.dock.y_m, 35.0);
    EXPECT_NEAR(h.dock.psi_rad, 15.0 * deg, 1e-15);
    EXPECT_FALSE(h.dock.geo.has_value());
}

TEST(HarbourFile, BerthByLatLonGoesThroughTheLocalFrame)
{
    const auto h = parse_harbour(
        head + "[berth]\nlat_deg = 52.851\nlon_deg = 5.3085\nheading_deg = -90\n", "h.toml");
    const harbour::nav::local_frame frame{h.origin};
    const auto p = frame.forward(52.851, 5.3085);
    EXPECT_DOUBLE_EQ(h.dock.x_m, p.x_m);
    EXPECT_DOUBLE_EQ(h.dock.y_m, p.y_m);
    EXPECT_GT(h.dock.x_m, 100.0); // 0.001° north is about 111 m
    EXPECT_LT(h.dock.y_m, -90.0); // west
    EXPECT_NEAR(h.dock.psi_rad, 270.0 * deg, 1e-12);
    ASSERT_TRUE(h.dock.geo.has_value());
    EXPECT_EQ(h.dock.geo->lat_deg, 52.851);
}

TEST(HarbourFile, BadFilesNameFileLineAndKey)
{
    auto e = refused(head + "[berth]\nx_m = 1\ny_m = 2\nlat_deg = 52.0\nheading_deg = 0\n");
    EXPECT_EQ(e.line(), 9);
    EXPECT_EQ(e.key(), "berth.lat_deg");
    EXPECT_NE(std::string(e.what()).find("not both"), std::string::npos);

    e = refused(head + "[berth]\nx_m = 1\nheading_deg = 0\n");
    EXPECT_EQ(e.key(), "berth.y_m");

    e = refused(head + "[berth]\nheading_deg = 0\n");
    EXPECT_EQ(e.key(), "berth.x_m");

    e = refused("[harbour]\nname = \"t\"\n[datum]\nlat_deg = 90\nlon_deg = 0\n"
                "[berth]\nx_m = 1\ny_m = 2\nheading_deg = 0\n");
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(std::string(e.what()).find("pole"), std::string::npos);

    e = refused("[harbour]\nname = \"t\"\n[datum]\nlat_deg = 12\nlon_deg = 200\n"
                "[berth]\nx_m = 1\ny_m = 2\nheading_deg = 0\n");
    EXPECT_EQ(e.key(), "datum.lon_deg");

    e = refused(head + "[berth]\nx_m = 1\ny_m = 2\nheading_deg = 0\nheadng_tol = 3\n");
    EXPECT_EQ(e.line(), 10);
    EXPECT_EQ(e.key(), "berth.headng_tol");

    e = refused(head + "[berth]\nx_m = nan\ny_m = 2\nheading_deg = 0\n");
    EXPECT_EQ(e.key(), "berth.x_m");

    e = refused(head + "[berth]\nlat_deg = -52.0\nlon_deg = 5.31\nheading_deg = 0\n");
    EXPECT_NE(std::string(e.what()).find("km"), std::string::npos);

    EXPECT_EQ(std::string(refused(head).what()).rfind("h.toml:", 0), 0u);
}

std::string shipped_ship()
{
    std::ifstream in(HARBOUR_TEST_SHIP_FILE);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(ShipAntenna, OptionalDefaultsToMidship)
{
    const auto plain = harbour::config::parse_ship(shipped_ship(), "s.toml");
    EXPECT_EQ(plain.antenna.x_m, 0.0);
    EXPECT_EQ(plain.antenna.y_m, 0.0);

    const auto with
        = harbour::config::parse_ship(shipped_ship() + "[antenna]\nx_m = -1.2\ny_m = 0.4\n", "s");
    EXPECT_EQ(with.antenna.x_m, -1.2);
    EXPECT_EQ(with.antenna.y_m, 0.4);
    EXPECT_EQ(with.length_m, plain.length_m);
}

TEST(ShipAntenna, RefusedOutsideTheHullOrIncomplete)
{
    const auto refused_ship = [](const std::string& extra) {
        try {
            harbour::config::parse_ship(shipped_ship() + extra, "s.toml");
        } catch (const config_error& e) {
            return e;
        }
        ADD_FAILURE() << "accepted " << extra;
        return config_error("", 0, "", "");
    };
    EXPECT_EQ(refused_ship("[antenna]\nx_m = 120\ny_m = 0\n").key(), "antenna.x_m");
    EXPECT_EQ(refused_ship("[antenna]\nx_m = 0\ny_m = 30\n").key(), "antenna.y_m");
    EXPECT_EQ(refused_ship("[antenna]\nx_m = 0\n").key(), "antenna.y_m");
    EXPECT_EQ(refused_ship("[antenna]\nx_m = 0\ny_m = 0\nz_m = 2\n").key(), "antenna.z_m");
}

} // namespace
