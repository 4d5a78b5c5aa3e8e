// The plant side of the run protocol on a simulated clock: every way a run can end, the
// readiness handshake, re-sends, holds for a stalled recorder, and what is ignored.

#include "harbour/guidance/docking.hpp"
#include "harbour/protocol/commander_run.hpp"
#include "harbour/protocol/plant_run.hpp"
#include "protocol_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hp = harbour::protocol;
using namespace harbour::protocol::test;

namespace {

struct plant_fixture : ::testing::Test {
    world w;
    sim_clock clock;
    hp::plant_settings settings;
    hp::plant_counters counters;
    hp::actions out;

    hp::plant_vessel make() { return hp::plant_vessel("boat1", {}, settings, w.table, counters); }

    std::vector<hp::state_sample> states() const { return out.all<hp::state_sample>(); }
    std::vector<hp::run_event> events() const { return out.all<hp::run_event>(); }
    std::optional<hp::run_event> terminal() const
    {
        for (const auto& e : events()) {
            if (hp::is_terminal(e.kind)) {
                return e;
            }
        }
        return std::nullopt;
    }
    hp::state_sample last_state() const { return states().back(); }
};

} // namespace

TEST_F(plant_fixture, lockstep_run_docks_with_the_commander_side_in_the_loop)
{
    w.link_all();
    auto plant = make();
    const harbour::guidance::pilot_gains gains;
    auto pilot_policy = hp::make_policy(
        [&](const harbour::dynamics::state& s, const harbour::guidance::docking_goal& g) {
            return harbour::guidance::pilot_command(s, g, gains, 35.0 * deg);
        });
    hp::commander_side pilot(hp::commander_settings{}, pilot_policy.get());
    hp::actions to_plant;
    pilot.on_goal(hp::goal_sample{"boat1", 1, {}}, to_plant);
    plant.on_control(start_of(1, 30.0), clock.now, out);
    ASSERT_EQ(states().size(), 1u);
    EXPECT_EQ(events().front().kind, hp::event_kind::started);
    // Relay until the run ends: every state to the pilot, every answer back to the plant.
    std::size_t relayed = 0;
    while (!terminal() && plant.current_phase() != hp::plant_vessel::phase::idle) {
        const auto all = out.list();
        for (; relayed < all.size(); ++relayed) {
            if (const auto* s = std::get_if<hp::state_sample>(&all[relayed])) {
                hp::arrived_state a{*s, 0.0};
                pilot.on_states(std::span(&a, 1), to_plant);
            }
        }
        if (to_plant.empty()) {
            break;
        }
        clock.advance(0.0001);
        hp::actions replies = std::move(to_plant);
        to_plant.clear();
        for (const auto& a : replies.list()) {
            if (const auto* c = std::get_if<hp::command_sample>(&a)) {
                plant.on_command(*c, clock.now, out);
            } else if (const auto* e = std::get_if<hp::run_event>(&a)) {
                plant.on_event(*e, clock.now, out);
                out.push(*e); // as the log would see it
            }
        }
    }
    const auto end = terminal();
    ASSERT_TRUE(end.has_value());
    EXPECT_EQ(end->kind, hp::event_kind::docked);
    EXPECT_EQ(end->origin, "pilot");
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::idle);
    // States 0..k+1: the plant publishes the state that follows the commander's last command.
    EXPECT_EQ(last_state().step, end->step + 1);
    EXPECT_GT(end->t_s, 90.0);
    EXPECT_LT(end->t_s, 250.0);
    EXPECT_EQ(counters.runs_ended_by_commander, 1u);
    EXPECT_EQ(pilot.counters().docked, 1u);
}

TEST_F(plant_fixture, waits_for_a_late_commander_and_names_the_missing_one_on_timeout)
{
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    EXPECT_TRUE(states().empty());
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::discovering);
    clock.advance(1.5);
    plant.on_tick(clock.now, out);
    EXPECT_TRUE(states().empty());
    // The commander appears: matched on our side first, then its presence says it matched too.
    w.table.set_own(hp::endpoint::state_writer, {w.pilot});
    w.table.set_own(hp::endpoint::command_reader, {w.pilot});
    plant.on_peers(clock.now, out);
    EXPECT_TRUE(states().empty()) << "its side of the match is not announced yet";
    auto p = w.announce(w.pilot, hp::role::commander, "pilot");
    p.matches = {{w.plant, hp::endpoint::state_reader | hp::endpoint::command_writer}};
    w.table.announce(p);
    plant.on_peers(clock.now, out);
    ASSERT_EQ(states().size(), 1u);
    EXPECT_EQ(states()[0].step, 0);

    // A run for a commander that never comes: ABORTED after max(step timeout, 5 s), naming it.
    out.clear();
    auto rc = start_of(3);
    rc.commander = "controller";
    hp::plant_vessel plant2("boat2", {}, settings, w.table, counters);
    rc.vessel = "boat2";
    plant2.on_control(rc, clock.now, out);
    clock.advance(4.9);
    plant2.on_tick(clock.now, out);
    EXPECT_FALSE(terminal().has_value());
    clock.advance(0.2);
    plant2.on_tick(clock.now, out);
    const auto e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, hp::event_kind::aborted);
    EXPECT_EQ(e->reason,
        "not ready within 5.0 s: waiting for commander 'controller' for vessel 'boat2' (none "
        "announced)");
    // It never published a state: its end says step −1, not a state 0 to wait for.
    EXPECT_EQ(e->step, -1);
}

TEST_F(plant_fixture, an_unanswered_state_is_sent_again_with_growing_intervals)
{
    w.link_all();
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    ASSERT_EQ(states().size(), 1u);
    ASSERT_TRUE(plant.next_deadline().has_value());
    EXPECT_EQ(*plant.next_deadline(), clock.now + hp::seconds(0.25));
    clock.advance(0.25);
    plant.on_tick(clock.now, out);
    ASSERT_EQ(states().size(), 2u);
    EXPECT_EQ(states()[1].step, 0);
    clock.advance(0.25);
    plant.on_tick(clock.now, out);
    EXPECT_EQ(states().size(), 2u) << "the second re-send waits twice as long";
    clock.advance(0.25);
    plant.on_tick(clock.now, out);
    EXPECT_EQ(states().size(), 3u);
    EXPECT_EQ(counters.states_resent, 2u);
    // The answer to any copy moves the run on; a second answer to the same step is ignored.
    plant.on_command(command_for(states()[0], 0.0, 600.0), clock.now, out);
    EXPECT_EQ(last_state().step, 1);
    plant.on_command(command_for(states()[0], 0.0, 600.0), clock.now, out);
    EXPECT_EQ(last_state().step, 1);
    EXPECT_EQ(counters.commands_ignored, 1u);
}

TEST_F(plant_fixture, silent_commander_and_silent_wave_provider_abort_naming_them)
{
    w.link_all();
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    for (int i = 0; i < 40; ++i) {
        clock.advance(0.05);
        plant.on_tick(clock.now, out);
    }
    EXPECT_EQ(counters.states_resent, 3u) << "after 0.25, 0.75 and 1.75 s";
    auto e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, hp::event_kind::aborted);
    EXPECT_EQ(e->reason, "no ShipCommand from 'pilot' for step 0 within 2.0 s");

    out.clear();
    plant.on_control(
        start_of(2, 0.0, hp::step_mode::lockstep, hp::sea_condition::waves), clock.now, out);
    ASSERT_EQ(states().size(), 1u);
    plant.on_command(command_for(states()[0], 0.0, 300.0), clock.now, out);
    EXPECT_EQ(states().size(), 1u) << "in waves the WaveForce is awaited as well";
    clock.advance(2.01);
    plant.on_tick(clock.now, out);
    e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->reason, "no WaveForce from the wave provider for step 0 within 2.0 s");
}

TEST_F(plant_fixture, a_stalled_recorder_holds_the_run_and_a_lost_one_aborts_it)
{
    w.link_all();
    settings.wait_for = {hp::role::logger};
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    ASSERT_EQ(states().size(), 1u);
    plant.on_command(command_for(last_state(), 0.0, 600.0), clock.now, out);
    // The logger stops (SIGSTOP): its presence goes not alive; the step timeout is held.
    w.table.set_alive(w.logger, false);
    plant.on_peers(clock.now, out);
    EXPECT_EQ(counters.holds, 1u);
    for (int i = 0; i < 100; ++i) {
        clock.advance(0.25);
        plant.on_tick(clock.now, out);
    }
    EXPECT_FALSE(terminal().has_value()) << "held for 25 s, not aborted";
    // It runs again: the run goes on, the answer is still awaited with a fresh timeout.
    w.table.set_alive(w.logger, true);
    plant.on_peers(clock.now, out);
    plant.on_command(command_for(last_state(), 0.0, 600.0), clock.now, out);
    EXPECT_EQ(last_state().step, 2);
    EXPECT_NEAR(counters.held_s, 25.0, 1e-6);
    // Now it is gone (its participant left): what it missed is lost, the run ends ABORTED.
    w.leave(w.logger);
    plant.on_peers(clock.now, out);
    const auto e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, hp::event_kind::aborted);
    EXPECT_NE(e->reason.find("logger 'logger' lost at step 2"), std::string::npos) << e->reason;
    // And the next run waits for a logger.
    out.clear();
    plant.on_control(start_of(2), clock.now, out);
    EXPECT_TRUE(states().empty());
}

TEST_F(plant_fixture, commander_fault_ends_after_the_next_state_and_bad_control_faults)
{
    w.link_all();
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    const auto s0 = last_state();
    // The FAULT may come before or after the command that answers the same state.
    plant.on_event(event_of(s0, hp::event_kind::fault, "pilot"), clock.now, out);
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::waiting);
    plant.on_command(command_for(s0, 0.0, 0.0), clock.now, out);
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::idle);
    EXPECT_EQ(last_state().step, 1);

    out.clear();
    auto bad = start_of(2);
    bad.dt_s = -1.0;
    plant.on_control(bad, clock.now, out);
    const auto e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, hp::event_kind::fault);
    EXPECT_EQ(e->reason, "invalid RunControl: dt = -1 s must be in (0, 10]");
    EXPECT_EQ(counters.controls_rejected, 1u);
}

// Found by samples_fuzz: a finite but huge step timeout, or a warp so small that a real-time
// step lasts longer than the wall clock can count, used to go into the plant's deadlines (an
// out-of-range double to nanoseconds conversion, undefined behaviour).
TEST_F(plant_fixture, waits_beyond_a_day_of_wall_time_are_an_invalid_control)
{
    w.link_all();
    auto plant = make();
    auto slow = start_of(1);
    slow.step_timeout_s = 1e300;
    plant.on_control(slow, clock.now, out);
    auto e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, hp::event_kind::fault);
    EXPECT_EQ(e->reason, "invalid RunControl: step_timeout_s = 1e+300 must be in (0, 86400]");
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::idle);
    EXPECT_FALSE(plant.next_deadline().has_value());

    out.clear();
    auto crawl = start_of(2, 0.0, hp::step_mode::realtime);
    crawl.warp = 1e-300;
    plant.on_control(crawl, clock.now, out);
    e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, hp::event_kind::fault);
    EXPECT_EQ(e->reason,
        "invalid RunControl: warp = 1e-300 makes a step last 1e+299 s of wall time (dt / warp "
        "must be at most 86400 s)");
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::idle);
    EXPECT_EQ(counters.controls_rejected, 2u);

    // Likewise a time limit the sim clock's nanoseconds could not reach (found reading the same
    // check: such a run would overflow t = k·dt before it ended).
    out.clear();
    auto endless = start_of(5);
    endless.time_limit_s = 1e300;
    plant.on_control(endless, clock.now, out);
    e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->reason, "invalid RunControl: time_limit_s = 1e+300 must be in (0, 9.2e+09]");
    EXPECT_EQ(counters.controls_rejected, 3u);

    // The bounds themselves are runs: a day of step timeout, a step of a day in real time.
    out.clear();
    auto day = start_of(3);
    day.step_timeout_s = hp::max_wall_wait_s;
    plant.on_control(day, clock.now, out);
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::waiting);
    ASSERT_EQ(states().size(), 1u);
    day.action = hp::run_action::stop;
    plant.on_control(day, clock.now, out);
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::idle);

    out.clear();
    auto daily = start_of(4, 0.0, hp::step_mode::realtime);
    daily.warp = daily.dt_s / hp::max_wall_wait_s;
    plant.on_control(daily, clock.now, out);
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::realtime);
    const auto next = plant.next_deadline();
    ASSERT_TRUE(next.has_value());
    EXPECT_NEAR(hp::to_seconds(*next - clock.now), hp::max_wall_wait_s, 1e-6);
    EXPECT_EQ(counters.controls_rejected, 3u);
}

// Found by samples_fuzz's check that no published ShipState is non-finite: a WaveForce with a
// finite but huge displacement (1.7e308 m each way) was superposed on the next pose, and the
// plant published x = inf. It ends the run FAULT naming the displacement, and every state and
// event the plant sends stays finite.
TEST_F(plant_fixture, a_displacement_that_overflows_the_pose_ends_the_run_fault)
{
    w.link_all();
    auto plant = make();
    plant.on_control(
        start_of(1, 17.0, hp::step_mode::lockstep, hp::sea_condition::waves), clock.now, out);
    const auto s0 = last_state();
    hp::wave_sample wf;
    wf.vessel = s0.vessel;
    wf.run_id = s0.run_id;
    wf.step = s0.step;
    wf.t_s = s0.t_s;
    wf.eta_surge_m = 1.7e308;
    wf.eta_sway_m = -1.7e308;
    plant.on_wave(wf, clock.now, out);
    plant.on_command(command_for(s0, 0.0, 600.0), clock.now, out);
    EXPECT_EQ(plant.current_phase(), hp::plant_vessel::phase::idle);
    const auto e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, hp::event_kind::fault);
    EXPECT_EQ(e->reason,
        "the displacement of WaveForce(0) (surge 1.7e+308 m, sway -1.7e+308 m, yaw 0 rad) makes "
        "the pose non-finite");
    EXPECT_TRUE(hp::finite(e->s));
    for (const auto& s : states()) {
        EXPECT_TRUE(hp::finite(s.s)) << "step " << s.step;
    }
    EXPECT_EQ(states().size(), 1u) << "no state follows the overflowing step";
    EXPECT_EQ(counters.runs_fault, 1u);
}

TEST_F(plant_fixture, non_finite_commands_are_never_integrated)
{
    w.link_all();
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    plant.on_command(command_for(last_state(), std::nan(""), 600.0), clock.now, out);
    EXPECT_EQ(last_state().step, 0);
    EXPECT_EQ(counters.commands_nonfinite, 1u);
    clock.advance(2.01);
    plant.on_tick(clock.now, out);
    const auto e = terminal();
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->reason,
        "no valid ShipCommand from 'pilot' for step 0 within 2.0 s (1 non-finite rejected)");
}

TEST_F(plant_fixture, stop_reset_timeout_and_what_is_ignored)
{
    w.link_all();
    auto plant = make();
    auto rc = start_of(1);
    rc.time_limit_s = 5.0;
    plant.on_control(rc, clock.now, out);
    // Answers for another run, an old step or a future step move nothing.
    auto other = command_for(last_state(), 0.0, 600.0);
    other.run_id = 9;
    plant.on_command(other, clock.now, out);
    auto future = command_for(last_state(), 0.0, 600.0);
    future.step = 5;
    plant.on_command(future, clock.now, out);
    EXPECT_EQ(last_state().step, 0);
    EXPECT_EQ(counters.commands_ignored, 2u);
    while (!terminal()) {
        plant.on_command(command_for(last_state(), 0.0, 600.0), clock.now, out);
    }
    EXPECT_EQ(terminal()->kind, hp::event_kind::timeout);
    EXPECT_EQ(terminal()->step, 50);
    EXPECT_DOUBLE_EQ(terminal()->t_s, 5.0);
    // A replay of the finished run's START (a late joiner sees the latched one) is ignored.
    out.clear();
    plant.on_control(rc, clock.now, out);
    EXPECT_TRUE(out.all<hp::state_sample>().empty());
    // STOP ends an active run with STOPPED; RESET zeroes the vessel.
    plant.on_control(start_of(2, 45.0), clock.now, out);
    hp::run_control stop;
    stop.vessel = "boat1";
    stop.run_id = 2;
    stop.action = hp::run_action::stop;
    plant.on_control(stop, clock.now, out);
    EXPECT_EQ(terminal()->kind, hp::event_kind::stopped);
    EXPECT_EQ(terminal()->reason, "stopped by RunControl");
    stop.action = hp::run_action::reset;
    plant.on_control(stop, clock.now, out);
    EXPECT_EQ(plant.state().psi, 0.0);
}

TEST_F(plant_fixture, a_start_during_a_run_waits_for_its_end_or_supersedes_it)
{
    w.link_all();
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    const auto s0 = last_state();
    // START 2 arrives before the commander's DOCKED of run 1 (two writers, no common order).
    plant.on_control(start_of(2), clock.now, out);
    EXPECT_EQ(plant.run_id(), 1u);
    plant.on_command(command_for(s0, 0.0, 0.0), clock.now, out);
    plant.on_event(event_of(s0, hp::event_kind::docked, "pilot"), clock.now, out);
    EXPECT_EQ(plant.run_id(), 2u) << "run 2 starts as soon as run 1 has ended";
    EXPECT_EQ(last_state().run_id, 2u);
    // START 3 while run 2 goes on and nothing ends it: run 2 is superseded after the grace.
    plant.on_control(start_of(3), clock.now, out);
    clock.advance(0.11);
    plant.on_tick(clock.now, out);
    EXPECT_EQ(plant.run_id(), 3u);
    bool superseded = false;
    for (const auto& e : events()) {
        superseded = superseded || (e.run_id == 2 && e.reason == "superseded by run 3");
    }
    EXPECT_TRUE(superseded);
}

TEST_F(plant_fixture, real_time_steps_on_the_clock_and_drops_a_stale_command_to_rpm_0)
{
    w.link_all();
    auto plant = make();
    auto rc = start_of(1, 0.0, hp::step_mode::realtime);
    rc.step_timeout_s = 0.5;
    plant.on_control(rc, clock.now, out);
    ASSERT_EQ(states().size(), 1u) << "real time does not wait for anyone";
    EXPECT_EQ(*plant.next_deadline(), clock.now + hp::seconds(0.1));
    plant.on_command(command_for(last_state(), 0.1, 600.0), clock.now, out);
    for (int i = 0; i < 10; ++i) {
        clock.advance(0.1);
        plant.on_tick(clock.now, out);
    }
    EXPECT_EQ(last_state().step, 10);
    const double u_driven = last_state().s.u;
    EXPECT_GT(u_driven, 0.0);
    EXPECT_GT(counters.stale_commands, 0u) << "the command went stale after 0.5 s";
    // A late burst: three steps overdue are caught up at once.
    clock.advance(0.3);
    plant.on_tick(clock.now, out);
    EXPECT_EQ(last_state().step, 13);
    // The commander's writer is lost: rpm 0 at once, even with a fresh command just in.
    plant.on_command(command_for(last_state(), 0.1, 600.0), clock.now, out);
    plant.on_commander_lost(clock.now, out);
    const auto stale_before = counters.stale_commands;
    clock.advance(0.1);
    plant.on_tick(clock.now, out);
    EXPECT_EQ(counters.stale_commands, stale_before + 1);
}

TEST_F(plant_fixture, real_time_states_carry_their_measurement_time_and_lockstep_ones_none)
{
    w.link_all();
    std::int64_t utc_ns = 1'700'000'000'000'000'000;
    settings.utc_now_ns = [&] { return utc_ns; };
    auto plant = make();
    plant.on_control(start_of(1, 0.0, hp::step_mode::realtime), clock.now, out);
    EXPECT_EQ(last_state().measured_ns, utc_ns);
    utc_ns += 100'000'000;
    clock.advance(0.1);
    plant.on_tick(clock.now, out);
    EXPECT_EQ(last_state().step, 1);
    EXPECT_EQ(last_state().measured_ns, utc_ns);
    auto lockstep = make();
    out.clear();
    lockstep.on_control(start_of(2), clock.now, out);
    ASSERT_FALSE(states().empty());
    EXPECT_EQ(last_state().measured_ns, 0) << "a lockstep step has no wall time";
}

TEST_F(plant_fixture, a_plant_behind_a_simulated_receiver_refuses_lockstep_runs)
{
    w.link_all();
    settings.realtime_only = true;
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    ASSERT_TRUE(terminal());
    EXPECT_EQ(terminal()->kind, hp::event_kind::fault);
    EXPECT_NE(terminal()->reason.find("simulated receiver"), std::string::npos);
    EXPECT_TRUE(states().empty());
    out.clear();
    plant.on_control(start_of(2, 0.0, hp::step_mode::realtime), clock.now, out);
    EXPECT_EQ(states().size(), 1u);
}

TEST_F(plant_fixture, a_dead_reader_that_dds_has_not_timed_out_holds_the_run_until_it_is_gone)
{
    w.link_all(); // no role is waited for: the logger is a reader like any other
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    plant.on_command(command_for(last_state(), 0.0, 600.0), clock.now, out);
    // SIGKILL: its presence writer's liveliness is lost at once, its endpoints linger.
    w.table.set_alive(w.logger, false);
    plant.on_peers(clock.now, out);
    for (int i = 0; i < 40; ++i) {
        clock.advance(0.25);
        plant.on_tick(clock.now, out);
    }
    EXPECT_FALSE(terminal().has_value()) << "held for 10 s";
    // DDS times it out: gone; it was no recorder of the run, so the run goes on.
    w.leave(w.logger);
    plant.on_peers(clock.now, out);
    plant.on_command(command_for(last_state(), 0.0, 600.0), clock.now, out);
    EXPECT_FALSE(terminal().has_value());
    EXPECT_EQ(last_state().step, 2);
    // The run's own commander going silent is not a hold: the step timeout ends the run.
    w.table.set_alive(w.pilot, false);
    plant.on_peers(clock.now, out);
    clock.advance(2.01);
    plant.on_tick(clock.now, out);
    ASSERT_TRUE(terminal().has_value());
    EXPECT_EQ(terminal()->reason,
        "no ShipCommand from 'pilot' for step 2 within 2.0 s (commander 'pilot' not alive)");
}

TEST_F(plant_fixture, a_stalled_recorder_is_waited_for_before_the_first_state_too)
{
    w.link_all();
    settings.wait_for = {hp::role::logger};
    w.table.set_alive(w.logger, false); // stopped between two runs
    auto plant = make();
    plant.on_control(start_of(1), clock.now, out);
    for (int i = 0; i < 30; ++i) {
        clock.advance(1.0);
        plant.on_tick(clock.now, out);
    }
    EXPECT_TRUE(states().empty());
    EXPECT_FALSE(terminal().has_value()) << "waited 30 s for the stopped logger";
    // It runs again (its next Presence marks it alive): the run starts.
    w.table.set_alive(w.logger, true);
    plant.on_peers(clock.now, out);
    ASSERT_EQ(states().size(), 1u);
    EXPECT_NEAR(counters.held_s, 25.0, 1.0) << "held from the discovery deadline (5 s) on";
    // Gone instead: nothing to wait for, the discovery timeout applies.
    out.clear();
    hp::plant_vessel other("boat2", {}, settings, w.table, counters);
    w.leave(w.logger);
    auto rc = start_of(2);
    rc.vessel = "boat2";
    other.on_control(rc, clock.now, out);
    clock.advance(5.01);
    other.on_tick(clock.now, out);
    ASSERT_TRUE(terminal().has_value());
    EXPECT_EQ(terminal()->reason,
        "not ready within 5.0 s: waiting for logger 'logger' (its ShipState reader not matched "
        "both ways yet)");
}
