#pragma once
// SIGINT/SIGTERM → clean shutdown. The handler only stores the signal in a lock-free atomic and
// writes one byte to a pipe (both async-signal-safe); a small watcher thread then triggers the
// guard conditions registered with notify(), so a run loop blocked in waitset::wait wakes at once.
// (Cyclone's pong.c triggers the waitset from the handler itself; that takes a mutex inside a
// signal handler, which we avoid.)

#include "harbour/dds/waitset.hpp"

#include <mutex>
#include <thread>
#include <vector>

namespace harbour::dds {

class shutdown_signals {
public:
    // Installs the handlers for SIGINT and SIGTERM. One instance per process at a time; throws
    // std::logic_error for a second one and std::system_error if the pipe cannot be made.
    shutdown_signals();
    // Restores the previous handlers and stops the watcher thread.
    ~shutdown_signals();
    shutdown_signals(const shutdown_signals&) = delete;
    shutdown_signals& operator=(const shutdown_signals&) = delete;

    // Triggers `g` when a signal arrives (at once if one already has). The guard must outlive
    // this object or be forgotten first.
    void notify(const guard_condition& g);
    void forget(const guard_condition& g);

    // Behaves as if SIGTERM had arrived (tests, or a node asking its own loop to stop).
    void request();

    // Whether a shutdown signal arrived (any thread, any time; also without an instance).
    static bool requested();
    // The signal number that arrived (0: none).
    static int signal_number();

private:
    void watch();
    std::mutex mutex_;
    std::vector<dds_entity_t> guards_;
    std::thread watcher_;
};

} // namespace harbour::dds
