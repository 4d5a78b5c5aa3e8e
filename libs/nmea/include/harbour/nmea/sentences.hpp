#pragma once
// The NMEA 0183 sentences harbour decodes, as plain values (docs/navigation.md, "NMEA
// sentences"). Every field a talker may leave empty is a std::optional: an empty field is "no
// value", never zero. Numbers are kept as sent: latitude and longitude are degrees + minutes/60
// of the ddmm.mmmm text in double, with the sign of the hemisphere; nothing is rounded.
//
// Conventions: angles in degrees as NMEA sends them (headings and courses from north towards
// east, [0, 360]); magnetic variation and deviation signed, east positive (true = magnetic +
// variation, magnetic = compass + deviation); speeds in the unit of the field (knots, km/h);
// times UTC.

#include <optional>
#include <string>
#include <variant>

namespace harbour::nmea {

// UTC time of day from an hhmmss[.sss] field.
struct utc_time {
    int hour = 0; // [0, 23]
    int minute = 0; // [0, 59]
    double second = 0.0; // [0, 61) — 60.x is a leap second; the fraction as sent
    // Seconds since midnight (s).
    double seconds_of_day() const { return hour * 3600.0 + minute * 60.0 + second; }
};

// A calendar date (UTC). RMC's two-digit year yy is 20yy for yy < 80, else 19yy.
struct utc_date {
    int year = 0; // e.g. 2018
    int month = 0; // [1, 12]
    int day = 0; // [1, days in that month]
};

// FAA mode indicator (NMEA 2.3+; RMC, GLL, VTG and THS's own set):
// 'A' autonomous, 'D' differential, 'E' estimated (dead reckoning), 'F' RTK float,
// 'M' manual input, 'N' not valid, 'P' precise, 'R' RTK fixed, 'S' simulator;
// THS adds 'V' not valid.
using mode_indicator = char;

// RMC: recommended minimum GNSS data.
struct rmc {
    std::optional<utc_time> time;
    std::optional<char> status; // 'A' valid, 'V' warning (navigation receiver warning)
    std::optional<double> lat_deg; // WGS-84 latitude (deg, north positive)
    std::optional<double> lon_deg; // WGS-84 longitude (deg, east positive)
    std::optional<double> sog_kn; // speed over ground (kn, ≥ 0)
    std::optional<double> cog_true_deg; // course over ground, true (deg, [0, 360])
    std::optional<utc_date> date;
    std::optional<double> magnetic_variation_deg; // (deg, east positive, [-180, 180])
    std::optional<mode_indicator> mode;
    std::optional<char> nav_status; // NMEA 4.1: 'S' safe, 'C' caution, 'U' unsafe, 'V' invalid
};

// GGA: fix data.
struct gga {
    std::optional<utc_time> time;
    std::optional<double> lat_deg; // (deg, north positive)
    std::optional<double> lon_deg; // (deg, east positive)
    // 0 invalid, 1 GPS, 2 DGPS, 3 PPS, 4 RTK fixed, 5 RTK float, 6 estimated, 7 manual,
    // 8 simulator.
    std::optional<int> quality;
    std::optional<int> satellites; // satellites in use [0, 99]
    std::optional<double> hdop; // horizontal dilution of precision (-, ≥ 0)
    std::optional<double> altitude_m; // antenna height above mean sea level (m)
    std::optional<double> geoid_separation_m; // geoid above the WGS-84 ellipsoid (m)
    std::optional<double> dgps_age_s; // age of the differential corrections (s, ≥ 0)
    std::optional<std::string> dgps_station; // differential reference station id (as sent)
};

// GNS: fix data, one mode character per constellation (GPS, GLONASS, Galileo, BeiDou, ...).
struct gns {
    std::optional<utc_time> time;
    std::optional<double> lat_deg; // (deg, north positive)
    std::optional<double> lon_deg; // (deg, east positive)
    std::optional<std::string> mode; // e.g. "AN": each a mode_indicator
    std::optional<int> satellites; // [0, 99]
    std::optional<double> hdop; // (-, ≥ 0)
    std::optional<double> altitude_m; // above mean sea level (m)
    std::optional<double> geoid_separation_m; // (m)
    std::optional<double> dgps_age_s; // (s, ≥ 0)
    std::optional<std::string> dgps_station;
    std::optional<char> nav_status; // NMEA 4.1: 'S', 'C', 'U', 'V'
};

// GLL: geographic position.
struct gll {
    std::optional<double> lat_deg; // (deg, north positive)
    std::optional<double> lon_deg; // (deg, east positive)
    std::optional<utc_time> time;
    std::optional<char> status; // 'A' valid, 'V' invalid
    std::optional<mode_indicator> mode;
};

// VTG: course and speed over ground.
struct vtg {
    std::optional<double> cog_true_deg; // (deg, [0, 360])
    std::optional<double> cog_magnetic_deg; // (deg, [0, 360])
    std::optional<double> sog_kn; // (kn, ≥ 0)
    std::optional<double> sog_kmh; // (km/h, ≥ 0)
    std::optional<mode_indicator> mode;
};

// ZDA: time and date. Some talkers send the time with the date fields empty.
struct zda {
    std::optional<utc_time> time;
    std::optional<utc_date> date; // present only when day, month and year all are
    std::optional<int> zone_hours; // local zone hours [-13, 13]
    std::optional<int> zone_minutes; // local zone minutes [0, 59]
};

// HDT: true heading.
struct hdt {
    std::optional<double> heading_true_deg; // (deg, [0, 360])
};

// HDG: the magnetic sensor's heading with its deviation and the local variation.
struct hdg {
    std::optional<double> heading_sensor_deg; // compass reading (deg, [0, 360])
    std::optional<double> deviation_deg; // (deg, east positive, [-180, 180])
    std::optional<double> variation_deg; // (deg, east positive, [-180, 180])
};

// HDM: magnetic heading.
struct hdm {
    std::optional<double> heading_magnetic_deg; // (deg, [0, 360])
};

// THS: true heading and its status.
struct ths {
    std::optional<double> heading_true_deg; // (deg, [0, 360])
    // 'A' autonomous, 'E' estimated, 'M' manual, 'S' simulator, 'V' not valid.
    std::optional<mode_indicator> mode;
};

// ROT: rate of turn.
struct rot {
    std::optional<double> rate_deg_min; // (deg/min), negative = bow turns to port
    std::optional<char> status; // 'A' valid, 'V' invalid
};

// $PASHR: attitude of a GNSS/INS (proprietary, the common OxTS/Applanix form).
struct pashr {
    std::optional<utc_time> time;
    std::optional<double> heading_deg; // (deg, [0, 360])
    bool heading_true = false; // the 'T' flag: the heading is true
    std::optional<double> roll_deg; // (deg, [-180, 180]), positive starboard down
    std::optional<double> pitch_deg; // (deg, [-90, 90]), positive bow up
    std::optional<double> heave_m; // (m), positive up
    std::optional<double> roll_accuracy_deg; // 1-sigma (deg, ≥ 0)
    std::optional<double> pitch_accuracy_deg; // 1-sigma (deg, ≥ 0)
    std::optional<double> heading_accuracy_deg; // 1-sigma (deg, ≥ 0)
    // GNSS quality: 0 no position, 1 non-RTK fix, 2 RTK fixed (as GGA's 0..8 otherwise).
    std::optional<int> gps_quality;
    std::optional<int> ins_status; // 0 no aiding, 1 GNSS aiding, 2 GNSS + dual antenna
};

using sentence_data = std::variant<rmc, gga, gns, gll, vtg, zda, hdt, hdg, hdm, ths, rot, pashr>;

// One accepted sentence. `talker` is the two-character talker id ("GP", "GN", "II", "HE", ...)
// and `type` the three-letter formatter ("RMC"); for a proprietary sentence talker is empty and
// `type` is the whole address ("PASHR").
struct sentence {
    std::string talker;
    std::string type;
    sentence_data data;
    // The address as sent: talker + type ("GPRMC", "PASHR").
    std::string address() const { return talker + type; }
};

// The sentence's UTC time of day, if it carries one (RMC, GGA, GNS, GLL, ZDA, PASHR).
std::optional<utc_time> time_of_day(const sentence& s);

// The sentence's UTC date, if it carries one (RMC, ZDA with its date fields).
std::optional<utc_date> date_of(const sentence& s);

} // namespace harbour::nmea
