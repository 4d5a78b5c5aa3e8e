#pragma once
// SIGINT/SIGTERM → clean shutdown, the one signal mechanism of a harbour process. The handler only
// does async-signal-safe things: it stores the signal number in a lock-free atomic and writes one
// byte to each of two pipes. One pipe is never read, so its read end (wake_fd()) stays readable
// from the first signal on and can sit in any poll() set (launch::process_group::wait_any). The
// other wakes a watcher thread that runs the callbacks registered with notify() — ordinary code,
// free to take mutexes, which a signal handler is not.
//
// Thread-safety: requested() and signal_number() may be called from any thread at any time, also
// without an instance. notify(), forget() and request() may be called from any thread. The
// callbacks run on the watcher thread one at a time; forget() waits for a running one, so after
// it returns the callback is neither running nor will run. A callback must not call notify() or
// forget() itself (it would wait for itself).
//
// harbour::dds::shutdown_signals is this object with DDS guard conditions registered on top.

#include <functional>
#include <map>
#include <mutex>
#include <thread>

namespace harbour::common {

class shutdown_signals {
public:
    // Identifies a callback: typically the address of the object it serves.
    using key_type = const void*;

    // Installs the handlers for SIGINT and SIGTERM and starts the watcher thread. One instance
    // per process at a time; throws std::logic_error for a second one and std::system_error if a
    // pipe or the thread cannot be made. A fresh instance starts un-requested.
    shutdown_signals();
    // Restores the previous handlers, stops the watcher thread and closes the pipes.
    ~shutdown_signals();
    shutdown_signals(const shutdown_signals&) = delete;
    shutdown_signals& operator=(const shutdown_signals&) = delete;

    // Runs `fn` on the watcher thread each time signals (or request()) arrive, once for a burst;
    // replaces the callback already registered under `key`. If a signal has already arrived,
    // `fn` also runs once before notify() returns (on the calling thread), so a late
    // registration never misses it. Whatever `fn` uses must outlive this object or be forgotten
    // first. An exception from `fn` propagates from that first run; on the watcher thread it is
    // dropped.
    void notify(key_type key, std::function<void()> fn);
    // Unregisters the callback of `key` (no-op if none); waits for it if it is running.
    void forget(key_type key);

    // Behaves as if SIGTERM had arrived (tests, or a process asking its own loops to stop).
    void request();

    // Readable (POLLIN) once a shutdown signal has arrived, and from then on until this object
    // is destroyed: for poll()-based waits. Never read from it. Valid while this object lives.
    int wake_fd() const;

    // Whether a shutdown signal arrived (any thread, any time; also without an instance).
    static bool requested();
    // The signal number that arrived last (0: none).
    static int signal_number();

private:
    void watch();
    std::mutex mutex_; // the callbacks, and who runs them
    std::map<key_type, std::function<void()>> callbacks_;
    std::thread watcher_;
};

} // namespace harbour::common
