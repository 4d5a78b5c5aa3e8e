// harbour-nav as a process on loopback, one DDS domain per case (160–179): the real receiver logs
// replayed from file and through gpsd (gpsfake) must come out as ShipStates whose latitude,
// longitude, x, y and heading are the logs' last ones (computed here without harbour's NMEA
// reader, local frame or estimator); a TCP feed that falls silent in a run must cost the pose
// within stale-after + 1/rate and have harbour-controller answer rpm 0, and be one lost/back pair.

#include "constant_model.hpp"
#include "gps_tools.hpp"
#include "harbour/ann/features.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/nav/measurement.hpp"
#include "harbour/nmea/writer.hpp"
#include "harbour/nmea_out/nmea_out.hpp"
#include "recording_harness.hpp"
#include "test_process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <GeographicLib/LocalCartesian.hpp>
#include <arpa/inet.h>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <netinet/in.h>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace ann = harbour::ann;
namespace dds = harbour::dds;
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using steady = std::chrono::steady_clock;

namespace {

const std::string logs_dir = HARBOUR_NAV_LOGS;
const harbour::test::suite_files suite(HARBOUR_TEST_OUT_DIR);
constexpr double pi = std::numbers::pi;

// --- an NMEA reading of the logs of its own ---------------------------------------------------

std::vector<std::string> fields_of(const std::string& body)
{
    std::vector<std::string> f;
    std::string cur;
    for (char c : body) {
        if (c == ',') {
            f.push_back(cur);
            cur.clear();
        } else {
            cur.push_back(c);
        }
    }
    f.push_back(cur);
    return f;
}

// The fields of a sentence with a good checksum (the address first), or nothing.
std::optional<std::vector<std::string>> checked_fields(std::string line)
{
    while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) {
        line.pop_back();
    }
    const auto star = line.rfind('*');
    if (line.size() < 4 || line[0] != '$' || star == std::string::npos || star + 3 != line.size()
        || line.size() > 80) {
        return std::nullopt;
    }
    unsigned x = 0;
    for (std::size_t i = 1; i < star; ++i) {
        x ^= static_cast<unsigned char>(line[i]);
    }
    if (std::strtoul(line.substr(star + 1).c_str(), nullptr, 16) != x) {
        return std::nullopt;
    }
    return fields_of(line.substr(1, star - 1));
}

// ddmm.mmm + hemisphere → degrees.
std::optional<double> angle(const std::string& v, const std::string& hemi, int degree_digits)
{
    if (v.size() < static_cast<std::size_t>(degree_digits) + 2 || hemi.size() != 1) {
        return std::nullopt;
    }
    const double d = std::stod(v.substr(0, static_cast<std::size_t>(degree_digits)));
    const double m = std::stod(v.substr(static_cast<std::size_t>(degree_digits)));
    const double a = d + m / 60.0;
    return hemi == "S" || hemi == "W" ? -a : a;
}

std::optional<double> number(const std::string& v)
{
    if (v.empty()) {
        return std::nullopt;
    }
    return std::stod(v);
}

struct log_truth {
    std::optional<std::pair<double, double>> first_fix, last_fix; // lat, lon (deg)
    std::optional<double> last_heading_deg; // true
    std::size_t fixes = 0, headings = 0;
};

log_truth read_log(const std::string& path)
{
    log_truth t;
    std::ifstream in(path);
    std::string line;
    std::optional<double> variation; // deg, east positive
    const auto fix = [&](std::optional<double> lat, std::optional<double> lon) {
        if (lat && lon) {
            if (!t.first_fix) {
                t.first_fix = {*lat, *lon};
            }
            t.last_fix = {*lat, *lon};
            ++t.fixes;
        }
    };
    const auto head = [&](double deg) {
        t.last_heading_deg = std::fmod(std::fmod(deg, 360.0) + 360.0, 360.0);
        ++t.headings;
    };
    while (std::getline(in, line)) {
        const auto f = checked_fields(line);
        if (!f || (*f)[0].size() < 3) {
            continue;
        }
        const std::string& addr = (*f)[0];
        const std::string type = addr == "PASHR" ? addr : addr.substr(addr.size() - 3);
        const auto at = [&](std::size_t i) { return i < f->size() ? (*f)[i] : std::string(); };
        if (type == "RMC") {
            const bool mode_ok = at(12).empty() || at(12)[0] != 'N';
            if (auto v = number(at(10))) {
                variation = at(11) == "W" ? -*v : *v;
            }
            if (at(2) == "A" && mode_ok) {
                fix(angle(at(3), at(4), 2), angle(at(5), at(6), 3));
            }
        } else if (type == "GGA") {
            if (number(at(6)).value_or(0) > 0) {
                fix(angle(at(2), at(3), 2), angle(at(4), at(5), 3));
            }
        } else if (type == "GLL") {
            const bool mode_ok = at(7).empty() || at(7)[0] != 'N';
            if (at(6) == "A" && mode_ok) {
                fix(angle(at(1), at(2), 2), angle(at(3), at(4), 3));
            }
        } else if (type == "HDT") {
            if (auto h = number(at(1))) {
                head(*h);
            }
        } else if (type == "HDG") {
            auto sensor = number(at(1));
            double dev = number(at(2)).value_or(0.0);
            if (at(3) == "W") {
                dev = -dev;
            }
            if (auto v = number(at(4))) {
                variation = at(5) == "W" ? -*v : *v;
            }
            if (sensor && variation) {
                head(*sensor + dev + *variation);
            }
        } else if (type == "HDM") {
            if (auto m = number(at(1)); m && variation) {
                head(*m + *variation);
            }
        } else if (type == "PASHR") {
            if (auto h = number(at(2)); h && at(3) == "T") {
                head(*h);
            }
        }
    }
    return t;
}

std::vector<std::string> log_files()
{
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(logs_dir)) {
        if (e.path().extension() == ".log") {
            out.push_back(e.path().string());
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::string origin_flag(const std::pair<double, double>& p)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9f,%.9f", p.first, p.second);
    return buf;
}

double angle_diff_deg(double a_deg, double b_deg)
{
    return std::abs(std::remainder(a_deg - b_deg, 360.0));
}

using harbour::test::free_loopback_port;
using harbour::test::gpsfake;

// The last TPV with a position in a gpsd golden file.
std::optional<std::pair<double, double>> golden_last_fix(const std::string& path)
{
    std::ifstream in(path);
    std::string line;
    std::optional<std::pair<double, double>> last;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] != '{') {
            continue;
        }
        const auto j = nlohmann::json::parse(line, nullptr, false);
        if (!j.is_discarded() && j.value("class", "") == "TPV" && j.contains("lat")
            && j.contains("lon")) {
            last = {j["lat"].get<double>(), j["lon"].get<double>()};
        }
    }
    return last;
}

// --- the DDS side -------------------------------------------------------------------------------

// The run client's side plus ShipCommand, with the arrival time of every state and command.
class harness : public harbour::test::recording_harness {
public:
    explicit harness(int domain)
        : recording_harness(domain)
    {
    }

    // The newest state with the GEO bit.
    std::optional<harbour_msg_ShipState> last_geo() const
    {
        for (auto it = all_states().rbegin(); it != all_states().rend(); ++it) {
            if ((it->valid & harbour_msg_STATE_VALID_GEO) != 0) {
                return *it;
            }
        }
        return std::nullopt;
    }
};

bool near_fix(const harbour_msg_ShipState& s, const std::pair<double, double>& f, double tol_deg)
{
    return std::abs(s.lat_deg - f.first) <= tol_deg && std::abs(s.lon_deg - f.second) <= tol_deg;
}

void stop_nav(harbour::test::child_process& nav)
{
    nav.signal(SIGTERM);
    EXPECT_EQ(nav.wait_exit(5s), 0) << nav.output();
    EXPECT_NE(nav.output().find("nav summary: sentences accepted"), std::string::npos)
        << nav.output();
}

} // namespace

// 1. Every log replayed from file as fast as it can be read.
TEST(nav_node, replayed_logs_end_at_their_last_fix_and_heading)
{
    if (!fs::is_directory(logs_dir)) {
        GTEST_SKIP() << "no receiver logs at " << logs_dir;
    }
    int domain = 160;
    for (const auto& log : log_files()) {
        SCOPED_TRACE(log);
        const auto truth = read_log(log);
        ASSERT_TRUE(truth.last_fix) << "no fix in the log";
        const std::string name = fs::path(log).stem().string();
        harness h(domain);
        auto nav = suite.start(HARBOUR_NAV_EXE, "nav_" + name, domain++,
            {"--nmea", "file:" + log + "?rate=0", "--origin", origin_flag(*truth.first_fix),
                "--stale-after", "30"});
        ASSERT_TRUE(nav->wait_output("end of file", 30s)) << nav->output();
        // States go out at 10 Hz: after the end of the file, every one is the end state.
        ASSERT_TRUE(h.pump_until(
            [&] {
                const auto g = h.last_geo();
                return g && near_fix(*g, *truth.last_fix, 1e-9);
            },
            10s))
            << nav->output();
        h.pump_until([] { return false; }, 300ms);
        const auto s = *h.last_geo();
        EXPECT_NEAR(s.lat_deg, truth.last_fix->first, 1e-9);
        EXPECT_NEAR(s.lon_deg, truth.last_fix->second, 1e-9);
        EXPECT_EQ(s.source, harbour_msg_SOURCE_REPLAY);
        EXPECT_EQ(s.run_id, 0u);
        EXPECT_NEAR(s.datum_lat_deg, truth.first_fix->first, 1e-9);
        EXPECT_NEAR(s.datum_lon_deg, truth.first_fix->second, 1e-9);
        EXPECT_GT(s.measured_ns, 0);
        // The datum as the flag gave it (9 decimals).
        double lat0 = 0, lon0 = 0;
        ASSERT_EQ(std::sscanf(origin_flag(*truth.first_fix).c_str(), "%lf,%lf", &lat0, &lon0), 2);
        GeographicLib::LocalCartesian frame(lat0, lon0, 0.0);
        double east = 0, north = 0, up = 0;
        frame.Forward(truth.last_fix->first, truth.last_fix->second, 0.0, east, north, up);
        std::string checked = "lat/lon";
        if ((s.valid & harbour_msg_STATE_VALID_POSE) != 0) {
            // No ship file: the antenna is at midship.
            EXPECT_NEAR(s.x, north, 1e-6);
            EXPECT_NEAR(s.y, east, 1e-6);
            checked += ", x/y";
            if (truth.last_heading_deg) {
                EXPECT_LT(angle_diff_deg(s.psi * 180.0 / pi, *truth.last_heading_deg), 1e-6)
                    << "psi " << s.psi * 180.0 / pi << " deg, log " << *truth.last_heading_deg;
                checked += ", heading";
            }
        } else {
            EXPECT_FALSE(truth.last_heading_deg) << "a heading in the log, but no pose";
            EXPECT_EQ(s.x, 0.0);
            EXPECT_EQ(s.psi, 0.0);
        }
        std::printf("%s: %zu fixes, %zu headings; checked %s (x %.2f m, y %.2f m)\n", name.c_str(),
            truth.fixes, truth.headings, checked.c_str(), north, east);
        stop_nav(*nav);
    }
}

// 1b. The four gpsd logs through gpsfake's gpsd: positions from its TPV equal its golden.
TEST(nav_node, gpsd_logs_end_at_the_golden_last_fix)
{
    if (!fs::is_directory(logs_dir) || !fs::exists("/usr/bin/gpsfake")) {
        GTEST_SKIP() << "no receiver logs at " << logs_dir << " or no gpsfake";
    }
    int domain = 170;
    for (const auto& log : log_files()) {
        const std::string name = fs::path(log).filename().string();
        if (name.rfind("gpsd_", 0) != 0) {
            continue;
        }
        SCOPED_TRACE(log);
        const auto golden = golden_last_fix(logs_dir + "/golden-gpsd-3.22/" + name + ".chk");
        ASSERT_TRUE(golden);
        const auto truth = read_log(log);
        const unsigned port = free_loopback_port();
        harness h(domain);
        // 0.05 s per sentence, or less for a long log: the feed takes at most about 12 s.
        std::size_t lines = 0;
        {
            std::ifstream in(log);
            std::string l;
            while (std::getline(in, l)) {
                ++lines;
            }
        }
        const double cycle = std::min(0.05, 12.0 / static_cast<double>(lines));
        gpsfake fake(
            {"-P", std::to_string(port), "-c", std::to_string(cycle), "-1", "-W", "5", log},
            suite.path("gpsfake_" + name + ".log"));
        ASSERT_TRUE(gpsfake::wait_listening(port, 30s)) << "gpsfake's gpsd never listened";
        auto nav = suite.start(HARBOUR_NAV_EXE, "nav_gpsd_" + name, domain++,
            {"--gpsd", "127.0.0.1:" + std::to_string(port), "--origin",
                origin_flag(*truth.first_fix), "--stale-after", "30"});
        // gpsfake feeds the log, waits 5 s and exits (taking gpsd with it).
        EXPECT_TRUE(fake.wait_exit(60s).has_value());
        ASSERT_TRUE(h.pump_until(
            [&] {
                const auto g = h.last_geo();
                return g && near_fix(*g, *golden, 1e-7);
            },
            5s))
            << nav->output();
        const auto s = *h.last_geo();
        EXPECT_NEAR(s.lat_deg, golden->first, 1e-7);
        EXPECT_NEAR(s.lon_deg, golden->second, 1e-7);
        EXPECT_EQ(s.source, harbour_msg_SOURCE_GNSS);
        std::printf("%s through gpsd: last fix %.7f, %.7f (golden %.7f, %.7f)\n", name.c_str(),
            s.lat_deg, s.lon_deg, golden->first, golden->second);
        stop_nav(*nav);
        const auto out = nav->output();
        EXPECT_NE(out.find("gpsd TPV "), std::string::npos);
    }
}

namespace {

// A receiver at 10 Hz on a TCP server of its own: RMC, GGA, HDT, ROT of a boat going north at
// 1 m/s from the datum, heading 0. pause() stops it (the connection stays up), resume() restarts.
class feed {
public:
    explicit feed(const harbour::nav::datum& origin)
        : out_("tcp://127.0.0.1:0")
        , origin_(origin)
        , thread_([this] { loop(); })
    {
    }
    ~feed()
    {
        stop_ = true;
        thread_.join();
    }
    feed(const feed&) = delete;
    feed& operator=(const feed&) = delete;

    unsigned port() const { return out_.port(); }
    // Stops sending; returns when the last sentence went out.
    steady::time_point pause()
    {
        paused_ = true;
        std::lock_guard l(mutex_);
        return last_sent_;
    }
    void resume() { paused_ = false; }

private:
    void loop()
    {
        const auto start = steady::now();
        auto next = start;
        while (!stop_) {
            next += 100ms;
            std::this_thread::sleep_until(next); // the test's own 10 Hz sender
            std::lock_guard l(mutex_);
            out_.poll();
            if (paused_) {
                continue;
            }
            const double t = std::chrono::duration<double>(steady::now() - start).count();
            const auto utc = std::chrono::system_clock::now();
            // 1 m/s north: 1 m is 1/111 km of latitude, closely enough for a feed.
            const double lat = origin_.lat_deg + (1.0 * t) / 111'000.0;
            harbour::nmea::out::rmc r;
            r.utc = utc;
            r.lat_deg = lat;
            r.lon_deg = origin_.lon_deg;
            r.sog_kn = 1.0 / (1852.0 / 3600.0);
            r.cog_deg = 0.0;
            harbour::nmea::out::gga g;
            g.utc = utc;
            g.lat_deg = lat;
            g.lon_deg = origin_.lon_deg;
            harbour::nmea::out::hdt hd;
            hd.heading_deg = 0.0;
            harbour::nmea::out::rot ro;
            const std::vector<std::string> lines{harbour::nmea::out::format_rmc("GP", r),
                harbour::nmea::out::format_gga("GP", g), harbour::nmea::out::format_hdt("HE", hd),
                harbour::nmea::out::format_rot("HE", ro)};
            out_.send(lines);
            last_sent_ = steady::now();
        }
    }

    harbour::nmea_out::output out_;
    harbour::nav::datum origin_;
    std::mutex mutex_;
    std::atomic<bool> stop_{false};
    std::atomic<bool> paused_{false};
    steady::time_point last_sent_{};
    std::thread thread_;
};

using harbour::test::constant_model;

} // namespace

// 2. A TCP feed that goes silent in a run: the pose goes, the controller answers rpm 0, the feed
// comes back, and the nav says so once each way.
TEST(nav_node, silent_feed_costs_the_pose_and_the_controller_answers_rpm_0)
{
    constexpr int domain = 178;
    constexpr double stale_after_s = 1.0, rate_hz = 10.0;
    const harbour::nav::datum origin{34.7175, 135.3325, 0.0};
    feed f(origin);
    const std::string model = suite.path("m.json");
    ann::save_model(constant_model(0.1, 500), model);
    harness h(domain);
    auto nav = suite.start(HARBOUR_NAV_EXE, "nav", domain,
        {"--nmea", "tcp://127.0.0.1:" + std::to_string(f.port()), "--origin", "34.7175,135.3325",
            "--rate", "10", "--stale-after", "1.0"});
    // Its own staleness limit above the nav's: rpm 0 here comes from the pose going invalid.
    auto controller = suite.start(
        HARBOUR_CONTROLLER_EXE, "controller", domain, {"--model", model, "--stale-after", "5"});
    const auto has_pose = [](const harbour_msg_ShipState& s) {
        return (s.valid & harbour_msg_STATE_VALID_POSE) != 0;
    };
    ASSERT_TRUE(h.pump_until(
        [&] { return !h.all_states().empty() && has_pose(h.all_states().back()); }, 10s))
        << nav->output();
    ASSERT_TRUE(controller->wait_output("controller", 5s));
    std::this_thread::sleep_for(500ms); // the controller's readers match the harness's writers
    harbour::test::run_spec r;
    r.mode = harbour_msg_MODE_REALTIME;
    r.commander = "controller";
    r.step_timeout_s = 30;
    h.start(r);
    const auto steered = [&] {
        for (const auto& c : h.commands()) {
            if (c.c.run_id == 1 && c.c.rpm == 500.0) {
                return true;
            }
        }
        return false;
    };
    ASSERT_TRUE(h.pump_until(steered, 10s)) << controller->output() << nav->output();
    ASSERT_TRUE(h.pump_until([&] { return h.all_states().back().run_id == 1; }, 2s));

    const std::size_t states_before = h.all_states().size();
    const std::size_t commands_before = h.commands().size();
    const auto last_sent = f.pause();
    std::optional<std::size_t> invalid;
    ASSERT_TRUE(h.pump_until(
        [&] {
            for (std::size_t i = states_before; i < h.all_states().size(); ++i) {
                if (h.all_states()[i].run_id == 1 && !has_pose(h.all_states()[i])) {
                    invalid = i;
                    return true;
                }
            }
            return false;
        },
        5s))
        << nav->output();
    const auto& bad = h.all_states()[*invalid];
    const double pose_lost_s
        = std::chrono::duration<double>(h.state_times()[*invalid] - last_sent).count();
    std::optional<steady::time_point> rpm0_at;
    ASSERT_TRUE(h.pump_until(
        [&] {
            for (std::size_t i = commands_before; i < h.commands().size(); ++i) {
                const auto& c = h.commands()[i];
                if (c.c.run_id == 1 && c.c.step >= bad.step && c.c.rpm == 0.0) {
                    rpm0_at = c.at;
                    return true;
                }
            }
            return false;
        },
        3s))
        << controller->output();
    const double rpm0_s
        = std::chrono::duration<double>(*rpm0_at - h.state_times()[*invalid]).count();
    std::printf("feed silent: pose lost %.3f s after the last sentence (limit %.2f s), rpm 0 %.3f "
                "s after that\n",
        pose_lost_s, stale_after_s + 1.0 / rate_hz, rpm0_s);
    EXPECT_LE(pose_lost_s, stale_after_s + 1.0 / rate_hz);
    EXPECT_GE(pose_lost_s, stale_after_s - 0.05);
    EXPECT_LT(rpm0_s, 0.5);
    EXPECT_EQ(bad.x, 0.0);
    EXPECT_EQ(bad.psi, 0.0);
    EXPECT_EQ(bad.valid & harbour_msg_STATE_VALID_GEO, 0u);
    EXPECT_TRUE(nav->wait_output("lost: no data", 3s)) << nav->output();

    // Back: the pose returns and the controller steers again.
    const std::size_t states_gap = h.all_states().size();
    f.resume();
    ASSERT_TRUE(h.pump_until(
        [&] {
            for (std::size_t i = states_gap; i < h.all_states().size(); ++i) {
                if (h.all_states()[i].run_id == 1 && has_pose(h.all_states()[i])) {
                    return true;
                }
            }
            return false;
        },
        5s))
        << nav->output();
    const std::size_t commands_gap = h.commands().size();
    ASSERT_TRUE(h.pump_until(
        [&] {
            for (std::size_t i = commands_gap; i < h.commands().size(); ++i) {
                if (h.commands()[i].c.rpm == 500.0) {
                    return true;
                }
            }
            return false;
        },
        3s));
    // Steps of the run count on from 0, one per publication.
    std::int64_t expect = -1;
    for (const auto& s : h.all_states()) {
        if (s.run_id == 1) {
            if (expect >= 0) {
                EXPECT_EQ(s.step, expect);
            }
            expect = s.step + 1;
        }
    }
    h.stop(1);
    ASSERT_TRUE(nav->wait_output("back to run 0", 3s)) << nav->output();
    controller->signal(SIGTERM);
    EXPECT_EQ(controller->wait_exit(5s), 0);
    stop_nav(*nav);
    const auto out = nav->output();
    const auto count = [&](const std::string& needle) {
        std::size_t n = 0;
        for (auto p = out.find(needle); p != std::string::npos; p = out.find(needle, p + 1)) {
            ++n;
        }
        return n;
    };
    EXPECT_EQ(count(": lost: "), 1u) << out;
    EXPECT_EQ(count(": back after "), 1u) << out;
    EXPECT_NE(out.find("outages 1;"), std::string::npos) << out;
}

// 3. The same silence with every flag at its default: the controller's own staleness limit on the
// state's measurement time stops the boat within 0.5 s of the receiver's last sentence, before
// the nav's estimator has given up on the pose.
TEST(nav_node, silent_receiver_gets_rpm_0_within_half_a_second_by_default)
{
    constexpr int domain = 177;
    const harbour::nav::datum origin{34.7175, 135.3325, 0.0};
    feed f(origin);
    const std::string model = suite.path("m_default.json");
    ann::save_model(constant_model(0.1, 500), model);
    harness h(domain);
    auto nav = suite.start(HARBOUR_NAV_EXE, "nav_default", domain,
        {"--nmea", "tcp://127.0.0.1:" + std::to_string(f.port()), "--origin", "34.7175,135.3325"});
    auto controller
        = suite.start(HARBOUR_CONTROLLER_EXE, "controller_default", domain, {"--model", model});
    ASSERT_TRUE(h.pump_until(
        [&] {
            return !h.all_states().empty()
                && (h.all_states().back().valid & harbour_msg_STATE_VALID_POSE) != 0;
        },
        10s))
        << nav->output();
    ASSERT_TRUE(controller->wait_output("controller", 5s));
    std::this_thread::sleep_for(500ms); // the controller's readers match the harness's writers
    harbour::test::run_spec r;
    r.mode = harbour_msg_MODE_REALTIME;
    r.commander = "controller";
    r.step_timeout_s = 30;
    h.start(r);
    ASSERT_TRUE(h.pump_until(
        [&] {
            for (const auto& c : h.commands()) {
                if (c.c.run_id == 1 && c.c.rpm == 500.0) {
                    return true;
                }
            }
            return false;
        },
        10s))
        << controller->output() << nav->output();
    const std::size_t commands_before = h.commands().size();
    const auto last_sent = f.pause();
    std::optional<steady::time_point> rpm0_at;
    ASSERT_TRUE(h.pump_until(
        [&] {
            for (std::size_t i = commands_before; i < h.commands().size(); ++i) {
                const auto& c = h.commands()[i];
                if (c.c.run_id == 1 && c.c.rpm == 0.0) {
                    rpm0_at = c.at;
                    return true;
                }
            }
            return false;
        },
        3s))
        << controller->output();
    const double rpm0_s = std::chrono::duration<double>(*rpm0_at - last_sent).count();
    std::printf("receiver silent: rpm 0 %.3f s after its last sentence (defaults)\n", rpm0_s);
    EXPECT_LT(rpm0_s, 0.5);
    EXPECT_GT(rpm0_s, 0.2) << "not before the state could be stale";
    f.resume();
    stop_nav(*nav);
    controller->signal(SIGTERM);
    EXPECT_EQ(controller->wait_exit(5s), 0);
    EXPECT_NE(controller->output().find("old (> 0.30 s): rpm 0"), std::string::npos)
        << controller->output();
}
