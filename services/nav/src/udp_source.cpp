// udp://[ADDR]:PORT: datagrams, each holding one or more lines (a line never spans two).

#include "sources_impl.hpp"

#include <cerrno>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace harbour::nav_io::detail {

namespace {

class udp_source final : public source {
public:
    udp_source(
        const udp_url& url, line_callback on_line, status_callback on_status, source_options o)
        : source(to_string(source_url{url}), std::move(on_line), std::move(on_status), std::move(o))
        , url_(url)
    {
    }
    ~udp_source() override { stop(); }

private:
    unique_fd bind_once(std::string& reason)
    {
        addrinfo hints{};
        hints.ai_family = AF_UNSPEC;
        hints.ai_socktype = SOCK_DGRAM;
        hints.ai_flags = AI_PASSIVE;
        addrinfo* found = nullptr;
        const std::string port = std::to_string(url_.port);
        const int rc = ::getaddrinfo(url_.bind_address.c_str(), port.c_str(), &hints, &found);
        if (rc != 0) {
            reason = std::string("cannot resolve address: ") + ::gai_strerror(rc);
            return {};
        }
        reason = "no address";
        for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
            unique_fd fd(::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
            if (!fd) {
                reason = error_text(errno);
                continue;
            }
            // Several listeners on one port (a second harbour-nav, OpenCPN) each get the
            // broadcasts a multiplexer sends.
            const int on = 1;
            ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
            if (::bind(fd.get(), a->ai_addr, a->ai_addrlen) != 0) {
                reason = "cannot bind: " + error_text(errno);
                continue;
            }
            ::freeaddrinfo(found);
            return fd;
        }
        ::freeaddrinfo(found);
        return {};
    }

    void run() override
    {
        // The largest UDP payload: a datagram is never cut short.
        std::string buf(65536, '\0');
        while (!stop_requested()) {
            std::string reason;
            unique_fd fd = bind_once(reason);
            if (!fd) {
                report_down(reason);
                pause(next_backoff());
                continue;
            }
            report_up();
            while (!stop_requested()) {
                const short ev = wait(fd.get(), POLLIN, std::chrono::milliseconds(-1));
                if (ev == 0) {
                    continue;
                }
                const ssize_t n = ::recv(fd.get(), buf.data(), buf.size(), 0);
                if (n >= 0) {
                    const auto at = nav::wall_clock::now();
                    reset_partial();
                    deliver(std::string_view(buf.data(), static_cast<std::size_t>(n)), at);
                    deliver_end(at);
                    continue;
                }
                if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK
                    || errno == ECONNREFUSED) {
                    continue;
                }
                report_down(error_text(errno));
                break;
            }
            if (!stop_requested()) {
                pause(next_backoff());
            }
        }
    }

    udp_url url_;
};

} // namespace

std::unique_ptr<source> make_udp_source(
    const udp_url& url, line_callback on_line, status_callback on_status, source_options o)
{
    return std::make_unique<udp_source>(
        url, std::move(on_line), std::move(on_status), std::move(o));
}

} // namespace harbour::nav_io::detail
