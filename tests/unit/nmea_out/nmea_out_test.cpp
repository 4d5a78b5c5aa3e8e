// The NMEA network output on 127.0.0.1: every TCP client gets every line, a client that never
// reads is dropped without slowing the writer, a closed one is noticed, UDP datagrams arrive,
// bad URLs and busy ports are refused with the project's error.

#include "harbour/common/error.hpp"
#include "harbour/nmea_out/nmea_out.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <atomic>
#include <chrono>
#include <netinet/in.h>
#include <string>
#include <sys/socket.h>
#include <sys/time.h>
#include <thread>
#include <unistd.h>
#include <vector>

using harbour::nmea_out::output;
using namespace std::chrono_literals;

namespace {

// A test-side socket, closed at scope end.
struct sock {
    int fd = -1;
    explicit sock(int type)
        : fd(::socket(AF_INET, type, 0))
    {
    }
    ~sock()
    {
        if (fd >= 0) {
            ::close(fd);
        }
    }
    sock(const sock&) = delete;
    sock& operator=(const sock&) = delete;
};

sockaddr_in loopback(std::uint16_t port)
{
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
}

void connect_to(const sock& s, std::uint16_t port)
{
    const auto a = loopback(port);
    ASSERT_EQ(::connect(s.fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
}

void receive_timeout(const sock& s, std::chrono::milliseconds t)
{
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(t.count() / 1000);
    tv.tv_usec = static_cast<suseconds_t>((t.count() % 1000) * 1000);
    ::setsockopt(s.fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
}

// Reads until `want` bytes came, the peer closed, or nothing arrived for a second.
std::string read_all(const sock& s, std::size_t want)
{
    receive_timeout(s, 1000ms);
    std::string got;
    char buf[65536];
    while (got.size() < want) {
        const ssize_t n = ::recv(s.fd, buf, sizeof buf, 0);
        if (n <= 0) {
            break;
        }
        got.append(buf, static_cast<std::size_t>(n));
    }
    return got;
}

bool wait_clients(output& out, std::size_t n)
{
    const auto deadline = std::chrono::steady_clock::now() + 3s;
    while (std::chrono::steady_clock::now() < deadline) {
        out.poll();
        if (out.clients() == n) {
            return true;
        }
        std::this_thread::sleep_for(1ms);
    }
    return false;
}

std::string line(int i)
{
    // Sentence-like, with a different payload each time so a lost or reordered line shows.
    return "$GPTST," + std::to_string(i) + ",0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ*00\r\n";
}

} // namespace

TEST(NmeaOut, BadUrlsAreInputErrors)
{
    using harbour::common::input_error;
    for (const char* url : {"", "2947", "tcp:2947", "http://127.0.0.1:2947", "tcp://",
             "tcp://:", "tcp://:abc", "tcp://:70000", "tcp://:-1", "tcp://example.invalid:2947",
             "tcp://127.0.0.1", "udp://:5000", "udp://127.0.0.1:0", "udp://127.0.0.1"}) {
        EXPECT_THROW(output{url}, input_error) << url;
    }
}

TEST(NmeaOut, PortInUseIsAnInputError)
{
    output first("tcp://127.0.0.1:0");
    ASSERT_NE(first.port(), 0);
    const std::string url = "tcp://127.0.0.1:" + std::to_string(first.port());
    try {
        output second(url);
        FAIL() << "a second server bound " << url;
    } catch (const harbour::common::input_error& e) {
        EXPECT_NE(std::string(e.what()).find("in use"), std::string::npos) << e.what();
    }
}

TEST(NmeaOut, TwoTcpClientsReceiveEveryLine)
{
    output out("tcp://127.0.0.1:0");
    sock a(SOCK_STREAM), b(SOCK_STREAM);
    connect_to(a, out.port());
    connect_to(b, out.port());
    ASSERT_TRUE(wait_clients(out, 2));

    std::string expected;
    for (int k = 0; k < 200; ++k) {
        std::vector<std::string> batch;
        for (int i = 0; i < 5; ++i) {
            batch.push_back(line(5 * k + i));
            expected += batch.back();
        }
        out.send(batch);
    }
    out.send(std::string_view(line(-1)));
    expected += line(-1);
    EXPECT_EQ(out.stats().lines, 1001u);
    EXPECT_EQ(read_all(a, expected.size()), expected);
    EXPECT_EQ(read_all(b, expected.size()), expected);
    EXPECT_EQ(out.stats().clients_dropped_slow, 0u);

    // A reader hanging up is noticed at the next send, without a SIGPIPE.
    ::close(a.fd);
    a.fd = -1;
    const auto deadline = std::chrono::steady_clock::now() + 3s;
    while (out.clients() != 1 && std::chrono::steady_clock::now() < deadline) {
        out.send(std::string_view(line(0)));
        std::this_thread::sleep_for(1ms);
    }
    EXPECT_EQ(out.clients(), 1u);
    EXPECT_EQ(out.stats().clients_closed, 1u);
}

TEST(NmeaOut, StalledClientIsDroppedAndNeverBlocksTheWriter)
{
    output out("tcp://127.0.0.1:0");
    sock stalled(SOCK_STREAM), reader(SOCK_STREAM);
    // A small receive window, as a reader that stopped would soon have anyway.
    const int small = 4096;
    ::setsockopt(stalled.fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    connect_to(stalled, out.port());
    connect_to(reader, out.port());
    ASSERT_TRUE(wait_clients(out, 2));

    // The reader reads in its own thread, as gpsd would, while the writer writes.
    std::atomic<bool> done{false};
    std::string got;
    std::thread t([&] {
        receive_timeout(reader, 200ms);
        char buf[65536];
        while (!done.load()) {
            const ssize_t n = ::recv(reader.fd, buf, sizeof buf, 0);
            if (n > 0) {
                got.append(buf, static_cast<std::size_t>(n));
            } else if (n == 0) {
                break;
            }
        }
    });

    std::string expected;
    auto worst = std::chrono::steady_clock::duration::zero();
    int i = 0;
    // Up to 16 MB, 10 lines a call, paced so the reading client keeps up on a busy machine.
    for (int call = 0; call < 40000 && out.stats().clients_dropped_slow == 0; ++call) {
        std::vector<std::string> batch;
        for (int j = 0; j < 10; ++j) {
            batch.push_back(line(i++));
            expected += batch.back();
        }
        const auto t0 = std::chrono::steady_clock::now();
        out.send(batch);
        worst = std::max(worst, std::chrono::steady_clock::now() - t0);
        if (call % 16 == 0) {
            std::this_thread::sleep_for(200us);
        }
    }
    EXPECT_EQ(out.stats().clients_dropped_slow, 1u);
    EXPECT_EQ(out.clients(), 1u);
    // The writer kept going after the drop; the reader gets those lines too.
    for (int call = 0; call < 100; ++call) {
        const auto l = line(i++);
        expected += l;
        const auto t0 = std::chrono::steady_clock::now();
        out.send(std::string_view(l));
        worst = std::max(worst, std::chrono::steady_clock::now() - t0);
    }
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (got.size() < expected.size() && std::chrono::steady_clock::now() < deadline) {
        out.poll(); // flushes what the reader's socket did not take yet
        std::this_thread::sleep_for(1ms);
    }
    done = true;
    t.join();
    EXPECT_EQ(got.size(), expected.size());
    EXPECT_TRUE(got == expected) << "the reading client lost or reordered bytes";
    EXPECT_EQ(out.clients(), 1u);
    // Never blocked: every call returned quickly (generous for a shared 2-core machine).
    EXPECT_LT(std::chrono::duration<double>(worst).count(), 0.05);
    std::printf("sent %zu bytes; slowest send() %.3f ms\n", expected.size(),
        std::chrono::duration<double, std::milli>(worst).count());
}

TEST(NmeaOut, UdpDatagramsArrive)
{
    sock rx(SOCK_DGRAM);
    auto a = loopback(0);
    ASSERT_EQ(::bind(rx.fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    socklen_t len = sizeof a;
    ::getsockname(rx.fd, reinterpret_cast<sockaddr*>(&a), &len);
    receive_timeout(rx, 1000ms);

    output out("udp://127.0.0.1:" + std::to_string(ntohs(a.sin_port)));
    std::vector<std::string> lines;
    for (int i = 0; i < 20; ++i) {
        lines.push_back(line(i));
    }
    out.send(lines);
    EXPECT_EQ(out.stats().datagrams_sent, 20u);
    for (int i = 0; i < 20; ++i) {
        char buf[2048];
        const ssize_t n = ::recv(rx.fd, buf, sizeof buf, 0);
        ASSERT_GT(n, 0) << "datagram " << i << " did not arrive";
        EXPECT_EQ(
            std::string(buf, static_cast<std::size_t>(n)), lines[static_cast<std::size_t>(i)]);
    }
}
