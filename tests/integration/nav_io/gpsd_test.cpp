// gpsd_client against gpsd 3.22 started by gpsfake, fed the Saab R4 log: TPV fixes equal gpsd's
// golden output, the NMEA pass-through carries the log's sentences, the watchdog reports the
// silence after the log ends once, and gpsd's exit is one outage.

#include "gps_tools.hpp"
#include "harbour/nav_io/gpsd_client.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <netinet/in.h>
#include <optional>
#include <sstream>
#include <string>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace nav_io = harbour::nav_io;
using namespace std::chrono_literals;

namespace {

const std::string logs = HARBOUR_NAV_LOGS;

using gpsfake_process = harbour::test::gpsfake;
using harbour::test::gpsfake_exe;

struct golden_tpv {
    double time_s = 0.0;
    double lat = 0.0, lon = 0.0;
    std::optional<double> speed;
};

double iso_to_unix(const std::string& iso)
{
    std::tm tm{};
    double frac = 0.0;
    int y = 0, mo = 0, d = 0, h = 0, mi = 0;
    double s = 0.0;
    if (std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%lfZ", &y, &mo, &d, &h, &mi, &s) != 6) {
        return NAN;
    }
    tm.tm_year = y - 1900;
    tm.tm_mon = mo - 1;
    tm.tm_mday = d;
    tm.tm_hour = h;
    tm.tm_min = mi;
    tm.tm_sec = static_cast<int>(s);
    frac = s - tm.tm_sec;
    return static_cast<double>(::timegm(&tm)) + frac;
}

std::vector<golden_tpv> golden_fixes(const std::string& path)
{
    std::ifstream in(path);
    std::vector<golden_tpv> out;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] != '{') {
            continue;
        }
        const auto j = nlohmann::json::parse(line, nullptr, false);
        if (j.is_discarded() || j.value("class", "") != "TPV" || !j.contains("lat")) {
            continue;
        }
        golden_tpv g;
        g.time_s = iso_to_unix(j.value("time", ""));
        g.lat = j["lat"].get<double>();
        g.lon = j["lon"].get<double>();
        if (j.contains("speed")) {
            g.speed = j["speed"].get<double>();
        }
        out.push_back(g);
    }
    return out;
}

std::string read_all(const std::string& path)
{
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

struct received {
    std::mutex mutex;
    std::condition_variable changed;
    std::vector<nav_io::gpsd_tpv> tpvs;
    std::vector<std::string> nmea;
    std::vector<nav_io::source_status> statuses;

    std::size_t count(nav_io::source_event e)
    {
        std::size_t n = 0;
        for (const auto& s : statuses) {
            n += s.event == e ? 1 : 0;
        }
        return n;
    }
};

} // namespace

TEST(GpsdClient, FixesFromARealGpsdMatchItsGoldenAndTheSilenceAfterTheLogIsReportedOnce)
{
    const std::string log = logs + "/gpsd_saab-r4.log";
    const std::string chk = logs + "/golden-gpsd-3.22/gpsd_saab-r4.log.chk";
    if (!std::filesystem::exists(log) || !std::filesystem::exists(chk)) {
        GTEST_SKIP() << "the receiver logs are not at " << logs;
    }
    if (!std::filesystem::exists(gpsfake_exe)) {
        GTEST_SKIP() << "gpsfake is not installed (Debian package gpsd-clients)";
    }
    const auto golden = golden_fixes(chk);
    ASSERT_GE(golden.size(), 12u);

    received got;
    nav_io::gpsd_callbacks cb;
    cb.on_tpv = [&](const nav_io::gpsd_tpv& t) {
        std::lock_guard lock(got.mutex);
        got.tpvs.push_back(t);
        got.changed.notify_all();
    };
    cb.on_nmea = [&](std::string_view line, harbour::nav::wall_time) {
        std::lock_guard lock(got.mutex);
        got.nmea.emplace_back(line);
    };
    cb.on_status = [&](const nav_io::source_status& s) {
        std::lock_guard lock(got.mutex);
        got.statuses.push_back(s);
        got.changed.notify_all();
    };
    nav_io::gpsd_options o;
    // gpsfake feeds the log as soon as gpsd has the device: connect within ~0.1 s of gpsd
    // listening, so that few of the first sentences pass before the watch begins.
    o.backoff_initial = 50ms;
    o.backoff_max = 100ms;

    const unsigned port = harbour::test::free_loopback_port();
    const std::string out_path = ::testing::TempDir() + "gpsfake_saab.log";
    // -1 once, -c 0.05 s per sentence (about 5 s for the log), then -W 5 s and exit 1.
    gpsfake_process fake(
        {"-P", std::to_string(port), "-c", "0.05", "-1", "-W", "5", log}, out_path);
    nav_io::gpsd_client client(nav_io::tcp_url{"127.0.0.1", port}, cb, o);
    client.start();

    const auto exit_status = fake.wait_exit(40s);
    ASSERT_TRUE(exit_status.has_value()) << read_all(out_path);
    EXPECT_EQ(*exit_status, 1) << "gpsfake ends a -W run with 1:\n" << read_all(out_path);
    {
        std::unique_lock lock(got.mutex);
        got.changed.wait_for(lock, 5s, [&] { return got.count(nav_io::source_event::lost) >= 1; });
    }
    std::this_thread::sleep_for(300ms); // retries against the closed port stay silent
    client.stop();

    std::lock_guard lock(got.mutex);
    std::string statuses;
    for (const auto& s : got.statuses) {
        statuses += std::string(nav_io::to_string(s.event)) + " | " + s.message + "\n";
    }
    EXPECT_EQ(got.count(nav_io::source_event::connected), 1u) << statuses;
    EXPECT_EQ(got.count(nav_io::source_event::stale), 1u) << statuses;
    // The client may start before gpsd listens (one outage before `connected`); gpsd's exit at
    // the end is one more, whatever the retries after it.
    std::size_t lost_after_connected = 0;
    bool connected = false;
    for (const auto& s : got.statuses) {
        connected = connected || s.event == nav_io::source_event::connected;
        lost_after_connected += connected && s.event == nav_io::source_event::lost ? 1 : 0;
    }
    EXPECT_EQ(lost_after_connected, 1u) << statuses;
    EXPECT_LE(got.count(nav_io::source_event::lost), 2u) << statuses;
    EXPECT_NE(statuses.find("gpsd: no fix for 2 s"), std::string::npos) << statuses;

    // Every fix equals gpsd's golden one of the same time of fix (gpsd moves the 2011 dates by
    // 1024 weeks, in both).
    std::size_t matched = 0;
    bool differential = false;
    for (const auto& t : got.tpvs) {
        if (!t.position) {
            continue;
        }
        ASSERT_TRUE(t.fix_time_s.has_value());
        bool found = false;
        for (const auto& g : golden) {
            if (std::abs(g.time_s - *t.fix_time_s) < 1e-3
                && std::abs(g.lat - t.position->lat_deg) <= 1e-7
                && std::abs(g.lon - t.position->lon_deg) <= 1e-7) {
                found = true;
                if (g.speed && t.velocity) {
                    EXPECT_NEAR(t.velocity->sog_mps, *g.speed, 1e-3);
                }
            }
        }
        EXPECT_TRUE(found) << "fix at " << std::fixed << *t.fix_time_s << ": "
                           << t.position->lat_deg << ", " << t.position->lon_deg
                           << " is not in the golden";
        matched += found ? 1 : 0;
        differential = differential || t.position->quality == 2;
        EXPECT_LE(t.received, harbour::nav::wall_clock::now());
    }
    // The log has 12 seconds of fixes; the first one or two may pass before the watch begins.
    EXPECT_GE(matched, 9u) << got.tpvs.size() << " TPVs";
    ::testing::Test::RecordProperty("fixes_matched", static_cast<int>(matched));
    std::printf("%zu fixes matched gpsd's golden, %zu NMEA lines passed through\n", matched,
        got.nmea.size());
    EXPECT_TRUE(differential) << "the log's GGA says DGPS (quality 2)";

    // The pass-through carries the log's sentences verbatim.
    const std::string log_text = read_all(log);
    std::size_t rmc = 0;
    std::size_t he = 0;
    for (const auto& l : got.nmea) {
        EXPECT_NE(log_text.find(l), std::string::npos) << l;
        rmc += l.rfind("$GPRMC", 0) == 0 ? 1 : 0;
        he += l.rfind("$HE", 0) == 0 ? 1 : 0;
    }
    EXPECT_GE(rmc, 9u);
    // gpsd 3.22 drops the HE (gyro) talker before its pass-through too: HEHDT and HEROT never
    // reach a watcher (docs/navigation.md, Sources). A gpsd that passes them fails here.
    EXPECT_EQ(he, 0u);
}
