#include "harbour/nav/sentence_mapper.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

namespace harbour::nav {

namespace {

constexpr double rad_per_deg = std::numbers::pi / 180.0;

double wrap_deg_to_rad(double deg)
{
    double d = std::fmod(deg, 360.0);
    if (d < 0.0) {
        d += 360.0;
    }
    const double r = d * rad_per_deg;
    return r >= 2.0 * std::numbers::pi ? 0.0 : r;
}

// A GGA-style quality for an FAA mode letter; 0 for 'N' (not valid) and anything unknown that
// says "no fix".
int quality_of_mode(char mode)
{
    switch (mode) {
    case 'A':
        return 1; // autonomous
    case 'D':
        return 2; // differential
    case 'P':
        return 3; // precise
    case 'R':
        return 4; // RTK fixed
    case 'F':
        return 5; // RTK float
    case 'E':
        return 6; // estimated (dead reckoning)
    case 'M':
        return 7; // manual input
    case 'S':
        return 8; // simulator
    default:
        return 0; // 'N', 'V' or unknown: not a fix
    }
}

// The better of two GGA qualities for a GNS mode string: RTK over precise over differential
// over autonomous over estimated, manual and simulated.
int rank(int quality)
{
    constexpr int order[] = {0, 4, 5, 6, 8, 7, 3, 2, 1}; // rank by quality 0..8
    return quality >= 0 && quality <= 8 ? order[quality] : 0;
}

bool finite_lat_lon(const std::optional<double>& lat, const std::optional<double>& lon)
{
    return lat && lon && std::isfinite(*lat) && std::isfinite(*lon);
}

} // namespace

sentence_mapper::sentence_mapper(time_source time)
    : time_(time)
{
}

std::vector<measurement> sentence_mapper::map(const nmea::sentence& s, wall_time received)
{
    std::vector<measurement> out;
    map(s, received, out);
    return out;
}

std::optional<wall_time> sentence_mapper::stamp(const nmea::sentence& s, wall_time received)
{
    if (const auto d = nmea::date_of(s)) {
        date_ = d; // also in receive mode, so that switching modes is harmless
    }
    if (time_ == time_source::receive) {
        return received;
    }
    const auto tod = nmea::time_of_day(s);
    if (!tod) {
        if (!last_utc_) {
            return std::nullopt;
        }
        const auto elapsed = received - last_utc_received_;
        return *last_utc_
            + (elapsed > wall_clock::duration::zero() ? elapsed : wall_clock::duration::zero());
    }
    if (!date_) {
        return std::nullopt;
    }
    using namespace std::chrono;
    const sys_days day{year{date_->year} / month{static_cast<unsigned>(date_->month)}
        / std::chrono::day{static_cast<unsigned>(date_->day)}};
    wall_time t = time_point_cast<wall_clock::duration>(day)
        + duration_cast<wall_clock::duration>(duration<double>(tod->seconds_of_day()));
    // Past midnight before the next date arrives: a time of day half a day or more below the
    // last one, from a sentence without a date of its own, is the next day's.
    if (last_utc_ && !nmea::date_of(s) && t < *last_utc_ - hours{12}
        && t >= *last_utc_ - hours{24}) {
        t += days{1};
        const year_month_day next{day + days{1}};
        date_ = nmea::utc_date{static_cast<int>(next.year()),
            static_cast<int>(unsigned(next.month())), static_cast<int>(unsigned(next.day()))};
    }
    last_utc_ = t;
    last_utc_received_ = received;
    return t;
}

void sentence_mapper::map(
    const nmea::sentence& s, wall_time received, std::vector<measurement>& out)
{
    const std::size_t before = out.size();
    const auto at = stamp(s, received);
    // Every measurement needs a time; count what would have been one.
    const auto need_time = [&]() {
        if (!at) {
            ++counters_.no_time;
            return false;
        }
        return true;
    };
    const auto fix = [&](double lat, double lon, int quality, std::optional<double> hdop,
                         std::optional<double> alt) {
        if (!need_time()) {
            return;
        }
        position_fix f;
        f.at = *at;
        f.lat_deg = lat;
        f.lon_deg = lon;
        f.quality = quality;
        f.hdop = hdop;
        f.alt_m = alt;
        out.emplace_back(f);
    };
    const auto velocity = [&](double sog_mps, std::optional<double> cog_deg) {
        if (!need_time()) {
            return;
        }
        ground_velocity g;
        g.at = *at;
        g.sog_mps = sog_mps;
        if (cog_deg && std::isfinite(*cog_deg)) {
            g.cog_rad = wrap_deg_to_rad(*cog_deg);
        }
        out.emplace_back(g);
    };
    const auto true_heading = [&](double deg) {
        if (!need_time()) {
            return;
        }
        out.emplace_back(heading{*at, wrap_deg_to_rad(deg)});
    };

    std::visit(
        [&](const auto& d) {
            using T = std::decay_t<decltype(d)>;
            if constexpr (std::is_same_v<T, nmea::rmc>) {
                const bool valid = d.status == 'A' && (!d.mode || quality_of_mode(*d.mode) > 0);
                if (valid && d.magnetic_variation_deg) {
                    variation_deg_ = d.magnetic_variation_deg;
                }
                if (valid && finite_lat_lon(d.lat_deg, d.lon_deg)) {
                    fix(*d.lat_deg, *d.lon_deg, d.mode ? quality_of_mode(*d.mode) : 1, std::nullopt,
                        std::nullopt);
                } else {
                    ++counters_.no_fix;
                }
                if (valid && d.sog_kn) {
                    velocity(*d.sog_kn * mps_per_knot, d.cog_true_deg);
                } else {
                    ++counters_.no_velocity;
                }
            } else if constexpr (std::is_same_v<T, nmea::gga>) {
                if (d.quality && *d.quality > 0 && finite_lat_lon(d.lat_deg, d.lon_deg)) {
                    fix(*d.lat_deg, *d.lon_deg, *d.quality, d.hdop, d.altitude_m);
                } else {
                    ++counters_.no_fix;
                }
            } else if constexpr (std::is_same_v<T, nmea::gns>) {
                int best = 0;
                if (d.mode) {
                    for (const char c : *d.mode) {
                        const int q = quality_of_mode(c);
                        if (rank(q) > rank(best)) {
                            best = q;
                        }
                    }
                }
                if (best > 0 && finite_lat_lon(d.lat_deg, d.lon_deg)) {
                    fix(*d.lat_deg, *d.lon_deg, best, d.hdop, d.altitude_m);
                } else {
                    ++counters_.no_fix;
                }
            } else if constexpr (std::is_same_v<T, nmea::gll>) {
                const bool valid = d.status == 'A' && (!d.mode || quality_of_mode(*d.mode) > 0);
                if (valid && finite_lat_lon(d.lat_deg, d.lon_deg)) {
                    fix(*d.lat_deg, *d.lon_deg, d.mode ? quality_of_mode(*d.mode) : 1, std::nullopt,
                        std::nullopt);
                } else {
                    ++counters_.no_fix;
                }
            } else if constexpr (std::is_same_v<T, nmea::vtg>) {
                const bool valid = !d.mode || quality_of_mode(*d.mode) > 0;
                if (valid && d.sog_kn) {
                    velocity(*d.sog_kn * mps_per_knot, d.cog_true_deg);
                } else if (valid && d.sog_kmh) {
                    velocity(*d.sog_kmh / 3.6, d.cog_true_deg);
                } else {
                    ++counters_.no_velocity;
                }
            } else if constexpr (std::is_same_v<T, nmea::hdt>) {
                if (d.heading_true_deg) {
                    true_heading(*d.heading_true_deg);
                } else {
                    ++counters_.invalid_heading;
                }
            } else if constexpr (std::is_same_v<T, nmea::ths>) {
                if (d.heading_true_deg && (d.mode == 'A' || d.mode == 'E')) {
                    true_heading(*d.heading_true_deg);
                } else {
                    ++counters_.invalid_heading;
                }
            } else if constexpr (std::is_same_v<T, nmea::pashr>) {
                if (d.heading_deg && d.heading_true) {
                    true_heading(*d.heading_deg);
                } else {
                    ++counters_.invalid_heading;
                }
            } else if constexpr (std::is_same_v<T, nmea::hdg>) {
                // magnetic = sensor + deviation; true = magnetic + variation (east positive).
                if (d.variation_deg) {
                    variation_deg_ = d.variation_deg;
                }
                if (!d.heading_sensor_deg) {
                    ++counters_.invalid_heading;
                } else if (!variation_deg_) {
                    ++counters_.no_variation;
                } else {
                    true_heading(
                        *d.heading_sensor_deg + d.deviation_deg.value_or(0.0) + *variation_deg_);
                }
            } else if constexpr (std::is_same_v<T, nmea::hdm>) {
                if (!d.heading_magnetic_deg) {
                    ++counters_.invalid_heading;
                } else if (!variation_deg_) {
                    ++counters_.no_variation;
                } else {
                    true_heading(*d.heading_magnetic_deg + *variation_deg_);
                }
            } else if constexpr (std::is_same_v<T, nmea::rot>) {
                if (d.rate_deg_min && d.status == 'A') {
                    if (need_time()) {
                        // deg/min → rad/s; NMEA's negative (bow to port) is the plant's too.
                        out.emplace_back(yaw_rate{*at, *d.rate_deg_min * rad_per_deg / 60.0});
                    }
                } else {
                    ++counters_.invalid_rate;
                }
            }
            // ZDA: its date and time were taken by stamp(); nothing is measured.
        },
        s.data);
    counters_.measurements += out.size() - before;
}

} // namespace harbour::nav
