// common::shutdown_signals: a signal (raised, or request()) sets the atomic number, makes
// wake_fd() readable for poll() and runs the registered callbacks on the watcher thread.

#include "harbour/common/signals.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <functional>
#include <mutex>
#include <poll.h>
#include <stdexcept>
#include <thread>

namespace hc = harbour::common;
using namespace std::chrono_literals;

namespace {

bool readable(int fd, std::chrono::milliseconds timeout)
{
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, static_cast<int>(timeout.count())) == 1 && (p.revents & POLLIN) != 0;
}

// Counts the runs of a callback and the threads they ran on.
struct runs {
    std::mutex m;
    std::condition_variable cv;
    int count = 0;
    std::thread::id thread;
    std::function<void()> callback()
    {
        return [this] {
            std::lock_guard lock(m);
            ++count;
            thread = std::this_thread::get_id();
            cv.notify_all();
        };
    }
    bool wait_for_count(int n, std::chrono::milliseconds timeout)
    {
        std::unique_lock lock(m);
        return cv.wait_for(lock, timeout, [&] { return count >= n; });
    }
};

TEST(shutdown_signals, request_sets_the_number_wakes_the_fd_and_runs_callbacks)
{
    hc::shutdown_signals signals;
    runs r;
    signals.notify(&r, r.callback());
    EXPECT_FALSE(hc::shutdown_signals::requested());
    EXPECT_EQ(hc::shutdown_signals::signal_number(), 0);
    EXPECT_FALSE(readable(signals.wake_fd(), 0ms));
    signals.request();
    EXPECT_TRUE(hc::shutdown_signals::requested());
    EXPECT_EQ(hc::shutdown_signals::signal_number(), SIGTERM);
    EXPECT_TRUE(readable(signals.wake_fd(), 0ms)); // written by the "handler" itself
    ASSERT_TRUE(r.wait_for_count(1, 5s));
    std::lock_guard lock(r.m);
    EXPECT_NE(r.thread, std::this_thread::get_id()); // the watcher thread
}

TEST(shutdown_signals, a_raised_signal_does_the_same)
{
    hc::shutdown_signals signals;
    runs r;
    signals.notify(&r, r.callback());
    std::thread t([] {
        std::this_thread::sleep_for(50ms);
        std::raise(SIGTERM);
    });
    EXPECT_TRUE(readable(signals.wake_fd(), 5000ms));
    t.join();
    EXPECT_TRUE(hc::shutdown_signals::requested());
    EXPECT_EQ(hc::shutdown_signals::signal_number(), SIGTERM);
    ASSERT_TRUE(r.wait_for_count(1, 5s));
    // The fd stays readable: a second poll-based wait returns at once as well.
    EXPECT_TRUE(readable(signals.wake_fd(), 0ms));
    std::raise(SIGINT);
    EXPECT_EQ(hc::shutdown_signals::signal_number(), SIGINT);
    EXPECT_TRUE(r.wait_for_count(2, 5s));
}

TEST(shutdown_signals, a_late_registration_runs_at_once)
{
    hc::shutdown_signals signals;
    signals.request();
    runs r;
    signals.notify(&r, r.callback());
    std::lock_guard lock(r.m);
    EXPECT_GE(r.count, 1);
}

TEST(shutdown_signals, a_forgotten_callback_does_not_run)
{
    hc::shutdown_signals signals;
    runs kept, dropped;
    signals.notify(&kept, kept.callback());
    signals.notify(&dropped, dropped.callback());
    signals.forget(&dropped);
    signals.request();
    ASSERT_TRUE(kept.wait_for_count(1, 5s));
    std::this_thread::sleep_for(20ms);
    std::lock_guard lock(dropped.m);
    EXPECT_EQ(dropped.count, 0);
}

TEST(shutdown_signals, one_instance_at_a_time_and_fresh_ones_start_unrequested)
{
    {
        hc::shutdown_signals signals;
        EXPECT_THROW(hc::shutdown_signals(), std::logic_error);
        signals.request();
    }
    hc::shutdown_signals again;
    EXPECT_FALSE(hc::shutdown_signals::requested());
    EXPECT_FALSE(readable(again.wake_fd(), 0ms));
}

std::atomic<int> g_previous_handler_saw{0};
extern "C" void previous_handler(int sig)
{
    g_previous_handler_saw = sig;
}

TEST(shutdown_signals, the_previous_handlers_come_back)
{
    struct sigaction sa {
    }, old{};
    sa.sa_handler = previous_handler;
    sigemptyset(&sa.sa_mask);
    ASSERT_EQ(::sigaction(SIGTERM, &sa, &old), 0);
    {
        hc::shutdown_signals signals;
        std::raise(SIGTERM);
        EXPECT_EQ(g_previous_handler_saw.load(), 0);
    }
    std::raise(SIGTERM);
    EXPECT_EQ(g_previous_handler_saw.load(), SIGTERM);
    ::sigaction(SIGTERM, &old, nullptr);
}

} // namespace
