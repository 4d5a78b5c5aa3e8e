// The loop through real third-party software: the simulated receiver's sentences, served by
// nmea_out on 127.0.0.1, read by gpsd 3.22 (`gpsd -N -n -b tcp://127.0.0.1:PORT`), and gpsd's
// JSON read back on a plain socket. TPV lat/lon/speed/track and ATT heading must match the
// simulated truth worked out here with GeographicLib. gpsd is SIGKILLed and reaped by
// child_process whatever the test's outcome.

#include "gps_tools.hpp"
#include "harbour/nav/simulated_receiver.hpp"
#include "harbour/nmea_out/nmea_out.hpp"
#include "test_process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <GeographicLib/LocalCartesian.hpp>
#include <arpa/inet.h>
#include <chrono>
#include <cmath>
#include <netinet/in.h>
#include <numbers>
#include <string>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace std::chrono_literals;
namespace nav = harbour::nav;

namespace {

constexpr const char* gpsd_path = "/usr/sbin/gpsd";
constexpr double pi = std::numbers::pi;

std::uint16_t free_port()
{
    return static_cast<std::uint16_t>(harbour::test::free_loopback_port());
}

// A non-blocking client connection to gpsd, retried until gpsd listens.
int connect_gpsd(std::uint16_t port, std::chrono::milliseconds timeout)
{
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(port);
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
            return fd;
        }
        ::close(fd);
        std::this_thread::sleep_for(20ms);
    }
    return -1;
}

// Everything gpsd has sent so far, appended to `buf`; complete lines are taken out.
std::vector<std::string> drain(int fd, std::string& buf)
{
    char chunk[8192];
    for (;;) {
        const ssize_t n = ::recv(fd, chunk, sizeof chunk, MSG_DONTWAIT);
        if (n <= 0) {
            break;
        }
        buf.append(chunk, static_cast<std::size_t>(n));
    }
    std::vector<std::string> lines;
    for (auto nl = buf.find('\n'); nl != std::string::npos; nl = buf.find('\n')) {
        lines.push_back(buf.substr(0, nl));
        buf.erase(0, nl + 1);
    }
    return lines;
}

// Seconds since 12:00:00 of an ISO-8601 time "2024-06-01T12:MM:SS.sssZ" on the test's date.
double seconds_after_noon(const std::string& iso)
{
    EXPECT_EQ(iso.substr(0, 11), "2024-06-01T") << iso;
    const double h = std::stod(iso.substr(11, 2)), m = std::stod(iso.substr(14, 2));
    const double s = std::stod(iso.substr(17));
    return (h - 12.0) * 3600.0 + m * 60.0 + s;
}

} // namespace

TEST(GpsdFeed, GpsdReportsTheSimulatedTruth)
{
    if (::access(gpsd_path, X_OK) != 0) {
        GTEST_SKIP() << gpsd_path << " is not installed (Debian package gpsd)";
    }
    harbour::nmea_out::output out("tcp://127.0.0.1:0");
    const auto gpsd_port = free_port();
    // -b: never write to the source; -n: read it with no client yet; -N: stay in the foreground.
    harbour::test::child_process gpsd({gpsd_path, "-N", "-n", "-b", "-S", std::to_string(gpsd_port),
                                          "tcp://127.0.0.1:" + std::to_string(out.port())},
        std::string(HARBOUR_TEST_OUTPUT_DIR) + "/gpsd.log");

    // gpsd opens its source when it starts (-n): wait for it to connect to us.
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (out.clients() == 0 && std::chrono::steady_clock::now() < deadline) {
        out.poll();
        std::this_thread::sleep_for(10ms);
    }
    ASSERT_EQ(out.clients(), 1u) << "gpsd never connected; its log:\n" << gpsd.output();
    const int fd = connect_gpsd(gpsd_port, 10s);
    ASSERT_GE(fd, 0) << "gpsd never listened on " << gpsd_port << "; its log:\n" << gpsd.output();
    struct closer {
        int fd;
        ~closer() { ::close(fd); }
    } close_fd{fd};
    const std::string watch = "?WATCH={\"enable\":true,\"json\":true}\n";
    ASSERT_EQ(
        ::send(fd, watch.data(), watch.size(), MSG_NOSIGNAL), static_cast<ssize_t>(watch.size()));

    // The boat: heading 10°, crabbing so that it moves due north at 3 m/s over ground; the
    // antenna 1.5 m ahead of midship. Heading and track differ, so each is checked for itself.
    nav::receiver_config c;
    c.origin = {57.7, 11.9, 20.0};
    c.epoch = std::chrono::sys_days{std::chrono::year{2024} / 6 / 1} + std::chrono::hours{12};
    c.position_rate_hz = 5.0;
    c.heading_rate_hz = 10.0;
    c.antenna_x_m = 1.5;
    c.heading_talker = "HC";
    nav::simulated_receiver rx(c);
    const double psi = 10.0 * pi / 180.0, speed = 3.0;
    const double u = speed * std::cos(psi), v = -speed * std::sin(psi);

    std::vector<nlohmann::json> reports;
    std::string buf;
    const auto take = [&] {
        for (const auto& l : drain(fd, buf)) {
            const auto j = nlohmann::json::parse(l, nullptr, false);
            if (!j.is_discarded()) {
                reports.push_back(j);
            }
        }
    };
    // 10 s of simulation at 10 Hz, paced at 5× real time so gpsd sees a live stream.
    for (int k = 0; k <= 100; ++k) {
        const double t = 0.1 * k;
        const harbour::dynamics::state s{speed * t, 0.0, psi, u, v, 0.0};
        std::vector<std::string> lines;
        for (auto& l : rx.step(t, s)) {
            lines.push_back(std::move(l.line));
        }
        out.send(lines);
        std::this_thread::sleep_for(20ms);
        take();
    }
    std::this_thread::sleep_for(500ms);
    take();
    EXPECT_EQ(out.stats().clients_dropped_slow, 0u);

    GeographicLib::LocalCartesian truth(c.origin.lat_deg, c.origin.lon_deg, c.origin.alt_m);
    int tpv = 0, att = 0;
    double worst_pos_deg = 0, worst_speed = 0, worst_heading = 0; // what the loop measured
    for (const auto& j : reports) {
        const auto cls = j.value("class", "");
        if (cls == "TPV" && j.value("mode", 0) >= 2 && j.contains("lat") && j.contains("time")) {
            const double t = seconds_after_noon(j["time"].get<std::string>());
            ASSERT_GE(t, -1e-6);
            ASSERT_LE(t, 10.0 + 1e-6);
            // The antenna: midship (3t north) + R(ψ)·(1.5, 0).
            const double north = speed * t + 1.5 * std::cos(psi);
            const double east = 1.5 * std::sin(psi);
            double lat = 0, lon = 0, h = 0;
            truth.Reverse(east, north, 0.0, lat, lon, h);
            EXPECT_NEAR(j["lat"].get<double>(), lat, 1e-7) << j.dump();
            EXPECT_NEAR(j["lon"].get<double>(), lon, 1e-7) << j.dump();
            worst_pos_deg = std::max({worst_pos_deg, std::fabs(j["lat"].get<double>() - lat),
                std::fabs(j["lon"].get<double>() - lon)});
            ASSERT_TRUE(j.contains("speed")) << j.dump();
            EXPECT_NEAR(j["speed"].get<double>(), speed, 0.01) << j.dump();
            worst_speed = std::max(worst_speed, std::fabs(j["speed"].get<double>() - speed));
            ASSERT_TRUE(j.contains("track")) << j.dump();
            const double track = j["track"].get<double>();
            EXPECT_NEAR(std::min(track, 360.0 - track), 0.0, 0.01) << j.dump();
            ++tpv;
        } else if (cls == "ATT" && j.contains("heading")) {
            EXPECT_NEAR(j["heading"].get<double>(), 10.0, 0.01) << j.dump();
            worst_heading = std::max(worst_heading, std::fabs(j["heading"].get<double>() - 10.0));
            ++att;
        }
    }
    // 51 position samples went out; gpsd reports one TPV per cycle after it has locked on.
    EXPECT_GE(tpv, 30) << "gpsd's log:\n" << gpsd.output();
    EXPECT_GE(att, 30) << "gpsd's log:\n" << gpsd.output();
    std::printf("gpsd reported %d TPV and %d ATT; worst |lat/lon| %.2e deg, |speed| %.4f m/s, "
                "|heading| %.4f deg\n",
        tpv, att, worst_pos_deg, worst_speed, worst_heading);
}
