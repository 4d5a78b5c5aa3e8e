#include "harbour/nav_io/gpsd_client.hpp"

#include "sources_impl.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <gps.h>
#include <numbers>
#include <poll.h>

namespace harbour::nav_io {

namespace {

constexpr double deg = std::numbers::pi / 180.0;

bool starts_with(std::string_view text, std::string_view prefix)
{
    return text.substr(0, prefix.size()) == prefix;
}

// An angle in degrees as radians in [0, 2π).
double to_rad_0_2pi(double a_deg)
{
    double r = std::fmod(a_deg * deg, 2.0 * std::numbers::pi);
    if (r < 0.0) {
        r += 2.0 * std::numbers::pi;
    }
    return r >= 2.0 * std::numbers::pi ? 0.0 : r;
}

source_options source_options_of(const gpsd_options& o)
{
    source_options s;
    s.backoff_initial = o.backoff_initial;
    s.backoff_max = o.backoff_max;
    return s;
}

double seconds_since(std::chrono::steady_clock::time_point t)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

} // namespace

int gga_quality_of(int gpsd_mode, int gpsd_status)
{
    if (gpsd_mode < MODE_2D) {
        return 0;
    }
    switch (gpsd_status) {
    case STATUS_DGPS_FIX:
        return 2;
    case STATUS_RTK_FIX:
        return 4;
    case STATUS_RTK_FLT:
        return 5;
    case STATUS_DR:
    case STATUS_GNSSDR:
        return 6;
    case STATUS_SIM:
        return 8;
    default:
        return 1; // a fix, autonomous or of a kind GGA has no number for
    }
}

void append_measurements(const gpsd_tpv& tpv, std::vector<nav::measurement>& out)
{
    if (tpv.position) {
        out.emplace_back(*tpv.position);
    }
    if (tpv.velocity) {
        out.emplace_back(*tpv.velocity);
    }
}

// One connection: libgps's state (gps_data_t is large and holds the read buffer).
struct gpsd_client::session {
    gps_data_t data{};
    bool open = false;
    ~session()
    {
        if (open) {
            ::gps_close(&data);
        }
    }
};

gpsd_client::gpsd_client(tcp_url address, gpsd_callbacks callbacks, gpsd_options options)
    : source("gpsd " + address.host + ":" + std::to_string(address.port),
        std::move(callbacks.on_nmea), std::move(callbacks.on_status), source_options_of(options))
    , callbacks_(std::move(callbacks))
    , gpsd_options_(options)
    , address_(std::move(address))
{
}

gpsd_client::~gpsd_client()
{
    stop();
}

void gpsd_client::check_watchdog()
{
    const double silent = seconds_since(last_fix_);
    if (!stale_ && silent * 1000.0 > static_cast<double>(gpsd_options_.stale_after.count())) {
        stale_ = true;
        ++gpsd_counters_.stalls;
        char buf[64];
        std::snprintf(buf, sizeof buf, "gpsd: no fix for %.0f s", silent);
        report(source_event::stale, buf);
    }
}

void gpsd_client::handle(session& s, std::string_view message)
{
    const auto at = nav::wall_clock::now();
    while (!message.empty() && (message.back() == '\r' || message.back() == '\n')) {
        message.remove_suffix(1);
    }
    if (message.empty()) {
        return;
    }
    if (message.front() == '$' || message.front() == '!') {
        emit_line(message, at);
        return;
    }
    const gps_fix_t& f = s.data.fix;
    const auto set = s.data.set;
    if (starts_with(message, R"({"class":"TPV")")) {
        ++gpsd_counters_.tpv;
        gpsd_tpv tpv;
        tpv.received = at;
        tpv.mode = (set & MODE_SET) ? f.mode : 0;
        if ((set & TIME_SET) && f.time.tv_sec != 0) {
            tpv.fix_time_s
                = static_cast<double>(f.time.tv_sec) + static_cast<double>(f.time.tv_nsec) * 1e-9;
        }
        if (tpv.mode >= MODE_2D && (set & LATLON_SET) && std::isfinite(f.latitude)
            && std::isfinite(f.longitude)) {
            if (std::abs(f.latitude) <= 90.0 && std::abs(f.longitude) <= 180.0) {
                nav::position_fix p;
                p.at = at;
                p.lat_deg = f.latitude;
                p.lon_deg = f.longitude;
                if (tpv.mode >= MODE_3D && (set & ALTITUDE_SET) && std::isfinite(f.altMSL)) {
                    p.alt_m = f.altMSL;
                }
                p.quality = gga_quality_of(tpv.mode, (set & STATUS_SET) ? f.status : STATUS_FIX);
                // gpsd states no confidence for its error estimates; eph is its horizontal one,
                // else the two axes' combined.
                if ((set & HERR_SET) && std::isfinite(f.eph) && f.eph >= 0.0) {
                    p.h_accuracy_m = f.eph;
                } else if ((set & HERR_SET) && std::isfinite(f.epx) && std::isfinite(f.epy)) {
                    p.h_accuracy_m = std::hypot(f.epx, f.epy);
                }
                tpv.position = p;
            } else {
                ++gpsd_counters_.rejected;
            }
        }
        if ((set & SPEED_SET) && std::isfinite(f.speed)) {
            if (f.speed >= 0.0 && f.speed < 1000.0) {
                nav::ground_velocity v;
                v.at = at;
                v.sog_mps = f.speed;
                if ((set & TRACK_SET) && std::isfinite(f.track)) {
                    v.cog_rad = to_rad_0_2pi(f.track);
                }
                tpv.velocity = v;
            } else {
                ++gpsd_counters_.rejected;
            }
        }
        if (tpv.position) {
            ++gpsd_counters_.fixes;
            if (stale_) {
                stale_ = false;
                char buf[64];
                std::snprintf(
                    buf, sizeof buf, "gpsd: fix again after %.1f s", seconds_since(last_fix_));
                report(source_event::fresh, buf);
            }
            last_fix_ = std::chrono::steady_clock::now();
        }
        if (callbacks_.on_tpv) {
            callbacks_.on_tpv(tpv);
        }
        return;
    }
    if (starts_with(message, R"({"class":"ATT")")) {
        const double h = s.data.attitude.heading;
        if ((set & ATTITUDE_SET) && std::isfinite(h)) {
            ++gpsd_counters_.headings;
            if (callbacks_.on_heading) {
                callbacks_.on_heading(nav::heading{at, to_rad_0_2pi(h)});
            }
        }
    }
}

bool gpsd_client::drain(session& s)
{
    // gps_read hands over one line per call from its buffer, reading the socket (non-blocking
    // here) only when no complete line is buffered: 0 means "nothing complete yet".
    char message[8192];
    for (;;) {
        s.data.set = 0;
        message[0] = '\0';
        const int n = ::gps_read(&s.data, message, sizeof message);
        if (n > 0) {
            handle(s, std::string_view(message));
            if (stop_requested()) {
                return true;
            }
            continue;
        }
        return n == 0;
    }
}

void gpsd_client::run()
{
    const std::string port = std::to_string(address_.port);
    while (!stop_requested()) {
        session s;
        errno = 0;
        if (::gps_open(address_.host.c_str(), port.c_str(), &s.data) != 0) {
            const int err = errno;
            report_down(std::string("cannot connect: ") + ::gps_errstr(err));
            pause(next_backoff());
            continue;
        }
        s.open = true;
        if (::gps_stream(&s.data, WATCH_ENABLE | WATCH_JSON | WATCH_NMEA, nullptr) != 0) {
            report_down("cannot start watching");
            pause(next_backoff());
            continue;
        }
        const int fd = s.data.gps_fd;
        ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
        report_up();
        last_fix_ = std::chrono::steady_clock::now();
        stale_ = false;
        bool up = true;
        while (up && !stop_requested()) {
            std::chrono::milliseconds timeout(-1);
            if (!stale_) {
                const auto due = last_fix_ + gpsd_options_.stale_after;
                timeout = std::chrono::ceil<std::chrono::milliseconds>(
                              due - std::chrono::steady_clock::now())
                    + std::chrono::milliseconds(1);
                if (timeout.count() < 0) {
                    timeout = std::chrono::milliseconds(0);
                }
            }
            const short ev = wait(fd, POLLIN, timeout);
            if (ev != 0) {
                up = drain(s);
            }
            check_watchdog();
        }
        if (!up && !stop_requested()) {
            report_down("gpsd closed the connection");
            pause(next_backoff());
        }
    }
}

} // namespace harbour::nav_io
