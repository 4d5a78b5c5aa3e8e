#pragma once
// A byte source that delivers complete text lines, each with the wall time (UTC, the host's
// system clock) at which its last byte was received. Every source runs on a thread of its own,
// blocked in poll() on its descriptor and a wake-up eventfd: it never sleeps to wait for data,
// and stop() returns as soon as that thread sees the wake-up (well under a second), whatever it
// was doing (connecting, backing off, waiting for a replayed sentence's time, reading).
//
// Outages are reported once each: a source that loses its peer says "lost: REASON" once, retries
// silently (back-off 0.5 s doubling to 5 s), and says "reconnected after N s" when it is back.
//
// Threading: the callbacks run on the source's thread, one at a time; they must not call stop()
// (it would wait for itself). counters() may be read from any thread.

#include "harbour/nav/measurement.hpp"
#include "harbour/nav_io/source_url.hpp"

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

namespace harbour::nav_io {

enum class source_event {
    connected, // the first time the source is up (a TCP connection, an opened port, a socket)
    lost, // it went away or could not be opened; once per outage, retries are silent
    reconnected, // back after an outage; the message says after how long
    stale, // up but silent (gpsd: no fix for more than the watchdog's limit); once per stall
    fresh, // data again after `stale`
    end_of_source, // a replayed file ended: not an error, the source stops by itself
};

const char* to_string(source_event e);

struct source_status {
    source_event event = source_event::connected;
    std::string message; // one line for the log: "tcp://127.0.0.1:10110: lost: connection reset"
    nav::wall_time at{};
};

using line_callback = std::function<void(std::string_view line, nav::wall_time received)>;
using status_callback = std::function<void(const source_status&)>;
// The UTC time of day a sentence carries (s since midnight, [0, 86400)), or nullopt if it has
// none; the replay paces itself by it. The caller passes its NMEA reader's.
using time_of_day_fn = std::function<std::optional<double>(std::string_view line)>;

struct source_options {
    // Longest line kept, without CR LF (bytes); longer ones are dropped and counted. NMEA 0183
    // allows 80 characters before CR LF; proprietary and AIS sentences stay well under 200.
    std::size_t max_line_bytes = 256;
    std::chrono::milliseconds backoff_initial{500}; // first wait after a failure
    std::chrono::milliseconds backoff_max{5000}; // the doubling stops here
    std::chrono::milliseconds connect_timeout{3000}; // TCP connection attempt
    // File replay: bytes per read() (tests make it small to split lines across reads), and the
    // sentence clock (required when rate > 0).
    std::size_t read_chunk_bytes = 4096;
    time_of_day_fn seconds_of_day;
    // File replay: a gap between consecutive sentence times above this is not waited for (s).
    double max_replay_gap_s = 10.0;
};

struct source_counters {
    std::atomic<std::uint64_t> bytes{0};
    std::atomic<std::uint64_t> lines{0};
    std::atomic<std::uint64_t> overlong_dropped{0}; // lines over max_line_bytes
    std::atomic<std::uint64_t> outages{0}; // `lost` reports
    std::atomic<std::uint64_t> reconnects{0};
};

class source {
public:
    virtual ~source();
    source(const source&) = delete;
    source& operator=(const source&) = delete;

    // Starts the source's thread. Call once.
    void start();
    // Wakes the thread and joins it; idempotent. Called by the destructor too.
    void stop();
    // True once the thread has returned (stop(), or the end of a replayed file).
    bool finished() const { return finished_.load(); }

    const source_counters& counters() const { return counters_; }
    const std::string& name() const { return name_; }

protected:
    source(
        std::string name, line_callback on_line, status_callback on_status, source_options options);

    // The thread's body; returns when stop_requested() or the source has ended.
    virtual void run() = 0;

    bool stop_requested() const { return stopping_.load(); }
    int wake_fd() const { return wake_fd_; }

    // poll()s `fd` (if ≥ 0) for `events` together with the wake-up, at most `timeout` (negative:
    // no limit). Returns the fd's revents, 0 on time-out or wake-up (check stop_requested()).
    short wait(int fd, short events, std::chrono::milliseconds timeout) const;
    // Waits `d` unless woken; false if stop was requested.
    bool pause(std::chrono::milliseconds d) const;

    // Feeds received bytes through the splitter, stamping each completed line with `at`.
    void deliver(std::string_view bytes, nav::wall_time at);
    void deliver_end(nav::wall_time at); // the end of a datagram or a file ends the line
    void reset_partial();
    // For a source that cuts its own lines (the replay paces each one): one complete line, and
    // the count of over-long lines its splitter dropped so far.
    void emit_line(std::string_view line, nav::wall_time at);
    void set_overlong_dropped(std::uint64_t n) { counters_.overlong_dropped = n; }
    void count_bytes(std::size_t n) { counters_.bytes += n; }

    // Outage bookkeeping shared by the reconnecting sources.
    void report_up(); // connected, or reconnected after the outage's duration
    void report_down(const std::string& reason); // lost, the first time only per outage
    void report(source_event e, const std::string& message);
    std::chrono::milliseconds next_backoff(); // 0.5, 1, 2, 4, 5, 5 … s
    const source_options& options() const { return options_; }

private:
    struct splitter;
    std::string name_;
    line_callback on_line_;
    status_callback on_status_;
    source_options options_;
    source_counters counters_;
    std::unique_ptr<splitter> splitter_;
    int wake_fd_ = -1;
    std::atomic<bool> stopping_{false};
    std::atomic<bool> finished_{false};
    std::thread thread_;

    bool ever_up_ = false;
    bool down_ = false;
    std::chrono::steady_clock::time_point down_since_{};
    std::chrono::milliseconds backoff_{0};
};

// Makes the source a URL names (not started). Throws common::input_error when it cannot be:
// file replay at rate > 0 without options.seconds_of_day, for instance. Opening and connecting
// happen on the source's thread, so that a port or a peer not there yet is an outage, not an
// error.
std::unique_ptr<source> make_source(const source_url& url, line_callback on_line,
    status_callback on_status, source_options options = {});

} // namespace harbour::nav_io
