#pragma once
// Writing NMEA 0183 sentences: what a GNSS receiver, a GNSS compass or a gyro sends. Each
// format_* returns one complete sentence, "$" + talker + type + fields + "*HH\r\n", HH the
// checksum. Numbers carry enough decimals that quantisation is far below what a receiver
// resolves: latitude/longitude minutes with 7 decimals (1e-7 min ≤ 0.19 mm on the ground),
// courses and headings with 3 (0.001°), speeds in knots with 3 (0.0005 m/s), rate of turn with 2
// (0.01 °/min), UTC to the centisecond (hhmmss.ss). gpsd and harbour's own reader accept them.
//
// Frames: latitude/longitude WGS-84; courses and headings true, from north towards east.
// Every function throws common::domain_error on a non-finite or out-of-range number and
// common::input_error on a malformed talker id; it never writes a sentence it cannot stand by.

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace harbour::nmea {

// The checksum of a sentence body (the bytes between '$' and '*'): their XOR, as two
// uppercase hex digits.
std::string checksum(std::string_view body);

// "$" + body + "*" + checksum(body) + "\r\n". Throws common::input_error if the body holds a
// '$', '*', CR or LF, or a byte outside printable ASCII (it would not be one sentence).
std::string frame(std::string_view body);

// What the writer formats. Its own namespace: the reader's decoded sentences (sentences.hpp)
// use the same short names for what it reads, with every field optional.
namespace out {

using utc_clock = std::chrono::system_clock;
using utc_time = utc_clock::time_point;

// RMC: recommended minimum fix (time, status, position, SOG, COG, date, mode).
struct rmc {
    utc_time utc{};
    bool valid = true; // status A (valid) or V (warning)
    double lat_deg = 0.0; // WGS-84 latitude (deg, north positive, |·| ≤ 90)
    double lon_deg = 0.0; // WGS-84 longitude (deg, east positive, |·| ≤ 180)
    double sog_kn = 0.0; // speed over ground (kn, ≥ 0)
    std::optional<double> cog_deg; // course over ground, true (deg); empty field if absent
    char mode = 'A'; // NMEA 2.3 mode: A autonomous, D differential, E estimated, N invalid
};

// GGA: fix data (time, position, quality, satellites, HDOP, altitude).
struct gga {
    utc_time utc{};
    double lat_deg = 0.0; // WGS-84 latitude (deg)
    double lon_deg = 0.0; // WGS-84 longitude (deg)
    int quality = 1; // 0 invalid, 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float (0…9)
    int satellites = 12; // satellites in use (0…99)
    double hdop = 0.8; // horizontal dilution of precision (-, ≥ 0)
    // Antenna height above mean sea level (m), written to the millimetre; with the separation
    // present too a GGA would pass the standard's 82 characters, so leave that empty unless the
    // reader needs it.
    double altitude_m = 0.0;
    std::optional<double> geoid_separation_m; // geoid above the ellipsoid (m); empty if absent
};

// VTG: course and speed over ground.
struct vtg {
    std::optional<double> cog_deg; // course over ground, true (deg); empty if absent
    double sog_kn = 0.0; // speed over ground (kn, ≥ 0); km/h is derived
    char mode = 'A';
};

// HDT: true heading. gpsd 3.22 reads GPHDT, GNHDT, HCHDT, IIHDT but drops HEHDT.
struct hdt {
    double heading_deg = 0.0; // true heading (deg), written in [0, 360)
};

// ROT: rate of turn, positive bow to starboard.
struct rot {
    double rate_deg_min = 0.0; // (deg/min)
    bool valid = true; // status A or V
};

// talker: two uppercase letters or digits (GP, GN, HC, HE, II, ...).
std::string format_rmc(std::string_view talker, const rmc& s);
std::string format_gga(std::string_view talker, const gga& s);
std::string format_vtg(std::string_view talker, const vtg& s);
std::string format_hdt(std::string_view talker, const hdt& s);
std::string format_rot(std::string_view talker, const rot& s);

} // namespace out

} // namespace harbour::nmea
