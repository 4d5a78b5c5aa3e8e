#include "harbour/nmea/writer.hpp"

#include "harbour/common/error.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace harbour::nmea {
namespace {

constexpr double km_per_nautical_mile = 1.852;

void check_talker(std::string_view talker)
{
    const auto ok = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); };
    if (talker.size() != 2 || !ok(talker[0]) || !ok(talker[1])) {
        throw common::input_error(
            "NMEA talker id '" + std::string(talker) + "' is not two uppercase letters or digits");
    }
}

double finite(double v, const char* what)
{
    if (!std::isfinite(v)) {
        throw common::domain_error(std::string("NMEA writer: ") + what + " is not finite");
    }
    return v;
}

double in_range(double v, double lo, double hi, const char* what)
{
    finite(v, what);
    if (v < lo || v > hi) {
        throw common::domain_error(std::string("NMEA writer: ") + what + " = " + std::to_string(v)
            + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v;
}

// printf into a std::string; every format here is bounded well below the buffer.
template <typename... Args> std::string fmt(const char* f, Args... args)
{
    char buf[64];
    const int n = std::snprintf(buf, sizeof buf, f, args...);
    return std::string(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
}

// ddmm.mmmmmmm,H (latitude, 2 degree digits) or dddmm.mmmmmmm,H (longitude, 3). Rounded once to
// an integer count of 1e-7 minutes, so that 59.99999996' becomes the next degree, never 60'.
std::string angle(double deg, int degree_digits, char pos, char neg)
{
    constexpr std::int64_t units_per_minute = 10'000'000;
    constexpr std::int64_t units_per_degree = 60 * units_per_minute;
    const auto units = static_cast<std::int64_t>(std::llround(std::fabs(deg) * 60.0 * 1e7));
    const std::int64_t whole_deg = units / units_per_degree;
    const std::int64_t rest = units % units_per_degree;
    const std::int64_t whole_min = rest / units_per_minute;
    const std::int64_t frac = rest % units_per_minute;
    return fmt("%0*lld%02lld.%07lld,%c", degree_digits, static_cast<long long>(whole_deg),
        static_cast<long long>(whole_min), static_cast<long long>(frac), deg < 0.0 ? neg : pos);
}

std::string latitude(double lat_deg)
{
    return angle(in_range(lat_deg, -90.0, 90.0, "latitude (deg)"), 2, 'N', 'S');
}

std::string longitude(double lon_deg)
{
    return angle(in_range(lon_deg, -180.0, 180.0, "longitude (deg)"), 3, 'E', 'W');
}

// Rounded to the centisecond first, so that the time and the date roll over together.
struct utc_fields {
    std::string hhmmss; // hhmmss.ss
    std::string ddmmyy;
};

utc_fields utc(out::utc_time t)
{
    using centiseconds = std::chrono::duration<std::int64_t, std::centi>;
    const auto cs = std::chrono::round<centiseconds>(t);
    const auto day = std::chrono::floor<std::chrono::days>(cs);
    const std::chrono::year_month_day ymd{day};
    const std::int64_t in_day = (cs - day).count(); // centiseconds since midnight
    const auto hh = in_day / 360'000;
    const auto mm = in_day / 6'000 % 60;
    const auto ss = in_day / 100 % 60;
    const auto cc = in_day % 100;
    const int year = static_cast<int>(ymd.year());
    return {fmt("%02lld%02lld%02lld.%02lld", static_cast<long long>(hh), static_cast<long long>(mm),
                static_cast<long long>(ss), static_cast<long long>(cc)),
        fmt("%02u%02u%02d", static_cast<unsigned>(ymd.day()), static_cast<unsigned>(ymd.month()),
            ((year % 100) + 100) % 100)};
}

// A true course or heading in [0, 360) with 3 decimals; 359.9996 is written 0.000.
std::string course(double deg, const char* what)
{
    finite(deg, what);
    double c = std::fmod(deg, 360.0);
    if (c < 0.0) {
        c += 360.0;
    }
    if (std::round(c * 1000.0) >= 360'000.0) {
        c = 0.0;
    }
    return fmt("%.3f", c);
}

std::string speed_kn(double kn)
{
    return fmt("%.3f", in_range(kn, 0.0, 1e5, "speed over ground (kn)"));
}

char mode(char m)
{
    if (m != 'A' && m != 'D' && m != 'E' && m != 'M' && m != 'S' && m != 'N' && m != 'F' && m != 'R'
        && m != 'P') {
        throw common::domain_error(std::string("NMEA writer: unknown mode indicator '") + m + "'");
    }
    return m;
}

std::string head(std::string_view talker, const char* type)
{
    check_talker(talker);
    return std::string(talker) + type;
}

} // namespace

std::string checksum(std::string_view body)
{
    unsigned x = 0;
    for (const char c : body) {
        x ^= static_cast<unsigned char>(c);
    }
    static constexpr char hex[] = "0123456789ABCDEF";
    return {hex[(x >> 4) & 0xF], hex[x & 0xF]};
}

std::string frame(std::string_view body)
{
    for (const char c : body) {
        const auto b = static_cast<unsigned char>(c);
        if (b < 0x20 || b > 0x7E || c == '$' || c == '*' || c == '!') {
            throw common::input_error("NMEA sentence body holds a byte that would break it");
        }
    }
    std::string s;
    s.reserve(body.size() + 6);
    s += '$';
    s += body;
    s += '*';
    s += checksum(body);
    s += "\r\n";
    return s;
}

namespace out {

std::string format_rmc(std::string_view talker, const rmc& s)
{
    const auto t = utc(s.utc);
    std::string b = head(talker, "RMC");
    b += ',' + t.hhmmss;
    b += s.valid ? ",A," : ",V,";
    b += latitude(s.lat_deg) + ',' + longitude(s.lon_deg);
    b += ',' + speed_kn(s.sog_kn);
    b += ',' + (s.cog_deg ? course(*s.cog_deg, "course over ground (deg)") : std::string());
    b += ',' + t.ddmmyy;
    b += ",,,"; // magnetic variation and its direction: unknown
    b += mode(s.mode);
    return frame(b);
}

std::string format_gga(std::string_view talker, const gga& s)
{
    if (s.quality < 0 || s.quality > 9) {
        throw common::domain_error(
            "NMEA writer: GGA quality " + std::to_string(s.quality) + " outside 0…9");
    }
    if (s.satellites < 0 || s.satellites > 99) {
        throw common::domain_error(
            "NMEA writer: GGA satellites " + std::to_string(s.satellites) + " outside 0…99");
    }
    std::string b = head(talker, "GGA");
    b += ',' + utc(s.utc).hhmmss;
    b += ',' + latitude(s.lat_deg) + ',' + longitude(s.lon_deg);
    b += fmt(",%d,%02d", s.quality, s.satellites);
    b += fmt(",%.1f", in_range(s.hdop, 0.0, 99.9, "HDOP"));
    b += fmt(",%.3f,M", in_range(s.altitude_m, -1e4, 1e5, "altitude (m)"));
    b += s.geoid_separation_m
        ? fmt(",%.3f,M", in_range(*s.geoid_separation_m, -1e3, 1e3, "geoid separation (m)"))
        : std::string(",,");
    b += ",,"; // age of differential corrections, station id: none
    return frame(b);
}

std::string format_vtg(std::string_view talker, const vtg& s)
{
    std::string b = head(talker, "VTG");
    b += ',' + (s.cog_deg ? course(*s.cog_deg, "course over ground (deg)") : std::string());
    b += ",T,,M,"; // magnetic course: unknown
    b += speed_kn(s.sog_kn);
    b += ",N,";
    b += fmt("%.3f", s.sog_kn * km_per_nautical_mile);
    b += ",K,";
    b += mode(s.mode);
    return frame(b);
}

std::string format_hdt(std::string_view talker, const hdt& s)
{
    std::string b = head(talker, "HDT");
    b += ',' + course(s.heading_deg, "heading (deg)") + ",T";
    return frame(b);
}

std::string format_rot(std::string_view talker, const rot& s)
{
    std::string b = head(talker, "ROT");
    b += fmt(",%.2f", in_range(s.rate_deg_min, -1e5, 1e5, "rate of turn (deg/min)"));
    b += s.valid ? ",A" : ",V";
    return frame(b);
}

} // namespace out

} // namespace harbour::nmea
