#pragma once
// SIGINT/SIGTERM → clean shutdown, for DDS run loops: common::shutdown_signals (the process's one
// handler, pipe and watcher thread) with guard conditions registered on top. The handler only
// stores the signal in a lock-free atomic and writes to a pipe; the watcher thread then triggers
// the guard conditions registered with notify(), so a run loop blocked in waitset::wait wakes at
// once. (Cyclone's pong.c triggers the waitset from the handler itself; that takes a mutex inside
// a signal handler, which we avoid.) Everything of common::shutdown_signals is available too:
// wake_fd() for poll(), notify(key, fn) for plain callbacks.

#include "harbour/common/signals.hpp"
#include "harbour/dds/waitset.hpp"

#include <mutex>
#include <vector>

namespace harbour::dds {

class shutdown_signals : public common::shutdown_signals {
public:
    // Installs the handlers for SIGINT and SIGTERM. One instance per process at a time (of this
    // class or of common::shutdown_signals); throws std::logic_error for a second one and
    // std::system_error if the pipe cannot be made.
    shutdown_signals();
    // Restores the previous handlers and stops the watcher thread.
    ~shutdown_signals();
    shutdown_signals(const shutdown_signals&) = delete;
    shutdown_signals& operator=(const shutdown_signals&) = delete;

    // Triggers `g` when a signal arrives (at once if one already has). The guard must outlive
    // this object or be forgotten first.
    void notify(const guard_condition& g);
    void forget(const guard_condition& g);
    using common::shutdown_signals::forget;
    using common::shutdown_signals::notify;

    // Inherited: request() behaves as if SIGTERM had arrived; the static requested() and
    // signal_number() work from any thread, also without an instance.

private:
    void trigger_all();
    std::mutex mutex_;
    std::vector<dds_entity_t> guards_;
};

} // namespace harbour::dds
