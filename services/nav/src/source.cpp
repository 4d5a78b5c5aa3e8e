#include "harbour/nav_io/source.hpp"

#include "harbour/nav_io/line_splitter.hpp"
#include "sources_impl.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <poll.h>
#include <stdexcept>
#include <sys/eventfd.h>
#include <system_error>
#include <unistd.h>

namespace harbour::nav_io {

namespace detail {

void unique_fd::reset(int fd)
{
    if (fd_ >= 0) {
        ::close(fd_);
    }
    fd_ = fd;
}

std::string error_text(int err)
{
    char buf[256];
    // GNU strerror_r returns the message, which may or may not be in buf.
    return ::strerror_r(err, buf, sizeof buf);
}

void stream_source::run()
{
    char buf[4096];
    while (!stop_requested()) {
        std::string reason;
        unique_fd fd = open_once(reason);
        if (!fd) {
            if (stop_requested()) {
                return;
            }
            report_down(reason);
            pause(next_backoff());
            continue;
        }
        report_up();
        reset_partial();
        while (!stop_requested()) {
            const short ev = wait(fd.get(), POLLIN, std::chrono::milliseconds(-1));
            if (ev == 0) {
                continue; // woken: the loop condition sees the stop
            }
            const ssize_t n = ::read(fd.get(), buf, sizeof buf);
            if (n > 0) {
                deliver(std::string_view(buf, static_cast<std::size_t>(n)), nav::wall_clock::now());
                continue;
            }
            const int err = n < 0 ? errno : 0;
            const bool retry = n < 0 && (err == EINTR || err == EAGAIN || err == EWOULDBLOCK);
            if (retry && (ev & (POLLHUP | POLLERR)) == 0) {
                continue;
            }
            // The end of the stream, an error, or a hang-up with nothing to read (EIO: a USB
            // receiver unplugged, a pty's other side closed).
            report_down(n < 0 && !retry ? error_text(err) : end_of_stream());
            break;
        }
        if (!stop_requested()) {
            pause(next_backoff());
        }
    }
}

} // namespace detail

const char* to_string(source_event e)
{
    switch (e) {
    case source_event::connected:
        return "connected";
    case source_event::lost:
        return "lost";
    case source_event::reconnected:
        return "reconnected";
    case source_event::stale:
        return "stale";
    case source_event::fresh:
        return "fresh";
    case source_event::end_of_source:
        return "end of source";
    }
    return "?";
}

struct source::splitter {
    explicit splitter(std::size_t max)
        : lines(max)
    {
    }
    line_splitter lines;
};

source::source(
    std::string name, line_callback on_line, status_callback on_status, source_options options)
    : name_(std::move(name))
    , on_line_(std::move(on_line))
    , on_status_(std::move(on_status))
    , options_(std::move(options))
    , splitter_(std::make_unique<splitter>(std::max<std::size_t>(options_.max_line_bytes, 1)))
    , backoff_(options_.backoff_initial)
{
    wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (wake_fd_ < 0) {
        throw std::system_error(errno, std::generic_category(), "eventfd");
    }
}

source::~source()
{
    // A derived class's destructor must have stopped the thread already (its run() uses its
    // members); this is the last resort for one that did not start.
    stop();
    ::close(wake_fd_);
}

void source::start()
{
    if (thread_.joinable() || finished_) {
        throw std::logic_error("nav_io::source::start: already started");
    }
    thread_ = std::thread([this] {
        run();
        finished_ = true;
    });
}

void source::stop()
{
    stopping_ = true;
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(wake_fd_, &one, sizeof one);
    if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) {
        thread_.join();
    }
}

short source::wait(int fd, short events, std::chrono::milliseconds timeout) const
{
    pollfd fds[2] = {{wake_fd_, POLLIN, 0}, {fd, events, 0}};
    const int count = fd >= 0 ? 2 : 1;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
        if (stopping_) {
            return 0;
        }
        int ms = -1;
        if (timeout.count() >= 0) {
            const auto left = std::chrono::ceil<std::chrono::milliseconds>(
                deadline - std::chrono::steady_clock::now());
            ms = static_cast<int>(std::clamp<long long>(left.count(), 0, 1'000'000'000));
        }
        const int n = ::poll(fds, count, ms);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            throw std::system_error(errno, std::generic_category(), "poll");
        }
        if (n == 0 || fds[0].revents != 0) {
            return 0;
        }
        return fds[1].revents;
    }
}

bool source::pause(std::chrono::milliseconds d) const
{
    if (d.count() > 0) {
        wait(-1, 0, d);
    }
    return !stopping_;
}

void source::emit_line(std::string_view line, nav::wall_time at)
{
    ++counters_.lines;
    if (on_line_) {
        on_line_(line, at);
    }
}

void source::deliver(std::string_view bytes, nav::wall_time at)
{
    counters_.bytes += bytes.size();
    splitter_->lines.feed(bytes, [&](std::string_view line) { emit_line(line, at); });
    counters_.overlong_dropped = splitter_->lines.overlong_dropped();
}

void source::deliver_end(nav::wall_time at)
{
    splitter_->lines.flush([&](std::string_view line) { emit_line(line, at); });
    counters_.overlong_dropped = splitter_->lines.overlong_dropped();
}

void source::reset_partial()
{
    splitter_->lines.reset();
    counters_.overlong_dropped = splitter_->lines.overlong_dropped();
}

void source::report(source_event e, const std::string& message)
{
    if (on_status_) {
        on_status_(source_status{e, name_ + ": " + message, nav::wall_clock::now()});
    }
}

void source::report_up()
{
    backoff_ = options_.backoff_initial;
    if (!ever_up_) {
        ever_up_ = true;
        down_ = false;
        report(source_event::connected, "connected");
        return;
    }
    if (down_) {
        down_ = false;
        ++counters_.reconnects;
        const double s
            = std::chrono::duration<double>(std::chrono::steady_clock::now() - down_since_).count();
        char buf[64];
        std::snprintf(buf, sizeof buf, "reconnected after %.1f s", s);
        report(source_event::reconnected, buf);
    }
}

void source::report_down(const std::string& reason)
{
    if (down_) {
        return;
    }
    down_ = true;
    down_since_ = std::chrono::steady_clock::now();
    ++counters_.outages;
    report(source_event::lost, "lost: " + reason + " (retrying)");
}

std::chrono::milliseconds source::next_backoff()
{
    const auto now = backoff_;
    backoff_ = std::min(backoff_ * 2, options_.backoff_max);
    return now;
}

std::unique_ptr<source> make_source(
    const source_url& url, line_callback on_line, status_callback on_status, source_options options)
{
    struct visitor {
        line_callback& on_line;
        status_callback& on_status;
        source_options& o;
        std::unique_ptr<source> operator()(const tcp_url& u)
        {
            return detail::make_tcp_source(u, std::move(on_line), std::move(on_status), o);
        }
        std::unique_ptr<source> operator()(const udp_url& u)
        {
            return detail::make_udp_source(u, std::move(on_line), std::move(on_status), o);
        }
        std::unique_ptr<source> operator()(const serial_url& u)
        {
            return detail::make_serial_source(u, std::move(on_line), std::move(on_status), o);
        }
        std::unique_ptr<source> operator()(const file_url& u)
        {
            return detail::make_file_source(u, std::move(on_line), std::move(on_status), o);
        }
    };
    return std::visit(visitor{on_line, on_status, options}, url);
}

} // namespace harbour::nav_io
