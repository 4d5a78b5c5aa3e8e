#pragma once
// What a navigation source measures, whatever it came from (an NMEA sentence, gpsd, the
// simulated receiver): the estimator's inputs. Each carries the time it was measured on the
// receiving host's wall clock (UTC), so that the state made from it can say how old it is.
//
// Frames: latitude/longitude on WGS-84; headings and courses true (from north towards east);
// yaw rate positive bow to starboard, as in the plant.

#include <chrono>
#include <optional>
#include <variant>

namespace harbour::nav {

using wall_clock = std::chrono::system_clock;
using wall_time = wall_clock::time_point;

// The WGS-84 point that is the harbour's local origin (x north, y east, on its tangent plane).
struct datum {
    double lat_deg = 0.0; // latitude (deg, north positive)
    double lon_deg = 0.0; // longitude (deg, east positive)
    double alt_m = 0.0; // height above the ellipsoid (m)
};

// A position fix of the antenna.
struct position_fix {
    wall_time at{};
    double lat_deg = 0.0; // WGS-84 latitude (deg)
    double lon_deg = 0.0; // WGS-84 longitude (deg)
    std::optional<double> alt_m; // height above mean sea level (m)
    // NMEA GGA fix quality (0 invalid, 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float, 6 estimated ...);
    // sentences without one give 1 for an autonomous fix, 2 for a differential one.
    int quality = 1;
    std::optional<double> hdop; // horizontal dilution of precision (-)
    std::optional<double> h_accuracy_m; // 1-sigma horizontal accuracy, when the source says (m)
};

// Speed and course over ground of the antenna.
struct ground_velocity {
    wall_time at{};
    double sog_mps = 0.0; // speed over ground (m/s, ≥ 0)
    std::optional<double> cog_rad; // course over ground, true (rad, [0, 2π)); absent if unknown
};

// The boat's true heading (a gyro, a GNSS compass, or a magnetic one corrected).
struct heading {
    wall_time at{};
    double psi_rad = 0.0; // true heading (rad, [0, 2π))
};

// The boat's rate of turn.
struct yaw_rate {
    wall_time at{};
    double r_rad_s = 0.0; // yaw rate (rad/s), positive bow to starboard
};

using measurement = std::variant<position_fix, ground_velocity, heading, yaw_rate>;

} // namespace harbour::nav
