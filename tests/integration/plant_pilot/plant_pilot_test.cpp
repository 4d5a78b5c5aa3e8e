// The run protocol across real processes: harbour-plant and harbour-pilot started as children,
// a test-side participant publishing DockingGoal + RunControl as the CLI does.

#include "cli_harness.hpp"
#include "harbour/dds/dds.hpp"
#include "test_process.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace dds = harbour::dds;
using harbour::test::child_process;
using harbour::test::deg;
using namespace std::chrono_literals;
using steady = std::chrono::steady_clock;

namespace {

const harbour::test::suite_files suite(HARBOUR_TEST_OUT_DIR);

// A run as the pilot flies it by default, in calm water or (waves) in regular waves.
struct run_spec : harbour::test::run_spec {
    bool waves = false;
};

// The CLI's side of the protocol; the test may also play the commander and the wave provider.
class harness : public harbour::test::cli_harness {
public:
    explicit harness(int domain, bool with_command_writer = false)
        : cli_harness(domain)
        , t_command_(participant())
        , t_wave_(participant())
    {
        if (with_command_writer) {
            // Plays the commander named "test" (its Presence name).
            w_command_.emplace(participant(), t_command_, dds::qos::state_stream());
            announce(harbour::protocol::role::commander,
                harbour::protocol::endpoint::command_writer, *w_command_);
        }
    }

    // Makes this participant a wave provider as well.
    void provide_waves()
    {
        w_wave_.emplace(participant(), t_wave_, dds::qos::state_stream());
        announce(harbour::protocol::role::wave, harbour::protocol::endpoint::wave_writer, *w_wave_);
    }

    void wave(const std::string& vessel, std::uint32_t run, long long step, double x_n,
        double eta_surge_m)
    {
        harbour_msg_WaveForce w{};
        dds::set_string(w.vessel_id, vessel);
        w.run_id = run;
        w.step = step;
        w.x_n = x_n;
        w.eta_surge_m = eta_surge_m;
        w_wave_->write(w);
    }

    void start(const run_spec& r)
    {
        cli_harness::start(r, [&](harbour_msg_RunControl& c) {
            if (r.waves) {
                c.condition = harbour_msg_CONDITION_WAVES;
                dds::set_string(c.waves.model, "regular");
            }
        });
    }

    void command(
        const std::string& vessel, std::uint32_t run, long long step, double rudder, double rpm)
    {
        harbour_msg_ShipCommand c{};
        dds::set_string(c.vessel_id, vessel);
        c.run_id = run;
        c.step = step;
        c.rudder = rudder;
        c.rpm = rpm;
        w_command_->write(c);
    }

    // The states of a run, one per step (the plant sends an unanswered state again).
    std::vector<harbour_msg_ShipState> states(const std::string& vessel, std::uint32_t run) const
    {
        std::vector<harbour_msg_ShipState> out;
        for (const auto& s : of_run(all_states(), run, vessel)) {
            if (out.empty() || s.step > out.back().step) {
                out.push_back(s);
            }
        }
        return out;
    }

private:
    dds::topic<harbour_msg_ShipCommand> t_command_;
    dds::topic<harbour_msg_WaveForce> t_wave_;
    std::optional<dds::writer<harbour_msg_ShipCommand>> w_command_;
    std::optional<dds::writer<harbour_msg_WaveForce>> w_wave_;
};

} // namespace

TEST(plant_pilot, calm_campaign_docks_all_13_headings)
{
    constexpr int domain = 20;
    // Step 0 waits for two state readers: the pilot and this test.
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "2"});
    auto pilot = suite.start(HARBOUR_PILOT_EXE, "pilot", domain);
    harness h(domain);
    const auto t0 = steady::now();
    std::uint32_t run = 0;
    for (int heading = -90; heading <= 90; heading += 15) {
        run_spec r;
        r.run_id = ++run;
        r.heading_deg = heading;
        h.start(r);
        const auto e = h.wait_terminal("boat1", r.run_id, 30s);
        ASSERT_TRUE(e.has_value()) << "no terminal event for heading " << heading;
        EXPECT_EQ(e->kind, harbour_msg_EVENT_DOCKED)
            << "heading " << heading << ": " << dds::event_kind_name(e->kind) << " "
            << dds::get_string(e->reason);
        EXPECT_EQ(dds::get_string(e->origin), "pilot");
        EXPECT_GE(e->t, 105.0) << "heading " << heading;
        EXPECT_LT(e->t, 204.0) << "heading " << heading;
        EXPECT_LE(std::abs(e->x - 75.0), 3.75);
        EXPECT_LE(std::abs(e->y - 35.0), 1.75);
        EXPECT_LE(std::abs(e->psi - 15.0 * deg), 0.75 * deg);
        // The log is deterministic: states 0..k+1, every step once, in order.
        ASSERT_TRUE(h.pump_until(
            [&] {
                return h.states("boat1", r.run_id).size() >= static_cast<std::size_t>(e->step + 2);
            },
            5s));
        const auto states = h.states("boat1", r.run_id);
        ASSERT_EQ(states.size(), static_cast<std::size_t>(e->step + 2)) << "heading " << heading;
        for (std::size_t k = 0; k < states.size(); ++k) {
            ASSERT_EQ(states[k].step, static_cast<long long>(k));
        }
    }
    const double wall_s = std::chrono::duration<double>(steady::now() - t0).count();
    std::printf("13 calm runs through plant + pilot processes in %.2f s wall\n", wall_s);
    // The plant ends the last run when the pilot's DOCKED reaches it, which may be just after
    // the test saw the last state.
    EXPECT_TRUE(plant->wait_output("boat1 run 13: ended by 'pilot'", 5s)) << plant->output();
    plant->signal(SIGTERM);
    pilot->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0) << plant->output();
    EXPECT_EQ(pilot->wait_exit(5s), 0) << pilot->output();
    EXPECT_NE(plant->output().find("plant summary: runs 13 started (13 ended by commander"),
        std::string::npos)
        << plant->output();
    EXPECT_NE(pilot->output().find("pilot summary: runs 13 (docked 13"), std::string::npos)
        << pilot->output();
}

TEST(plant_pilot, killed_pilot_in_lockstep_aborts_naming_it)
{
    constexpr int domain = 21;
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    auto pilot = suite.start(HARBOUR_PILOT_EXE, "pilot", domain);
    harness h(domain);
    run_spec r;
    r.step_timeout_s = 1.0;
    r.heading_deg = 30;
    h.start(r);
    ASSERT_TRUE(h.pump_until([&] { return h.states("boat1", 1).size() >= 100; }, 20s));
    pilot->signal(SIGKILL);
    const auto killed = steady::now();
    const auto e = h.wait_terminal("boat1", 1, 10s);
    const double after_s = std::chrono::duration<double>(steady::now() - killed).count();
    ASSERT_TRUE(e.has_value()) << plant->output();
    EXPECT_EQ(e->kind, harbour_msg_EVENT_ABORTED);
    EXPECT_EQ(dds::get_string(e->origin), "plant");
    const std::string reason(dds::get_string(e->reason));
    EXPECT_NE(reason.find("no ShipCommand from 'pilot' for step " + std::to_string(e->step)
                  + " within 1.0 s"),
        std::string::npos)
        << reason;
    // Within the step timeout (plus scheduling slack), never a hang.
    EXPECT_LT(after_s, 1.0 + 0.5) << reason;
    EXPECT_GE(after_s, 0.5) << "aborted before the step timeout could have passed";
    const auto states = h.states("boat1", 1);
    EXPECT_EQ(states.back().step, e->step);
    plant->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
    EXPECT_NE(plant->output().find("1 aborted"), std::string::npos) << plant->output();
}

TEST(plant_pilot, killed_pilot_in_real_time_gives_rpm_0_via_liveliness)
{
    constexpr int domain = 22;
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    auto pilot = suite.start(HARBOUR_PILOT_EXE, "pilot", domain);
    harness h(domain);
    run_spec r;
    r.mode = harbour_msg_MODE_REALTIME;
    r.warp = 4.0; // 40 steps per wall second
    r.step_timeout_s = 30; // staleness alone would take 30 s: only liveliness can be quick
    r.heading_deg = 60; // about the LOS course from (0, 0), at the cruise speed of 600 rpm
    r.u0 = 1.0;
    h.start(r);
    ASSERT_TRUE(plant->wait_output("commands from 'pilot' in force", 10s)) << plant->output();
    ASSERT_TRUE(h.pump_until(
        [&] {
            const auto s = h.states("boat1", 1);
            return !s.empty() && s.back().t >= 10.0;
        },
        20s));
    // Timed by the plant's own log stamp (ms), not by when this test saw the line.
    const auto killed = std::chrono::system_clock::now();
    pilot->signal(SIGKILL);
    const auto said = plant->logged_at("lost (liveliness): rpm 0", 3s);
    ASSERT_TRUE(said.has_value()) << plant->output();
    const double after_s = std::chrono::duration<double>(*said - killed).count();
    std::printf("rpm 0 said %.3f s after SIGKILL of the pilot\n", after_s);
    EXPECT_LT(after_s, 0.5);
    // And the boat does slow down: surge speed falls over the next 10 s of sim time.
    const double t_kill = h.states("boat1", 1).back().t;
    ASSERT_TRUE(h.pump_until([&] { return h.states("boat1", 1).back().t >= t_kill + 10.0; }, 10s));
    const auto states = h.states("boat1", 1);
    double u_at_kill = 0, u_later = 0;
    for (const auto& s : states) {
        if (s.t <= t_kill + 1.0) {
            u_at_kill = s.u;
        }
        u_later = s.u;
    }
    EXPECT_GT(u_at_kill, 0.8);
    EXPECT_LT(u_later, 0.8 * u_at_kill);
    plant->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
    EXPECT_EQ(h.terminal("boat1", 1).has_value(), false) << "the run goes on, at rpm 0";
}

TEST(plant_pilot, stale_command_in_real_time_gives_rpm_0)
{
    constexpr int domain = 29;
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    harness h(domain, true); // the test is a commander that goes quiet (its writer stays alive)
    run_spec r;
    r.commander = "test";
    r.mode = harbour_msg_MODE_REALTIME;
    r.warp = 2.0;
    r.step_timeout_s = 0.3; // real time: a command older than this (wall) is stale
    r.u0 = 1.0;
    h.start(r);
    ASSERT_TRUE(h.pump_until([&] { return !h.states("boat1", 1).empty(); }, 10s))
        << plant->output();
    // Timed from before the write (the plant ages the command from when it took it, which is
    // later) to the plant's own log stamp of its verdict (ms), not to when this test saw it.
    const auto sent = std::chrono::system_clock::now();
    h.command("boat1", 1, 0, 0.0, 600.0);
    ASSERT_TRUE(plant->wait_output("commands from 'test' in force", 5s)) << plant->output();
    const auto said = plant->logged_at("older than 0.3 s): rpm 0, rudder held", 5s);
    ASSERT_TRUE(said.has_value()) << plant->output();
    const double after_s = std::chrono::duration<double>(*said - sent).count();
    EXPECT_GE(after_s, 0.25); // not before the command is stale
    EXPECT_LT(after_s, 1.0); // and soon after (one real-time step is 0.05 s)
    plant->signal(SIGTERM);
    ASSERT_EQ(plant->wait_exit(5s), 0);
    EXPECT_EQ(plant->output().find("lost (liveliness)"), std::string::npos) << plant->output();
}

TEST(plant_pilot, non_finite_command_is_rejected_and_counted)
{
    constexpr int domain = 23;
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    harness h(domain, true); // the test is the commander
    run_spec r;
    r.commander = "test";
    r.step_timeout_s = 0.5;
    h.start(r);
    ASSERT_TRUE(h.pump_until([&] { return h.states("boat1", 1).size() == 1; }, 10s))
        << plant->output();
    // A NaN answer is not an answer: step 0 is still waiting, then a valid one moves it on.
    h.command("boat1", 1, 0, std::nan(""), 600);
    h.command("boat1", 1, 0, 0.1, std::numeric_limits<double>::infinity());
    h.command("boat1", 1, 0, 0.1, 600);
    ASSERT_TRUE(h.pump_until([&] { return h.states("boat1", 1).size() == 2; }, 5s))
        << plant->output();
    const auto s1 = h.states("boat1", 1)[1];
    EXPECT_EQ(s1.step, 1);
    EXPECT_TRUE(std::isfinite(s1.x) && std::isfinite(s1.u) && std::isfinite(s1.r));
    EXPECT_GT(s1.u, 0.0); // the valid 600 rpm was integrated
    // Only NaN for step 1: the run aborts at the step timeout and says why.
    h.command("boat1", 1, 1, std::nan(""), std::nan(""));
    const auto e = h.wait_terminal("boat1", 1, 5s);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, harbour_msg_EVENT_ABORTED);
    const std::string reason(dds::get_string(e->reason));
    EXPECT_NE(reason.find("no valid ShipCommand from 'test' for step 1"), std::string::npos)
        << reason;
    EXPECT_NE(reason.find("1 non-finite rejected"), std::string::npos) << reason;
    EXPECT_EQ(h.states("boat1", 1).size(), 2u); // nothing integrated after the NaN
    plant->signal(SIGINT);
    ASSERT_EQ(plant->wait_exit(5s), 0);
    EXPECT_NE(plant->output().find("non-finite 3)"), std::string::npos) << plant->output();
}

TEST(plant_pilot, waves_wait_for_wave_force_and_use_it)
{
    constexpr int domain = 27;
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    harness h(domain, true); // commander and wave provider
    h.provide_waves();
    run_spec r;
    r.commander = "test";
    r.waves = true;
    r.step_timeout_s = 1.0;
    h.start(r);
    ASSERT_TRUE(h.pump_until([&] { return h.states("boat1", 1).size() == 1; }, 10s))
        << plant->output();
    // The command alone does not move a step in waves: WaveForce(0) is awaited too.
    h.command("boat1", 1, 0, 0.0, 0.0);
    EXPECT_FALSE(h.pump_until([&] { return h.states("boat1", 1).size() > 1; }, 300ms));
    // A mean surge force of m·1 m/s² and a wave-frequency surge displacement of 0.3 m.
    const double mass_kg = 1025.0 * 5.172;
    h.wave("boat1", 1, 0, mass_kg * 1.0, 0.3);
    ASSERT_TRUE(h.pump_until([&] { return h.states("boat1", 1).size() == 2; }, 5s))
        << plant->output();
    const auto s1 = h.states("boat1", 1)[1];
    EXPECT_NEAR(s1.u, 0.1, 0.005); // u̇ ≈ 1 m/s² over 0.1 s, no thrust
    EXPECT_NEAR(s1.x, 0.005 + 0.3, 0.002); // ½·a·dt² of motion plus the superposed 0.3 m
    EXPECT_NEAR(s1.y, 0.0, 1e-9);
    // Step 1: the wave force comes, the command does not → ABORTED naming the commander only.
    h.wave("boat1", 1, 1, 0.0, 0.0);
    const auto e = h.wait_terminal("boat1", 1, 5s);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, harbour_msg_EVENT_ABORTED);
    EXPECT_EQ(dds::get_string(e->reason), "no ShipCommand from 'test' for step 1 within 1.0 s");
    // Run 2: the command comes, the wave force does not → ABORTED naming the wave provider.
    run_spec r2 = r;
    r2.run_id = 2;
    h.start(r2);
    ASSERT_TRUE(h.pump_until([&] { return h.states("boat1", 2).size() == 1; }, 10s));
    h.command("boat1", 2, 0, 0.0, 300.0);
    const auto e2 = h.wait_terminal("boat1", 2, 5s);
    ASSERT_TRUE(e2.has_value());
    EXPECT_EQ(e2->kind, harbour_msg_EVENT_ABORTED);
    // The reason names what was missing; on a loaded machine the plant may add that the test's
    // own participant (the commander) briefly lost its 0.25 s liveliness lease meanwhile.
    const std::string reason(dds::get_string(e2->reason));
    EXPECT_EQ(reason.rfind("no WaveForce from the wave provider for step 0 within 1.0 s", 0), 0u)
        << reason;
}

TEST(plant_pilot, two_vessels_at_once)
{
    constexpr int domain = 24;
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    auto pilot = suite.start(HARBOUR_PILOT_EXE, "pilot", domain);
    harness h(domain);
    run_spec a;
    a.vessel = "alpha";
    a.run_id = 5;
    a.heading_deg = -45;
    run_spec b;
    b.vessel = "bravo";
    b.run_id = 9;
    b.heading_deg = 60;
    h.start(a);
    h.start(b);
    const auto ea = h.wait_terminal("alpha", 5, 30s);
    const auto eb = h.wait_terminal("bravo", 9, 30s);
    ASSERT_TRUE(ea && eb) << plant->output();
    EXPECT_EQ(ea->kind, harbour_msg_EVENT_DOCKED);
    EXPECT_EQ(eb->kind, harbour_msg_EVENT_DOCKED);
    // Each vessel has its own trajectory (different headings → different docking times).
    EXPECT_NE(ea->step, eb->step);
}

TEST(plant_pilot, superseding_start_and_stop)
{
    constexpr int domain = 25;
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    auto pilot = suite.start(HARBOUR_PILOT_EXE, "pilot", domain);
    harness h(domain);
    run_spec r1;
    r1.run_id = 1;
    r1.mode = harbour_msg_MODE_REALTIME; // slow, so it is surely still active
    h.start(r1);
    ASSERT_TRUE(h.pump_until([&] { return h.states("boat1", 1).size() >= 3; }, 10s));
    run_spec r2 = r1;
    r2.run_id = 2;
    h.start(r2);
    const auto e1 = h.wait_terminal("boat1", 1, 5s);
    ASSERT_TRUE(e1.has_value());
    EXPECT_EQ(e1->kind, harbour_msg_EVENT_ABORTED);
    EXPECT_EQ(dds::get_string(e1->reason), "superseded by run 2");
    ASSERT_TRUE(h.pump_until([&] { return h.states("boat1", 2).size() >= 3; }, 10s));
    // TIMEOUT is the plant's own ending: a lockstep run with a short time limit.
    run_spec r3;
    r3.run_id = 3;
    r3.time_limit_s = 5.0;
    h.start(r3);
    const auto e2 = h.wait_terminal("boat1", 2, 5s);
    ASSERT_TRUE(e2.has_value());
    EXPECT_EQ(e2->kind, harbour_msg_EVENT_ABORTED);
    const auto e3 = h.wait_terminal("boat1", 3, 10s);
    ASSERT_TRUE(e3.has_value());
    EXPECT_EQ(e3->kind, harbour_msg_EVENT_TIMEOUT);
    EXPECT_EQ(e3->step, 50);
    EXPECT_DOUBLE_EQ(e3->t, 5.0);
}

TEST(plant_pilot, flags_files_and_signals)
{
    for (const char* exe : {HARBOUR_PLANT_EXE, HARBOUR_PILOT_EXE}) {
        const std::string prog = std::string(exe).substr(std::string(exe).rfind('/') + 1);
        {
            child_process p({exe, "--help"}, suite.path("help.log"));
            EXPECT_EQ(p.wait_exit(5s), 0);
            EXPECT_NE(p.output().find("--domain"), std::string::npos);
            EXPECT_NE(p.output().find("--log-level"), std::string::npos);
        }
        const std::vector<std::vector<std::string>> bad{
            {"--bogus"},
            {"--domain", "999"},
            {"--domain", "x"},
            {"--log-level", "loud"},
            {"--config", "/nonexistent/ship.toml"},
            {"stray"},
        };
        for (const auto& args : bad) {
            std::vector<std::string> argv{exe};
            argv.insert(argv.end(), args.begin(), args.end());
            child_process p(argv, suite.path("bad.log"));
            EXPECT_EQ(p.wait_exit(5s), 2) << prog << " " << args[0];
            const std::string out = p.output();
            EXPECT_EQ(out.rfind(prog + ": ", 0), 0u) << out;
            EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
        }
        child_process p({exe, "--domain", "26"}, suite.path("term.log"));
        ASSERT_TRUE(p.wait_output("on domain 26", 10s)) << p.output();
        p.signal(SIGTERM);
        EXPECT_EQ(p.wait_exit(5s), 0) << p.output();
        EXPECT_NE(p.output().find("summary"), std::string::npos) << p.output();
    }
}
