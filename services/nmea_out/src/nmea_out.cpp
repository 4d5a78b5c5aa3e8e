#include "harbour/nmea_out/nmea_out.hpp"

#include "harbour/common/error.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <system_error>
#include <unistd.h>
#include <vector>

namespace harbour::nmea_out {
namespace {

// A file descriptor closed when it goes out of scope.
class socket_fd {
public:
    socket_fd() = default;
    explicit socket_fd(int fd)
        : fd_(fd)
    {
    }
    socket_fd(socket_fd&& o) noexcept
        : fd_(o.fd_)
    {
        o.fd_ = -1;
    }
    socket_fd& operator=(socket_fd&& o) noexcept
    {
        if (this != &o) {
            reset();
            fd_ = o.fd_;
            o.fd_ = -1;
        }
        return *this;
    }
    socket_fd(const socket_fd&) = delete;
    socket_fd& operator=(const socket_fd&) = delete;
    ~socket_fd() { reset(); }
    int get() const { return fd_; }
    void reset()
    {
        if (fd_ >= 0) {
            ::close(fd_);
            fd_ = -1;
        }
    }

private:
    int fd_ = -1;
};

[[noreturn]] void bad_url(const std::string& url, const std::string& why)
{
    throw common::input_error("NMEA output '" + url + "': " + why
        + " (expected tcp://:PORT, tcp://ADDRESS:PORT or udp://HOST:PORT)");
}

struct parsed_url {
    bool tcp = true;
    std::string host; // empty: every interface (TCP only)
    std::uint16_t port = 0;
};

parsed_url parse(const std::string& url)
{
    parsed_url p;
    std::string rest;
    if (url.rfind("tcp://", 0) == 0) {
        p.tcp = true;
        rest = url.substr(6);
    } else if (url.rfind("udp://", 0) == 0) {
        p.tcp = false;
        rest = url.substr(6);
    } else {
        bad_url(url, "the scheme must be tcp:// or udp://");
    }
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos) {
        bad_url(url, "no port");
    }
    p.host = rest.substr(0, colon);
    const std::string port = rest.substr(colon + 1);
    if (port.empty() || port.size() > 5
        || port.find_first_not_of("0123456789") != std::string::npos) {
        bad_url(url, "the port must be a number 0..65535");
    }
    const long n = std::stol(port);
    if (n > 65535) {
        bad_url(url, "the port must be a number 0..65535");
    }
    p.port = static_cast<std::uint16_t>(n);
    if (!p.tcp && (p.host.empty() || p.port == 0)) {
        bad_url(url, "UDP needs a host and a port other than 0");
    }
    if (p.host.find_first_of("/?#@ ") != std::string::npos) {
        bad_url(url, "the host holds a character a host cannot");
    }
    return p;
}

std::system_error system_failure(const std::string& what)
{
    return std::system_error(errno, std::generic_category(), what);
}

struct client {
    socket_fd fd;
    std::string queue; // bytes not yet taken by the socket
};

} // namespace

struct output::impl {
    std::string url;
    options opts;
    counters stats;
    bool tcp = true;
    std::uint16_t port = 0;
    socket_fd sock; // TCP: the listening socket; UDP: the connected datagram socket
    std::vector<client> clients;

    void open_tcp(const parsed_url& p)
    {
        sockaddr_in addr{};
        addr.sin_family = AF_INET;
        addr.sin_port = htons(p.port);
        if (p.host.empty()) {
            addr.sin_addr.s_addr = htonl(INADDR_ANY);
        } else if (p.host == "localhost") {
            addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        } else if (::inet_pton(AF_INET, p.host.c_str(), &addr.sin_addr) != 1) {
            bad_url(url, "the TCP address must be an IPv4 address, localhost or empty");
        }
        sock = socket_fd(::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
        if (sock.get() < 0) {
            throw system_failure("NMEA output '" + url + "': socket");
        }
        // A restarted plant can take its port back while old connections linger in TIME_WAIT;
        // a port another process listens on still fails with EADDRINUSE.
        const int one = 1;
        ::setsockopt(sock.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        if (::bind(sock.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
            const int e = errno;
            if (e == EADDRINUSE) {
                throw common::input_error(
                    "NMEA output '" + url + "': port " + std::to_string(p.port) + " is in use");
            }
            if (e == EACCES) {
                throw common::input_error(
                    "NMEA output '" + url + "': port " + std::to_string(p.port) + " not permitted");
            }
            if (e == EADDRNOTAVAIL) {
                throw common::input_error(
                    "NMEA output '" + url + "': " + p.host + " is not an address of this host");
            }
            errno = e;
            throw system_failure("NMEA output '" + url + "': bind");
        }
        if (::listen(sock.get(), 16) != 0) {
            throw system_failure("NMEA output '" + url + "': listen");
        }
        sockaddr_in bound{};
        socklen_t len = sizeof bound;
        ::getsockname(sock.get(), reinterpret_cast<sockaddr*>(&bound), &len);
        port = ntohs(bound.sin_port);
    }

    void open_udp(const parsed_url& p)
    {
        addrinfo hints{};
        hints.ai_family = AF_INET;
        hints.ai_socktype = SOCK_DGRAM;
        hints.ai_flags = AI_NUMERICSERV;
        addrinfo* found = nullptr;
        const std::string service = std::to_string(p.port);
        const int rc = ::getaddrinfo(p.host.c_str(), service.c_str(), &hints, &found);
        if (rc != 0 || found == nullptr) {
            bad_url(url, "cannot resolve '" + p.host + "': " + ::gai_strerror(rc));
        }
        std::unique_ptr<addrinfo, decltype(&::freeaddrinfo)> hold(found, &::freeaddrinfo);
        sock = socket_fd(::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
        if (sock.get() < 0) {
            throw system_failure("NMEA output '" + url + "': socket");
        }
        // A connected datagram socket: send() needs no address, and stays non-blocking.
        if (::connect(sock.get(), found->ai_addr, found->ai_addrlen) != 0) {
            throw system_failure("NMEA output '" + url + "': connect");
        }
        port = p.port;
    }

    void accept_waiting()
    {
        for (;;) {
            const int fd = ::accept4(sock.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
            if (fd < 0) {
                return; // EAGAIN: nobody waiting; anything else: try again next time
            }
            if (clients.size() >= opts.max_clients) {
                ::close(fd);
                ++stats.clients_refused;
                continue;
            }
            clients.push_back(client{socket_fd(fd), {}});
            ++stats.clients_accepted;
        }
    }

    // False if the client hung up or its socket failed.
    static bool alive(client& c)
    {
        // Readers normally send nothing (gpsd may send a probe): read and discard it, and learn
        // from a 0-byte read that the peer closed.
        char sink[512];
        for (;;) {
            const ssize_t n = ::recv(c.fd.get(), sink, sizeof sink, MSG_DONTWAIT);
            if (n > 0) {
                continue;
            }
            if (n == 0) {
                return false;
            }
            return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
        }
    }

    // Hands the socket as much of the queue as it takes now. False if the socket failed.
    static bool flush(client& c)
    {
        std::size_t done = 0;
        while (done < c.queue.size()) {
            const ssize_t n = ::send(c.fd.get(), c.queue.data() + done, c.queue.size() - done,
                MSG_DONTWAIT | MSG_NOSIGNAL);
            if (n > 0) {
                done += static_cast<std::size_t>(n);
            } else if (n < 0 && errno == EINTR) {
                continue;
            } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
                break;
            } else {
                return false;
            }
        }
        c.queue.erase(0, done);
        return true;
    }

    void service(std::span<const std::string> lines, std::string_view one)
    {
        accept_waiting();
        std::size_t bytes = one.size();
        for (const auto& l : lines) {
            bytes += l.size();
        }
        for (auto it = clients.begin(); it != clients.end();) {
            client& c = *it;
            bool keep = alive(c);
            if (keep && c.queue.size() + bytes > opts.max_client_queue_bytes) {
                ++stats.clients_dropped_slow;
                it = clients.erase(it);
                continue;
            }
            if (keep) {
                for (const auto& l : lines) {
                    c.queue += l;
                }
                c.queue += one;
                keep = flush(c);
            }
            if (!keep) {
                ++stats.clients_closed;
                it = clients.erase(it);
                continue;
            }
            ++it;
        }
    }

    void send_datagram(std::string_view line)
    {
        if (line.empty()) {
            return;
        }
        const ssize_t n = ::send(sock.get(), line.data(), line.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
        if (n == static_cast<ssize_t>(line.size())) {
            ++stats.datagrams_sent;
        } else {
            ++stats.datagrams_failed; // full buffer, or ICMP unreachable from an earlier one
        }
    }
};

output::output(const std::string& url, options o)
    : impl_(std::make_unique<impl>())
{
    impl_->url = url;
    impl_->opts = o;
    const auto p = parse(url);
    impl_->tcp = p.tcp;
    if (p.tcp) {
        impl_->open_tcp(p);
    } else {
        impl_->open_udp(p);
    }
}

output::~output()
{
    if (!impl_) {
        return;
    }
    for (auto& c : impl_->clients) {
        impl::flush(c);
        ::shutdown(c.fd.get(), SHUT_WR);
    }
}

void output::send(std::span<const std::string> lines)
{
    impl_->stats.lines += lines.size();
    if (impl_->tcp) {
        impl_->service(lines, {});
    } else {
        for (const auto& l : lines) {
            impl_->send_datagram(l);
        }
    }
}

void output::send(std::string_view line)
{
    ++impl_->stats.lines;
    if (impl_->tcp) {
        impl_->service({}, line);
    } else {
        impl_->send_datagram(line);
    }
}

void output::poll()
{
    if (impl_->tcp) {
        impl_->service({}, {});
    }
}

const std::string& output::url() const
{
    return impl_->url;
}
std::uint16_t output::port() const
{
    return impl_->port;
}
std::size_t output::clients() const
{
    return impl_->clients.size();
}
const counters& output::stats() const
{
    return impl_->stats;
}

} // namespace harbour::nmea_out
