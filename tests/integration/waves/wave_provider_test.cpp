// harbour-wave with the real harbour-plant and harbour-pilot as processes on loopback (domains
// 50–59, one per case), a test-side participant playing the CLI: lockstep runs in waves dock,
// the provider's answers are the wave model's, a killed provider aborts the run naming it, bad
// parameters end the run FAULT with the reason, and the executable's flags and signals behave.

#include "cli_harness.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/node/convert.hpp"
#include "harbour/waves/models.hpp"
#include "test_process.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dds = harbour::dds;
namespace waves = harbour::waves;
using harbour::test::child_process;
using harbour::test::deg;
using namespace std::chrono_literals;
using steady = std::chrono::steady_clock;

namespace {

const harbour::test::suite_files suite(HARBOUR_TEST_OUT_DIR);

// The CLI's side of the protocol, recording wave forces as well.
class harness : public harbour::test::cli_harness {
public:
    explicit harness(int domain)
        : cli_harness(domain)
        , t_wave_(participant())
        , r_wave_(participant(), t_wave_, dds::qos::state_stream())
        , c_wave_(r_wave_)
    {
        watch(c_wave_, 3);
    }

    void start_run(std::uint32_t run_id, double heading_deg, const waves::wave_params& p,
        bool in_waves = true, double step_timeout_s = 2.0, double tolerance = 0.10)
    {
        harbour::test::run_spec r;
        r.run_id = run_id;
        r.heading_deg = heading_deg;
        r.step_timeout_s = step_timeout_s;
        r.tolerance = tolerance;
        start(r, [&](harbour_msg_RunControl& c) {
            c.condition = in_waves ? harbour_msg_CONDITION_WAVES : harbour_msg_CONDITION_CALM;
            // λ resolved to metres for the default boat, as a launcher does.
            auto resolved = p;
            resolved.wavelength_m = waves::wavelength_of(p, waves::hull_box{});
            harbour::node::to_wire(resolved, c.waves);
            c.seed = p.seed;
        });
    }

    // One sample per step: the plant sends an unanswered state again, and the provider answers
    // it again.
    std::vector<harbour_msg_ShipState> states(std::uint32_t run) const
    {
        return once_per_step(of_run(all_states(), run));
    }
    std::vector<harbour_msg_WaveForce> forces(std::uint32_t run) const
    {
        return once_per_step(of_run(forces_, run));
    }

private:
    template <class T> static std::vector<T> once_per_step(const std::vector<T>& all)
    {
        std::vector<T> out;
        for (const auto& s : all) {
            if (out.empty() || s.step > out.back().step) {
                out.push_back(s);
            }
        }
        return out;
    }

    void drain() override
    {
        cli_harness::drain();
        r_wave_.take(forces_);
    }

    dds::topic<harbour_msg_WaveForce> t_wave_;
    dds::reader<harbour_msg_WaveForce> r_wave_;
    dds::read_condition c_wave_;
    std::vector<harbour_msg_WaveForce> forces_;
};

struct trio {
    std::unique_ptr<child_process> plant, pilot, wave;
    explicit trio(int domain)
        // The plant starts a run once the pilot, the wave provider and this test hear step 0.
        : plant(suite.start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "3"}))
        , pilot(suite.start(HARBOUR_PILOT_EXE, "pilot", domain))
        , wave(suite.start(HARBOUR_WAVE_EXE, "wave", domain))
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
        child_process bad({HARBOUR_WAVE_EXE, "--bogus"}, suite.path("bad.log"));
        EXPECT_EQ(bad.wait_exit(5s), 2);
        const auto out = bad.output();
        EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
        EXPECT_NE(out.find("harbour-wave: "), std::string::npos) << out;
    }
    {
        child_process bad({HARBOUR_WAVE_EXE, "--domain", "999"}, suite.path("domain.log"));
        EXPECT_EQ(bad.wait_exit(5s), 2);
        EXPECT_NE(bad.output().find("--domain"), std::string::npos) << bad.output();
    }
    {
        child_process bad(
            {HARBOUR_WAVE_EXE, "--config", "/nonexistent/ship.toml"}, suite.path("config.log"));
        EXPECT_EQ(bad.wait_exit(5s), 2);
    }
    {
        child_process help({HARBOUR_WAVE_EXE, "--help"}, suite.path("help.log"));
        EXPECT_EQ(help.wait_exit(5s), 0);
        EXPECT_NE(help.output().find("--vessel"), std::string::npos);
    }
    for (int sig : {SIGTERM, SIGINT}) {
        child_process wave({HARBOUR_WAVE_EXE, "--domain", "55"}, suite.path("signal.log"));
        ASSERT_TRUE(wave.wait_output("wave provider 'wave' on domain 55", 10s)) << wave.output();
        wave.signal(sig);
        EXPECT_EQ(wave.wait_exit(5s), 0) << wave.output();
        EXPECT_NE(wave.output().find("clean shutdown"), std::string::npos) << wave.output();
    }
}

} // namespace
