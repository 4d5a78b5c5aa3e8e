// tcp://HOST:PORT: a client that reconnects, with the outage reported once.

#include "sources_impl.hpp"

#include <cerrno>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace harbour::nav_io::detail {

namespace {

class tcp_source final : public stream_source {
public:
    tcp_source(
        const tcp_url& url, line_callback on_line, status_callback on_status, source_options o)
        : stream_source(
            to_string(source_url{url}), std::move(on_line), std::move(on_status), std::move(o))
        , url_(url)
    {
    }
    ~tcp_source() override { stop(); }

private:
    // A connected socket, or an empty one with `reason` saying why not.
    unique_fd open_once(std::string& reason) override
    {
        addrinfo hints{};
        hints.ai_family = AF_UNSPEC;
        hints.ai_socktype = SOCK_STREAM;
        addrinfo* found = nullptr;
        const std::string port = std::to_string(url_.port);
        const int rc = ::getaddrinfo(url_.host.c_str(), port.c_str(), &hints, &found);
        if (rc != 0) {
            reason = std::string("cannot resolve host: ") + ::gai_strerror(rc);
            return {};
        }
        reason = "no address";
        for (const addrinfo* a = found; a != nullptr && !stop_requested(); a = a->ai_next) {
            unique_fd fd(::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
            if (!fd) {
                reason = error_text(errno);
                continue;
            }
            if (::connect(fd.get(), a->ai_addr, a->ai_addrlen) != 0) {
                if (errno != EINPROGRESS) {
                    reason = error_text(errno);
                    continue;
                }
                const short ev = wait(fd.get(), POLLOUT, options().connect_timeout);
                if (ev == 0) {
                    reason = stop_requested() ? "stopped" : "connection timed out";
                    continue;
                }
                int err = 0;
                socklen_t len = sizeof err;
                ::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &err, &len);
                if (err != 0) {
                    reason = error_text(err);
                    continue;
                }
            }
            // A receiver that vanishes without a FIN (power cut, cable) is noticed through
            // keep-alives instead of never.
            const int on = 1;
            ::setsockopt(fd.get(), SOL_SOCKET, SO_KEEPALIVE, &on, sizeof on);
            ::freeaddrinfo(found);
            return fd;
        }
        ::freeaddrinfo(found);
        return {};
    }

    const char* end_of_stream() const override { return "closed by the peer"; }

    tcp_url url_;
};

} // namespace

std::unique_ptr<source> make_tcp_source(
    const tcp_url& url, line_callback on_line, status_callback on_status, source_options o)
{
    return std::make_unique<tcp_source>(
        url, std::move(on_line), std::move(on_status), std::move(o));
}

} // namespace harbour::nav_io::detail
