#include "harbour/common/signals.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <fcntl.h>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace harbour::common {

namespace {

// What the handler touches: lock-free atomics only (async-signal-safe), and write(2).
std::atomic<int> g_signal{0};
std::atomic<int> g_watch_wr{-1}; // wakes the watcher thread
std::atomic<int> g_wake_wr{-1}; // makes wake_fd() readable; never drained
static_assert(std::atomic<int>::is_always_lock_free);

// The rest belongs to the one instance.
int g_watch_rd = -1;
int g_wake_rd = -1;
std::atomic<bool> g_installed{false};
std::atomic<bool> g_stopping{false};
struct sigaction g_old_int { };
struct sigaction g_old_term { };

extern "C" void on_shutdown_signal(int sig)
{
    const int saved_errno = errno;
    g_signal.store(sig, std::memory_order_relaxed);
    const char b = 's';
    // Non-blocking ends: a full pipe already holds a pending wake-up, nothing else to do.
    (void)!::write(g_wake_wr.load(std::memory_order_relaxed), &b, 1);
    (void)!::write(g_watch_wr.load(std::memory_order_relaxed), &b, 1);
    errno = saved_errno;
}

void close_pair(int (&fd)[2])
{
    for (int& f : fd) {
        if (f >= 0) {
            ::close(f);
            f = -1;
        }
    }
}

void make_pipe(int (&fd)[2])
{
    if (::pipe2(fd, O_CLOEXEC) != 0) {
        throw std::system_error(errno, std::generic_category(), "shutdown_signals: pipe2");
    }
    // The handler must never block on a full pipe.
    ::fcntl(fd[1], F_SETFL, ::fcntl(fd[1], F_GETFL) | O_NONBLOCK);
}

} // namespace

shutdown_signals::shutdown_signals()
{
    if (g_installed.exchange(true)) {
        throw std::logic_error("shutdown_signals: only one instance per process");
    }
    int watch_pipe[2] = {-1, -1};
    int wake_pipe[2] = {-1, -1};
    try {
        make_pipe(watch_pipe);
        make_pipe(wake_pipe);
        g_signal = 0; // a fresh instance starts un-requested (tests make several in turn)
        g_stopping = false;
        g_watch_rd = watch_pipe[0];
        g_wake_rd = wake_pipe[0];
        g_watch_wr = watch_pipe[1];
        g_wake_wr = wake_pipe[1];
        watcher_ = std::thread([this] { watch(); });
    } catch (...) {
        g_watch_wr = g_wake_wr = -1;
        g_watch_rd = g_wake_rd = -1;
        close_pair(watch_pipe);
        close_pair(wake_pipe);
        g_installed = false;
        throw;
    }
    struct sigaction sa { };
    sa.sa_handler = on_shutdown_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(SIGINT, &sa, &g_old_int);
    ::sigaction(SIGTERM, &sa, &g_old_term);
}

shutdown_signals::~shutdown_signals()
{
    ::sigaction(SIGINT, &g_old_int, nullptr);
    ::sigaction(SIGTERM, &g_old_term, nullptr);
    g_stopping = true;
    // If the pipe is full the watcher has bytes to read anyway, and sees g_stopping after them.
    const char b = 'q';
    while (::write(g_watch_wr.load(), &b, 1) < 0 && errno == EINTR) { }
    if (watcher_.joinable()) {
        watcher_.join();
    }
    int watch_pipe[2] = {g_watch_rd, g_watch_wr.exchange(-1)};
    int wake_pipe[2] = {g_wake_rd, g_wake_wr.exchange(-1)};
    g_watch_rd = g_wake_rd = -1;
    close_pair(watch_pipe);
    close_pair(wake_pipe);
    g_installed = false;
}

void shutdown_signals::watch()
{
    for (;;) {
        char buf[64];
        const ssize_t n = ::read(g_watch_rd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0 || g_stopping.load()) {
            return;
        }
        // One run per batch of bytes: a burst of signals is one shutdown.
        std::lock_guard lock(mutex_);
        for (auto& [key, fn] : callbacks_) {
            try {
                fn();
            } catch (...) {
                // Nobody to report to on this thread; the other callbacks still run.
            }
        }
    }
}

void shutdown_signals::notify(key_type key, std::function<void()> fn)
{
    std::lock_guard lock(mutex_);
    auto& slot = callbacks_[key];
    slot = std::move(fn);
    if (requested()) {
        slot();
    }
}

void shutdown_signals::forget(key_type key)
{
    std::lock_guard lock(mutex_);
    callbacks_.erase(key);
}

void shutdown_signals::request()
{
    on_shutdown_signal(SIGTERM);
}

int shutdown_signals::wake_fd() const
{
    return g_wake_rd;
}

bool shutdown_signals::requested()
{
    return g_signal.load(std::memory_order_relaxed) != 0;
}

int shutdown_signals::signal_number()
{
    return g_signal.load(std::memory_order_relaxed);
}

} // namespace harbour::common
