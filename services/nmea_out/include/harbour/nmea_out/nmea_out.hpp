#pragma once
// Where the simulated receiver's sentences go: a TCP server (`tcp://:PORT` on every interface,
// `tcp://ADDRESS:PORT` on one IPv4 address, PORT 0 for any free port) that writes every line to
// every connected client, or UDP (`udp://HOST:PORT`), one datagram per line to that address.
// docs/navigation.md, "Simulated receiver".
//
// send() never waits on the network: sockets are non-blocking, each TCP client has a bounded
// queue, and a client whose queue would overflow (it stopped reading, or reads too slowly) is
// disconnected and counted, so that one stalled reader never holds up the plant's stepping
// thread or the other readers. New clients are accepted, and closed ones noticed, at each
// send() or poll(). Not thread-safe: one thread calls send() and poll().

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace harbour::nmea_out {

struct options {
    // Bytes a TCP client may have queued here, beyond what its socket holds, before it is
    // dropped as too slow (B). 64 KiB is several seconds of a 10 Hz receiver.
    std::size_t max_client_queue_bytes = 64 * 1024;
    std::size_t max_clients = 32; // further TCP connections are accepted and closed at once
};

struct counters {
    std::uint64_t lines = 0; // lines given to send()
    std::uint64_t clients_accepted = 0; // TCP connections taken
    std::uint64_t clients_refused = 0; // TCP connections closed at once (max_clients reached)
    std::uint64_t clients_dropped_slow = 0; // TCP clients dropped because their queue overflowed
    std::uint64_t clients_closed = 0; // TCP clients that hung up, or whose socket failed
    std::uint64_t datagrams_sent = 0; // UDP datagrams the kernel took
    std::uint64_t datagrams_failed = 0; // UDP datagrams it did not (buffer full, unreachable)
};

class output {
public:
    // Binds or resolves `url` (may block on a name lookup: construct it before real time
    // starts). Throws common::input_error naming the URL on a malformed one (scheme other than
    // tcp/udp, missing or non-numeric port, port > 65535, UDP without a host or with port 0, a
    // TCP address that is not IPv4) and on a port in use or not permitted; std::system_error if
    // the system refuses a socket.
    explicit output(const std::string& url, options o = {});
    // Sends what is queued as far as the sockets take it without waiting, then closes every
    // socket.
    ~output();
    output(const output&) = delete;
    output& operator=(const output&) = delete;

    // Writes each line (a whole sentence with its CRLF) to every TCP client, or sends it as one
    // UDP datagram. Never blocks.
    void send(std::span<const std::string> lines);
    void send(std::string_view line);
    // Accepts waiting TCP clients, notices closed ones and flushes queues; send() does the same.
    void poll();

    const std::string& url() const;
    // The TCP port listened on (the one chosen when the URL said 0), or the UDP destination's.
    std::uint16_t port() const;
    std::size_t clients() const; // connected TCP clients
    const counters& stats() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::nmea_out
