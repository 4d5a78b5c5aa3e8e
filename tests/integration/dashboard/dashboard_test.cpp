// harbour-dashboard with the real plant on loopback: a WebSocket client plays the page, the
// test's own DDS participant watches what reached the plant (states and commands on the
// domain, not the page's messages). One DDS domain per case (200–201).

#include "cli_harness.hpp"
#include "cli_run.hpp"
#include "constant_model.hpp"
#include "gps_tools.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/dynamics/model.hpp"
#include "test_process.hpp"
#include "ws_client.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

namespace {

using namespace std::chrono_literals;
using json = nlohmann::json;
namespace dds = harbour::dds;
using harbour::test::ws_client;

const harbour::test::suite_files suite(HARBOUR_TEST_OUT_DIR);

constexpr double rad_per_deg = 0.017453292519943295;

json parse(const std::string& s)
{
    return json::parse(s, nullptr, false);
}

std::function<bool(const std::string&)> of_type(const std::string& type)
{
    return [type](const std::string& s) {
        const auto m = parse(s);
        return m.is_object() && m.value("type", "") == type;
    };
}

// A page directory of its own, so that the test does not depend on the real page.
std::string test_www()
{
    const std::string dir = suite.path("www");
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "/index.html") << "<!doctype html><title>harbour test page</title>\n";
    return dir;
}

// Connects once the server listens (it binds before it joins the run loop).
std::unique_ptr<ws_client> connect(unsigned short port)
{
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    for (;;) {
        try {
            return std::make_unique<ws_client>(port);
        } catch (const std::exception&) {
            if (std::chrono::steady_clock::now() > deadline) {
                throw;
            }
            std::this_thread::sleep_for(50ms);
        }
    }
}

// The test's view of the domain.
struct watcher {
    dds::participant pp;
    dds::topic<harbour_msg_ShipState> t_state{pp};
    dds::topic<harbour_msg_ShipCommand> t_command{pp};
    dds::reader<harbour_msg_ShipState> r_state{pp, t_state, dds::qos::state_stream()};
    dds::reader<harbour_msg_ShipCommand> r_command{pp, t_command, dds::qos::state_stream()};
    std::vector<harbour_msg_ShipState> states;
    std::vector<harbour_msg_ShipCommand> commands;

    explicit watcher(int domain)
        : pp(domain)
    {
    }

    void poll()
    {
        r_state.take(states);
        r_command.take(commands);
    }

    // Polls for `d`.
    void collect(std::chrono::milliseconds d)
    {
        const auto until = std::chrono::steady_clock::now() + d;
        while (std::chrono::steady_clock::now() < until) {
            poll();
            std::this_thread::sleep_for(10ms);
        }
        poll();
    }
};

std::size_t count_type(
    const std::vector<std::string>& frames, std::size_t from, const std::string& type)
{
    std::size_t n = 0;
    for (std::size_t i = from; i < frames.size(); ++i) {
        n += of_type(type)(frames[i]) ? 1 : 0;
    }
    return n;
}

TEST(dashboard, page_steers_the_plant_with_dead_man_and_refuses_bad_input)
{
    constexpr int domain = 200;
    const unsigned port = harbour::test::free_loopback_port();
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    auto dash = suite.start(HARBOUR_DASHBOARD_EXE, "dashboard", domain,
        {"--http", "127.0.0.1:" + std::to_string(port), "--www", test_www()});
    watcher w(domain);

    auto page = connect(static_cast<unsigned short>(port));
    const auto hello = page->wait_for(of_type("hello"), 5s);
    ASSERT_TRUE(hello) << dash->output();
    const auto h = parse(*hello);
    EXPECT_EQ(h["vessels"], json::array({"boat1"}));
    EXPECT_NEAR(h["ship"]["length_m"].get<double>(), 9.45, 1e-9);
    EXPECT_GT(h["ship"]["beam_m"].get<double>(), 0.0);

    auto second = connect(static_cast<unsigned short>(port));
    ASSERT_TRUE(second->wait_for(of_type("hello"), 5s));

    // Start: states flow to the page, at most 20 per second per vessel.
    page->send(R"({"type":"start","vessel":"boat1","x":0,"y":0,"psi":0,"condition":"calm"})");
    ASSERT_TRUE(page->wait_for(of_type("state"), 10s)) << dash->output() << plant->output();
    const std::size_t from = page->received().size();
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(3s);
    const double span
        = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t pushed = count_type(page->received(), from, "state");
    const double rate = static_cast<double>(pushed) / span;
    std::printf("state messages: %zu in %.2f s = %.1f Hz\n", pushed, span, rate);
    EXPECT_LE(rate, 20.5);
    EXPECT_GE(rate, 5.0); // the real-time plant's 10 Hz, coalesced to ≤ 20 Hz
    const auto first_state = parse(*page->wait_for(of_type("state"), 1s, from));
    for (const char* key :
        {"run_id", "step", "t", "x", "y", "psi", "u", "v", "r", "valid", "source", "age_s"}) {
        EXPECT_TRUE(first_state.contains(key)) << key;
    }
    EXPECT_EQ(first_state["source"], "simulation");

    // Manual rudder 20°, 600 rpm, sent like a page's sliders (every 0.2 s) for 8 s: the plant's
    // yaw rate grows, and the second page is told the server's command.
    w.collect(200ms);
    ASSERT_FALSE(w.states.empty());
    const double r_before = w.states.back().r;
    const double rudder = 20.0 * rad_per_deg;
    const std::string manual
        = json{{"type", "manual"}, {"vessel", "boat1"}, {"rudder", rudder}, {"rpm", 600}}.dump();
    const std::size_t second_from = second->received().size();
    for (int i = 0; i < 150; ++i) {
        page->send(manual);
        w.collect(200ms);
    }
    const double r_after = w.states.back().r;
    std::printf("yaw rate before %.4f rad/s, after 30 s of rudder 20 deg at 600 rpm %.4f rad/s\n",
        r_before, r_after);
    // A positive rudder turns the bow to port: r < 0.
    EXPECT_LT(r_after, r_before - 0.01);
    // The same command integrated here from the step the plant first applied it (the boat was at
    // rest before, rpm 0): the plant's yaw rate at the last state within 2 %.
    {
        const auto run = w.states.back().run_id;
        std::map<long long, harbour_msg_ShipState> by_step;
        for (const auto& st : w.states) {
            if (st.run_id == run) {
                by_step[st.step] = st;
            }
        }
        long long k0 = -1;
        for (const auto& [k, st] : by_step) {
            if (st.u > 0.0) {
                k0 = k - 1; // state k moved: the command was applied over [k−1, k]
                break;
            }
        }
        ASSERT_GE(k0, 0);
        const auto& last = by_step.rbegin()->second;
        harbour::dynamics::plant_model model{harbour::dynamics::ship_params{}};
        harbour::dynamics::state s{};
        for (long long k = k0; k < last.step; ++k) {
            s = model.step(s, {rudder, 600.0}, {}, 0.1, 10);
        }
        std::printf("yaw rate after %.1f s of the manual command: plant %.5f rad/s, the model "
                    "alone %.5f rad/s (%+.2f %%)\n",
            0.1 * static_cast<double>(last.step - k0), last.r, s.r, 100.0 * (last.r / s.r - 1.0));
        EXPECT_NEAR(last.r, s.r, 0.02 * std::abs(s.r));
    }
    const auto seen = second->wait_for(
        [&](const std::string& s) {
            const auto m = parse(s);
            return of_type("manual")(s) && m.value("active", false)
                && std::abs(m.value("rudder", 0.0) - rudder) < 1e-9
                && std::abs(m.value("rpm", 0.0) - 600.0) < 1e-9;
        },
        2s, second_from);
    EXPECT_TRUE(seen) << "the second page never saw the manual command";
    bool manual_on_dds = false;
    for (const auto& c : w.commands) {
        manual_on_dds |= c.source == harbour_msg_COMMANDER_MANUAL && std::abs(c.rpm - 600.0) < 1e-9
            && std::abs(c.rudder - rudder) < 1e-9;
    }
    EXPECT_TRUE(manual_on_dds);
    EXPECT_TRUE(page->wait_for(
        [&](const std::string& s) {
            const auto m = parse(s);
            return of_type("command")(s) && m.value("source", "") == "manual"
                && !m.value("shadow", true) && std::abs(m.value("rpm", 0.0) - 600.0) < 1e-9;
        },
        1s, from))
        << "the page was not shown the manual command";

    // Dead-man: no manual message for 1 s → rpm 0 commanded on DDS, rudder held.
    w.commands.clear();
    w.collect(2000ms);
    std::size_t zero_count = 0;
    for (const auto& c : w.commands) {
        if (c.source == harbour_msg_COMMANDER_MANUAL && c.rpm == 0.0) {
            ++zero_count;
            EXPECT_NEAR(c.rudder, rudder, 1e-9) << "the rudder is held";
        }
    }
    std::printf("after letting go: %zu commands in 2 s, %zu of them rpm 0\n", w.commands.size(),
        zero_count);
    ASSERT_FALSE(w.commands.empty());
    EXPECT_EQ(w.commands.back().rpm, 0.0);
    EXPECT_GE(zero_count, 5u); // 10 Hz for the last second at least
    EXPECT_TRUE(page->wait_for(
        [](const std::string& s) {
            const auto m = parse(s);
            return of_type("manual")(s) && !m.value("active", true);
        },
        1s, from));
    EXPECT_NE(dash->output().find("no manual input"), std::string::npos);

    // Bad input: refused with an error to that page, counted, the server stays up.
    std::size_t before = page->received().size();
    int expected_refused = 0;
    for (const std::string& bad :
        {std::string(R"({"type":"manual","vessel":"boat1","rudder":NaN,"rpm":600})"),
            std::string("{not json"),
            std::string(R"({"type":"manual","vessel":"boat1","rudder":1.5,"rpm":600})"),
            std::string(R"({"type":"manual","vessel":"boat1","rudder":0.1,"rpm":1e9})"),
            std::string(R"({"type":"manual","vessel":"boat1","rudder":"x","rpm":600})"),
            std::string(R"({"type":"fly"})"), std::string(R"([1,2])"),
            R"({"type":"manual","vessel":"boat1","pad":")" + std::string(8192, 'a') + "\"}"}) {
        page->send(bad);
        ++expected_refused;
        const auto err = page->wait_for(of_type("error"), 3s, before);
        ASSERT_TRUE(err) << "no error for " << bad.substr(0, 80);
        const auto e = parse(*err);
        EXPECT_EQ(e["refused"].get<int>(), expected_refused) << e.dump();
        std::printf("refused: %s\n", e["what"].get<std::string>().c_str());
        before = page->received().size();
    }
    EXPECT_TRUE(page->open());
    auto third = connect(static_cast<unsigned short>(port));
    EXPECT_TRUE(third->wait_for(of_type("hello"), 5s)) << "the server no longer answers";
    EXPECT_TRUE(page->wait_for(of_type("state"), 2s, before)) << "states stopped";

    // Stop: the run ends STOPPED, seen by the page.
    page->send(R"({"type":"stop","vessel":"boat1"})");
    EXPECT_TRUE(page->wait_for(
        [](const std::string& s) {
            const auto m = parse(s);
            return of_type("event")(s) && m.value("kind", "") == "STOPPED";
        },
        5s, before));

    dash->signal(SIGTERM);
    EXPECT_EQ(dash->wait_exit(5s), 0);
    EXPECT_NE(dash->output().find("refused 8"), std::string::npos) << dash->output();
}

// harbour-controller --shadow: its commands go to the shadow topic (and to the page, shadow:
// true), the plant ignores them; handed the boat ("ann"), the dashboard relays them as the real
// ShipCommand and the plant obeys.
TEST(dashboard, shadow_controller_is_shown_not_obeyed_until_handed_the_boat)
{
    constexpr int domain = 201;
    const unsigned port = harbour::test::free_loopback_port();
    const std::string model = suite.path("constant.json");
    constexpr double ann_rudder = 0.2; // rad
    constexpr double ann_rpm = 900.0; // rev/min
    harbour::ann::save_model(harbour::test::constant_model(ann_rudder, ann_rpm), model);
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    auto controller
        = suite.start(HARBOUR_CONTROLLER_EXE, "controller", domain, {"--model", model, "--shadow"});
    auto pilot = suite.start(HARBOUR_PILOT_EXE, "pilot", domain, {"--shadow"});
    auto dash = suite.start(HARBOUR_DASHBOARD_EXE, "dashboard", domain,
        {"--http", "127.0.0.1:" + std::to_string(port), "--www", test_www()});
    watcher w(domain);
    dds::topic<harbour_msg_ShipCommand> t_shadow(w.pp, dds::shadow_command_topic_name);
    dds::reader<harbour_msg_ShipCommand> r_shadow(w.pp, t_shadow, dds::qos::state_stream());
    dds::topic<harbour_msg_RunEvent> t_event(w.pp);
    dds::reader<harbour_msg_RunEvent> r_event(w.pp, t_event, dds::qos::events());

    auto page = connect(static_cast<unsigned short>(port));
    ASSERT_TRUE(page->wait_for(of_type("hello"), 5s)) << dash->output();
    ASSERT_TRUE(controller->wait_output("in shadow", 10s)) << controller->output();
    ASSERT_TRUE(pilot->wait_output("in shadow", 10s)) << pilot->output();
    page->send(R"({"type":"start","vessel":"boat1","x":0,"y":0,"psi":0,"condition":"calm"})");
    ASSERT_TRUE(page->wait_for(of_type("state"), 10s)) << dash->output() << plant->output();

    // Manual mode, sliders untouched: the dashboard commands rpm 0; the shadow says 900 rpm.
    w.collect(3s);
    std::vector<harbour_msg_ShipCommand> shadow;
    r_shadow.take(shadow);
    ASSERT_FALSE(shadow.empty()) << controller->output();
    std::size_t from_pilot = 0;
    for (const auto& c : shadow) {
        if (c.source == harbour_msg_COMMANDER_PILOT) {
            ++from_pilot;
            continue;
        }
        EXPECT_EQ(c.source, harbour_msg_COMMANDER_ANN);
        EXPECT_NEAR(c.rudder, ann_rudder, 1e-9);
        EXPECT_NEAR(c.rpm, ann_rpm, 1e-6);
    }
    EXPECT_GT(from_pilot, 10u) << pilot->output();
    for (const auto& c : w.commands) {
        EXPECT_EQ(c.source, harbour_msg_COMMANDER_MANUAL) << "a shadow command on ShipCommand";
    }
    ASSERT_FALSE(w.states.empty());
    const double u_ignored = w.states.back().u;
    std::printf("shadow commands in 3 s: %zu; surge with the shadow ignored %.4f m/s\n",
        shadow.size(), u_ignored);
    EXPECT_LT(std::abs(u_ignored), 1e-6) << "the plant obeyed the shadow";
    EXPECT_TRUE(page->wait_for(
        [](const std::string& s) {
            const auto m = parse(s);
            return of_type("command")(s) && m.value("shadow", false)
                && m.value("source", "") == "ann";
        },
        2s));
    std::vector<harbour_msg_RunEvent> events;
    r_event.take(events);
    for (const auto& e : events) {
        EXPECT_STRNE(e.origin, "controller") << "a shadow raised " << e.reason;
        EXPECT_STRNE(e.origin, "pilot") << "a shadow raised " << e.reason;
    }

    // Handed to the ANN: the dashboard relays the shadow command, the plant speeds up.
    page->send(R"({"type":"takeover","vessel":"boat1","mode":"ann"})");
    w.commands.clear();
    w.collect(4s);
    std::size_t relayed = 0;
    for (const auto& c : w.commands) {
        relayed += c.source == harbour_msg_COMMANDER_ANN && std::abs(c.rpm - ann_rpm) < 1e-6;
    }
    const double u_obeyed = w.states.back().u;
    std::printf("relayed ANN commands in 4 s: %zu; surge %.3f m/s\n", relayed, u_obeyed);
    EXPECT_GE(relayed, 20u);
    EXPECT_GT(u_obeyed, 0.1); // from rest: about 0.29 m/s after 4 s at 900 rpm

    // Handed to the pilot: its shadow commands become the real ones, the ANN's no longer.
    page->send(R"({"type":"takeover","vessel":"boat1","mode":"pilot"})");
    w.collect(500ms);
    w.commands.clear();
    w.collect(2s);
    std::size_t by_pilot = 0;
    for (const auto& c : w.commands) {
        by_pilot += c.source == harbour_msg_COMMANDER_PILOT ? 1 : 0;
        EXPECT_NE(c.source, harbour_msg_COMMANDER_ANN) << "the ANN still commands";
    }
    std::printf("relayed pilot commands in 2 s: %zu\n", by_pilot);
    EXPECT_GE(by_pilot, 10u);
    page->send(R"({"type":"stop","vessel":"boat1"})");
}

// A lockstep run steps as fast as plant and pilot answer; the page still gets at most 20 states a
// second, and the run is not held back by the dashboard (the same docking with and without it).
TEST(dashboard, lockstep_run_is_coalesced_to_20_hz_and_not_slowed)
{
    constexpr int domain = 202;
    const unsigned port = harbour::test::free_loopback_port();
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "2"});
    auto pilot = suite.start(HARBOUR_PILOT_EXE, "pilot", domain);
    harbour::test::cli_harness h(domain);
    // Five dockings from headings −30°..30°, one after the other: wall time and steps.
    const auto dock_five = [&](std::uint32_t first_run) {
        double wall = 0.0;
        long long steps = 0;
        for (std::uint32_t i = 0; i < 5; ++i) {
            harbour::test::run_spec r;
            r.run_id = first_run + i;
            r.heading_deg = -30.0 + 15.0 * i;
            const auto t0 = std::chrono::steady_clock::now();
            h.start(r);
            const auto e = h.wait_terminal("boat1", r.run_id, 60s);
            wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            EXPECT_TRUE(e && e->kind == harbour_msg_EVENT_DOCKED) << plant->output();
            steps += e ? e->step : 0;
        }
        return std::pair{wall, steps};
    };
    const auto [alone_s, alone_steps] = dock_five(1);

    auto dash = suite.start(HARBOUR_DASHBOARD_EXE, "dashboard", domain,
        {"--http", "127.0.0.1:" + std::to_string(port), "--www", test_www()});
    auto page = connect(static_cast<unsigned short>(port));
    ASSERT_TRUE(page->wait_for(of_type("hello"), 5s)) << dash->output();
    const std::size_t from = page->received().size();
    const auto t_watch = std::chrono::steady_clock::now();
    const auto [watched_s, watched_steps] = dock_five(6);
    std::this_thread::sleep_for(200ms); // the last coalesced state
    const double window
        = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_watch).count();
    const auto frames = page->received();
    std::size_t states = 0;
    for (std::size_t i = from; i < frames.size(); ++i) {
        const auto m = parse(frames[i]);
        states += of_type("state")(frames[i]) && m.value("run_id", 0) >= 6 ? 1 : 0;
    }
    std::printf("lockstep dockings: %lld steps in %.3f s alone, %lld steps in %.3f s watched "
                "(%+.1f %%); page got %zu states in %.3f s (%.1f Hz)\n",
        alone_steps, alone_s, watched_steps, watched_s, 100.0 * (watched_s / alone_s - 1.0), states,
        window, static_cast<double>(states) / window);
    EXPECT_EQ(watched_steps, alone_steps);
    EXPECT_GT(static_cast<double>(watched_steps), 20.0 * watched_s)
        << "the runs were not faster than the push rate";
    EXPECT_LE(static_cast<double>(states), 20.0 * window + 1.0);
    EXPECT_GE(states, 5u);
    // Timing on a shared machine is noisy: only a gross slow-down fails here.
    EXPECT_LT(watched_s, 2.0 * alone_s + 0.5);
}

} // namespace

// `harbour dashboard` refuses what it cannot start with one line and exit 2, before starting any
// process (the whole chain with good flags is the browser tier's live test).
TEST(dashboard, harbour_dashboard_refuses_bad_flags_before_starting_anything)
{
    const std::filesystem::path base
        = std::filesystem::path(HARBOUR_TEST_OUT_DIR) / "dashboard_cli_flags";
    struct bad_case {
        std::vector<std::string> args;
        std::string says;
    };
    const std::vector<bad_case> cases = {
        {{"dashboard", "--model", "/nonexistent/model.json"}, "--model: no file"},
        {{"dashboard", "--domain", "999"}, "--domain"},
        {{"dashboard", "--config", "/nonexistent/ship.toml"}, "ship.toml"},
        {{"dashboard", "--db", ""}, "--db"},
        {{"dashboard", "--grace", "-1"}, "--grace"},
        {{"dashboard", "--no-such-flag"}, "no-such-flag"},
    };
    for (const auto& c : cases) {
        const auto r = harbour::test::run_with_timeout(HARBOUR_CLI_EXE, c.args, 20, base);
        EXPECT_EQ(r.status, 2) << c.args.back() << ": " << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
        EXPECT_EQ(harbour::test::lines(r.err).size(), 1u) << r.err;
        EXPECT_EQ(r.err.find("started"), std::string::npos) << "a process was started: " << r.err;
    }
}
