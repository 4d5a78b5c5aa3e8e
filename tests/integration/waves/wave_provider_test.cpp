// harbour-wave with the real harbour-plant and harbour-pilot as processes on loopback (domains
// 50–59, one per case), a test-side participant playing the CLI: lockstep runs in waves dock,
// the provider's answers are the wave model's, a killed provider aborts the run naming it, bad
// parameters end the run FAULT with the reason, and the executable's flags and signals behave.

#include "harbour/dds/dds.hpp"
#include "harbour/wave_node/wave_message.hpp"
#include "harbour/waves/models.hpp"
#include "process.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace dds = harbour::dds;
namespace waves = harbour::waves;
using harbour::waves::test::process;
using namespace std::chrono_literals;
using steady = std::chrono::steady_clock;

namespace {

constexpr double deg = std::numbers::pi / 180.0;

std::string log_path(const std::string& name)
{
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return std::string(HARBOUR_TEST_OUT_DIR) + "/" + info->name() + "_" + name + ".log";
}

std::unique_ptr<process> start(
    const char* exe, const std::string& name, int domain, std::vector<std::string> extra = {})
{
    std::vector<std::string> argv{exe, "--domain", std::to_string(domain)};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return std::make_unique<process>(argv, log_path(name));
}

// The CLI's side of the protocol, recording events, states and wave forces.
class harness {
public:
    explicit harness(int domain)
        : pp_(domain)
        , t_goal_(pp_)
        , t_control_(pp_)
        , t_event_(pp_)
        , t_state_(pp_)
        , t_wave_(pp_)
        , w_goal_(pp_, t_goal_, dds::qos::latched())
        , w_control_(pp_, t_control_, dds::qos::latched())
        , r_event_(pp_, t_event_, dds::qos::events())
        , r_state_(pp_, t_state_, dds::qos::state_stream())
        , r_wave_(pp_, t_wave_, dds::qos::state_stream())
        , c_event_(r_event_)
        , c_state_(r_state_)
        , c_wave_(r_wave_)
        , ws_(pp_)
    {
        ws_.attach(c_event_, 1);
        ws_.attach(c_state_, 2);
        ws_.attach(c_wave_, 3);
    }

    void start_run(std::uint32_t run_id, double heading_deg, const waves::wave_params& p,
        bool in_waves = true, double step_timeout_s = 2.0, double tolerance = 0.10)
    {
        harbour_msg_DockingGoal g{};
        dds::set_string(g.vessel_id, "boat1");
        g.run_id = run_id;
        g.x = 75.0;
        g.y = 35.0;
        g.psi = 15.0 * deg;
        g.tolerance = tolerance;
        w_goal_.write(g);
        harbour_msg_RunControl c{};
        dds::set_string(c.vessel_id, "boat1");
        c.run_id = run_id;
        c.action = harbour_msg_ACTION_START;
        c.psi0 = heading_deg * deg;
        c.condition = in_waves ? harbour_msg_CONDITION_WAVES : harbour_msg_CONDITION_CALM;
        harbour::wave_node::to_message(p, waves::hull_box{}, c.waves);
        c.seed = p.seed;
        c.dt = 0.1;
        c.substeps = 10;
        c.mode = harbour_msg_MODE_LOCKSTEP;
        c.warp = 1.0;
        c.time_limit_s = 400.0;
        c.step_timeout_s = step_timeout_s;
        dds::set_string(c.commander, "pilot");
        w_control_.write(c);
    }

    template <class P> bool pump_until(P pred, std::chrono::milliseconds timeout)
    {
        const auto deadline = steady::now() + timeout;
        for (;;) {
            r_event_.take(events_);
            r_state_.take(states_);
            r_wave_.take(forces_);
            if (pred()) {
                return true;
            }
            const auto now = steady::now();
            if (now >= deadline) {
                return false;
            }
            ws_.wait(deadline - now);
        }
    }

    std::optional<harbour_msg_RunEvent> terminal(std::uint32_t run) const
    {
        for (const auto& e : events_) {
            if (e.run_id == run && e.kind != harbour_msg_EVENT_STARTED) {
                return e;
            }
        }
        return std::nullopt;
    }

    std::optional<harbour_msg_RunEvent> wait_terminal(
        std::uint32_t run, std::chrono::milliseconds t)
    {
        pump_until([&] { return terminal(run).has_value(); }, t);
        return terminal(run);
    }

    template <class T> static std::vector<T> of_run(const std::vector<T>& all, std::uint32_t run)
    {
        std::vector<T> out;
        for (const auto& s : all) {
            if (s.run_id == run) {
                out.push_back(s);
            }
        }
        return out;
    }
    std::vector<harbour_msg_ShipState> states(std::uint32_t run) const
    {
        return of_run(states_, run);
    }
    std::vector<harbour_msg_WaveForce> forces(std::uint32_t run) const
    {
        return of_run(forces_, run);
    }

private:
    dds::participant pp_;
    dds::topic<harbour_msg_DockingGoal> t_goal_;
    dds::topic<harbour_msg_RunControl> t_control_;
    dds::topic<harbour_msg_RunEvent> t_event_;
    dds::topic<harbour_msg_ShipState> t_state_;
    dds::topic<harbour_msg_WaveForce> t_wave_;
    dds::writer<harbour_msg_DockingGoal> w_goal_;
    dds::writer<harbour_msg_RunControl> w_control_;
    dds::reader<harbour_msg_RunEvent> r_event_;
    dds::reader<harbour_msg_ShipState> r_state_;
    dds::reader<harbour_msg_WaveForce> r_wave_;
    dds::read_condition c_event_, c_state_, c_wave_;
    dds::waitset ws_;
    std::vector<harbour_msg_RunEvent> events_;
    std::vector<harbour_msg_ShipState> states_;
    std::vector<harbour_msg_WaveForce> forces_;
};

struct trio {
    std::unique_ptr<process> plant, pilot, wave;
    explicit trio(int domain)
        // The plant starts a run once the pilot, the wave provider and this test hear step 0.
        : plant(start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "3"}))
        , pilot(start(HARBOUR_PILOT_EXE, "pilot", domain))
        , wave(start(HARBOUR_WAVE_EXE, "wave", domain))
    {
    }
};

TEST(wave_provider, lockstep_run_in_waves_docks_and_every_step_gets_the_models_force)
{
    constexpr int domain = 50;
    trio p(domain);
    harness h(domain);
    const waves::wave_params sea; // the paper's: a 0.1 m, λ/L 0.5, head seas on the approach
    h.start_run(1, 30.0, sea);
    const auto e = h.wait_terminal(1, 60s);
    ASSERT_TRUE(e.has_value()) << p.plant->output() << p.wave->output();
    EXPECT_EQ(e->kind, harbour_msg_EVENT_DOCKED) << dds::get_string(e->reason);
    EXPECT_LE(std::abs(e->x - 75.0), 7.5);
    EXPECT_LE(std::abs(e->y - 35.0), 3.5);
    EXPECT_LE(std::abs(e->psi - 15.0 * deg), 1.5 * deg);
    // States 0..k+1 and one WaveForce for each of 0..k (the plant needs WaveForce(k) to step).
    ASSERT_TRUE(h.pump_until(
        [&] { return h.forces(1).size() >= static_cast<std::size_t>(e->step + 1); }, 5s));
    const auto states = h.states(1);
    const auto forces = h.forces(1);
    ASSERT_GE(states.size(), static_cast<std::size_t>(e->step + 1));
    ASSERT_GE(forces.size(), static_cast<std::size_t>(e->step + 1));
    // Each answer is the model's for its state's maneuvering pose: the published pose minus the
    // displacement of the previous answer.
    const auto model = waves::make_wave_model(sea);
    double worst = 0.0, eta_max = 0.0;
    for (std::size_t k = 0; k <= static_cast<std::size_t>(e->step); ++k) {
        ASSERT_EQ(forces[k].step, static_cast<long long>(k));
        const auto& s = states[k];
        double es = 0, ew = 0, ey = 0;
        if (k > 0) {
            es = forces[k - 1].eta_surge_m;
            ew = forces[k - 1].eta_sway_m;
            ey = forces[k - 1].eta_yaw_rad;
        }
        const double psi = s.psi - ey;
        const waves::ship_pose pose{s.x - (es * std::cos(psi) - ew * std::sin(psi)),
            s.y - (es * std::sin(psi) + ew * std::cos(psi)), psi};
        const auto r = model->evaluate(pose, {s.u, s.v, s.r},
            harbour::common::sim_time::at_step(
                static_cast<std::int64_t>(k), harbour::common::sim_duration::from_seconds(0.1)));
        worst = std::max(
            {worst, std::abs(r.mean.x_n - forces[k].x_n), std::abs(r.mean.y_n - forces[k].y_n),
                std::abs(r.eta.sway_m - forces[k].eta_sway_m) * 1e4});
        eta_max = std::max(eta_max, std::hypot(forces[k].eta_surge_m, forces[k].eta_sway_m));
    }
    EXPECT_LT(worst, 1e-6);
    EXPECT_GT(eta_max, 1e-3); // the wave-frequency motion is there
    // On the final approach (heading ≈ 15°) the drift pushes the bow back: ½ρg a² C_r B.
    EXPECT_NEAR(forces[e->step].x_n, -0.5 * 1025 * 9.81 * 0.01 * 0.5 * 3.05, 10.0);
    p.wave->signal(SIGTERM);
    ASSERT_EQ(p.wave->wait_exit(5s), 0) << p.wave->output();
    EXPECT_TRUE(p.wave->output().find("wave summary: runs 1 in waves") != std::string::npos)
        << p.wave->output();
}

TEST(wave_provider, thirteen_headings_dock_in_waves_at_ten_percent)
{
    constexpr int domain = 51;
    trio p(domain);
    harness h(domain);
    const waves::wave_params sea;
    const auto t0 = steady::now();
    std::uint32_t run = 0;
    int docked = 0;
    for (int heading = -90; heading <= 90; heading += 15) {
        h.start_run(++run, heading, sea);
        const auto e = h.wait_terminal(run, 60s);
        ASSERT_TRUE(e.has_value()) << "heading " << heading << "\n" << p.plant->output();
        EXPECT_EQ(e->kind, harbour_msg_EVENT_DOCKED)
            << "heading " << heading << ": " << dds::event_kind_name(e->kind) << " "
            << dds::get_string(e->reason);
        docked += e->kind == harbour_msg_EVENT_DOCKED;
        std::printf(
            "heading %4d deg: %s at t %.1f s\n", heading, dds::event_kind_name(e->kind), e->t);
    }
    const double wall = std::chrono::duration<double>(steady::now() - t0).count();
    std::printf(
        "%d/13 wave headings docked at 10 %% in %.2f s wall (provider as its own process)\n",
        docked, wall);
    EXPECT_EQ(docked, 13);
}

TEST(wave_provider, killed_provider_aborts_the_lockstep_run_naming_it)
{
    constexpr int domain = 52;
    trio p(domain);
    harness h(domain);
    h.start_run(1, 0.0, waves::wave_params{}, true, 1.0);
    ASSERT_TRUE(h.pump_until([&] { return h.states(1).size() >= 100; }, 20s)) << p.plant->output();
    p.wave->signal(SIGKILL);
    const auto e = h.wait_terminal(1, 10s);
    ASSERT_TRUE(e.has_value()) << p.plant->output();
    EXPECT_EQ(e->kind, harbour_msg_EVENT_ABORTED);
    EXPECT_EQ(dds::get_string(e->origin), "plant");
    const std::string reason(dds::get_string(e->reason));
    EXPECT_NE(
        reason.find("no WaveForce from the wave provider for step " + std::to_string(e->step)),
        std::string::npos)
        << reason;
    EXPECT_EQ(reason.find("ShipCommand"), std::string::npos) << "the pilot did answer: " << reason;
}

TEST(wave_provider, bad_wave_parameters_end_the_run_with_a_fault_that_says_why)
{
    constexpr int domain = 53;
    trio p(domain);
    harness h(domain);
    waves::wave_params sea;
    sea.model = "tsunami";
    h.start_run(1, 0.0, sea);
    auto e = h.wait_terminal(1, 15s);
    ASSERT_TRUE(e.has_value()) << p.wave->output();
    EXPECT_EQ(e->kind, harbour_msg_EVENT_FAULT);
    EXPECT_EQ(dds::get_string(e->origin), "wave");
    EXPECT_EQ(std::string(dds::get_string(e->reason)),
        "bad wave parameters: unknown wave model 'tsunami' (expected calm, regular, table or "
        "irregular)");
    sea = {};
    sea.amplitude_m = std::nan("");
    h.start_run(2, 0.0, sea);
    e = h.wait_terminal(2, 15s);
    ASSERT_TRUE(e.has_value()) << p.wave->output();
    EXPECT_EQ(std::string(dds::get_string(e->reason)),
        "bad wave parameters: wave parameter amplitude_m must be a finite number, got nan");
    // The provider is still there for the next, valid run.
    h.start_run(3, 0.0, waves::wave_params{});
    e = h.wait_terminal(3, 60s);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, harbour_msg_EVENT_DOCKED) << dds::get_string(e->reason);
}

TEST(wave_provider, calm_runs_get_no_wave_forces)
{
    constexpr int domain = 54;
    trio p(domain);
    harness h(domain);
    h.start_run(1, 15.0, waves::wave_params{}, false, 2.0, 0.05);
    const auto e = h.wait_terminal(1, 60s);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, harbour_msg_EVENT_DOCKED);
    h.pump_until([] { return false; }, 200ms);
    EXPECT_TRUE(h.forces(1).empty());
    p.wave->signal(SIGINT);
    ASSERT_EQ(p.wave->wait_exit(5s), 0);
    EXPECT_NE(p.wave->output().find("1 calm"), std::string::npos) << p.wave->output();
}

TEST(wave_provider, flags_help_and_signals)
{
    {
        process bad({HARBOUR_WAVE_EXE, "--bogus"}, log_path("bad"));
        EXPECT_EQ(bad.wait_exit(5s), 2);
        const auto out = bad.output();
        EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
        EXPECT_NE(out.find("harbour-wave: "), std::string::npos) << out;
    }
    {
        process bad({HARBOUR_WAVE_EXE, "--domain", "999"}, log_path("domain"));
        EXPECT_EQ(bad.wait_exit(5s), 2);
        EXPECT_NE(bad.output().find("--domain"), std::string::npos) << bad.output();
    }
    {
        process bad({HARBOUR_WAVE_EXE, "--config", "/nonexistent/ship.toml"}, log_path("config"));
        EXPECT_EQ(bad.wait_exit(5s), 2);
    }
    {
        process help({HARBOUR_WAVE_EXE, "--help"}, log_path("help"));
        EXPECT_EQ(help.wait_exit(5s), 0);
        EXPECT_NE(help.output().find("--vessel"), std::string::npos);
    }
    for (int sig : {SIGTERM, SIGINT}) {
        process wave({HARBOUR_WAVE_EXE, "--domain", "55"}, log_path("signal"));
        ASSERT_TRUE(wave.wait_output("wave provider 'wave' on domain 55", 10s)) << wave.output();
        wave.signal(sig);
        EXPECT_EQ(wave.wait_exit(5s), 0) << wave.output();
        EXPECT_NE(wave.output().find("clean shutdown"), std::string::npos) << wave.output();
    }
}

} // namespace
