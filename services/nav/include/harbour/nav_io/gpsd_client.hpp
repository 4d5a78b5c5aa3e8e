#pragma once
// A gpsd client (libgps, gpsd 3.22's API 11): it watches gpsd with JSON and NMEA on, and yields
//   - each TPV as a position fix (when gpsd has a 2D/3D one) and a ground velocity (when it has
//     speed), with gpsd's time of the fix for checking against a log;
//   - each ATT with a heading as a heading;
//   - the NMEA sentences gpsd passes through, as lines, so the caller's own NMEA reader can take
//     what gpsd does not decode (gpsd 3.22 drops HEHDT and ignores ROT, HDG, THS, PASHR);
// everything stamped with the wall time it was received.
//
// It reconnects when gpsd goes away (outage reported once), and has a watchdog: gpsd does not
// notice when its own network source falls silent, so "no fix for N s" is reported (once per
// stall) when no TPV with a fix came for longer than `stale_after`.
//
// Threading as source.hpp: one thread, callbacks on it, stop() wakes and joins it. gps_open's
// connect is blocking (libgps has no other), so a stop() during a connection attempt to an
// unreachable host waits for that attempt (immediate for a refused local port).

#include "harbour/nav/measurement.hpp"
#include "harbour/nav_io/source.hpp"
#include "harbour/nav_io/source_url.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::nav_io {

// One TPV report.
struct gpsd_tpv {
    nav::wall_time received{};
    int mode = 0; // gpsd's fix mode: 0 not seen, 1 no fix, 2 2D, 3 3D
    std::optional<double> fix_time_s; // gpsd's time of the fix (s since 1970-01-01 UTC)
    std::optional<nav::position_fix> position; // mode ≥ 2 with a finite latitude and longitude
    std::optional<nav::ground_velocity> velocity; // a finite speed; course if gpsd has one
};

struct gpsd_callbacks {
    std::function<void(const gpsd_tpv&)> on_tpv;
    std::function<void(const nav::heading&)> on_heading;
    line_callback on_nmea; // raw sentences passed through by gpsd (WATCH_NMEA)
    status_callback on_status;
};

struct gpsd_options {
    std::chrono::milliseconds backoff_initial{500};
    std::chrono::milliseconds backoff_max{5000};
    std::chrono::milliseconds stale_after{2000}; // no TPV with a fix for longer: `stale`
};

struct gpsd_counters {
    std::atomic<std::uint64_t> tpv{0};
    std::atomic<std::uint64_t> fixes{0}; // TPVs with a position
    std::atomic<std::uint64_t> headings{0};
    std::atomic<std::uint64_t> stalls{0}; // `stale` reports
    std::atomic<std::uint64_t> rejected{0}; // reports with out-of-range values, dropped
};

// gpsd's fix status (STATUS_*) and mode (MODE_*) as a GGA fix quality: 1 GPS, 2 DGPS, 4 RTK
// fixed, 5 RTK float, 6 dead reckoning, 8 simulated; 0 without a 2D/3D fix.
int gga_quality_of(int gpsd_mode, int gpsd_status);

// A source whose lines are the NMEA sentences gpsd passes through (source::counters().lines
// counts them, .outages the times gpsd went away); TPV and ATT go to their own callbacks.
class gpsd_client final : public source {
public:
    gpsd_client(tcp_url address, gpsd_callbacks callbacks, gpsd_options options = {});
    ~gpsd_client() override;

    const gpsd_counters& gpsd_counts() const { return gpsd_counters_; }

private:
    struct session;
    void run() override;
    // Reads what gpsd sent until libgps has no complete line left; false if gpsd went away.
    bool drain(session& s);
    void handle(session& s, std::string_view message);
    void check_watchdog();

    gpsd_callbacks callbacks_;
    gpsd_options gpsd_options_;
    tcp_url address_;
    gpsd_counters gpsd_counters_;
    std::chrono::steady_clock::time_point last_fix_{};
    bool stale_ = false;
};

// The measurements a TPV carries, for a caller that only wants those.
void append_measurements(const gpsd_tpv& tpv, std::vector<nav::measurement>& out);

} // namespace harbour::nav_io
