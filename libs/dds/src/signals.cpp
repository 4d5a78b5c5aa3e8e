#include "harbour/dds/signals.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <fcntl.h>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace harbour::dds {

namespace {
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
int g_pipe[2] = {-1, -1};
std::atomic<bool> g_installed{false};
struct sigaction g_old_int { };
struct sigaction g_old_term { };

constexpr char wake_byte = 's';
constexpr char quit_byte = 'q';

extern "C" void on_shutdown_signal(int sig)
{
    const int saved_errno = errno;
    g_signal.store(sig, std::memory_order_relaxed);
    const char b = wake_byte;
    // A full pipe means a wake-up is already pending; nothing else to do.
    (void)!::write(g_pipe[1], &b, 1);
    errno = saved_errno;
}
} // namespace

shutdown_signals::shutdown_signals()
{
    if (g_installed.exchange(true)) {
        throw std::logic_error("shutdown_signals: only one instance per process");
    }
    if (::pipe2(g_pipe, O_CLOEXEC) != 0) {
        g_installed = false;
        throw std::system_error(errno, std::generic_category(), "pipe2");
    }
    g_signal = 0; // a fresh instance starts un-requested (tests make several in turn)
    // Non-blocking write end, so the handler can never block.
    ::fcntl(g_pipe[1], F_SETFL, ::fcntl(g_pipe[1], F_GETFL) | O_NONBLOCK);
    watcher_ = std::thread([this] { watch(); });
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
    const char b = quit_byte;
    // The write end is non-blocking; retry until the watcher drained room for the quit byte.
    while (::write(g_pipe[1], &b, 1) != 1 && (errno == EAGAIN || errno == EINTR)) {
        std::this_thread::yield();
    }
    if (watcher_.joinable()) {
        watcher_.join();
    }
    ::close(g_pipe[0]);
    ::close(g_pipe[1]);
    g_pipe[0] = g_pipe[1] = -1;
    g_installed = false;
}

void shutdown_signals::watch()
{
    for (;;) {
        char b = 0;
        const ssize_t n = ::read(g_pipe[0], &b, 1);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0 || b == quit_byte) {
            return;
        }
        std::lock_guard lock(mutex_);
        for (dds_entity_t g : guards_) {
            // A guard deleted meanwhile just fails; nothing to do about it here.
            (void)dds_set_guardcondition(g, true);
        }
    }
}

void shutdown_signals::notify(const guard_condition& g)
{
    std::lock_guard lock(mutex_);
    guards_.push_back(g.handle());
    if (requested()) {
        (void)dds_set_guardcondition(g.handle(), true);
    }
}

void shutdown_signals::forget(const guard_condition& g)
{
    std::lock_guard lock(mutex_);
    guards_.erase(std::remove(guards_.begin(), guards_.end(), g.handle()), guards_.end());
}

void shutdown_signals::request()
{
    on_shutdown_signal(SIGTERM);
}

bool shutdown_signals::requested()
{
    return g_signal.load(std::memory_order_relaxed) != 0;
}

int shutdown_signals::signal_number()
{
    return g_signal.load(std::memory_order_relaxed);
}

} // namespace harbour::dds
