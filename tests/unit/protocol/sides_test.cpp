// The commander and wave-provider sides, the freshness guard and the readiness check, without DDS.

#include "harbour/common/error.hpp"
#include "harbour/protocol/commander_run.hpp"
#include "harbour/protocol/freshness.hpp"
#include "harbour/protocol/peers.hpp"
#include "harbour/protocol/wave_run.hpp"
#include "protocol_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hp = harbour::protocol;
using namespace harbour::protocol::test;

namespace {

hp::state_sample state_at(std::uint32_t run, std::int64_t step, double x = 0.0, double y = 0.0,
    double psi = 0.0, const std::string& vessel = "boat1")
{
    hp::state_sample s;
    s.vessel = vessel;
    s.run_id = run;
    s.step = step;
    s.t_s = 0.1 * static_cast<double>(step);
    s.s.x = x;
    s.s.y = y;
    s.s.psi = psi;
    return s;
}

// Counts its calls; rudder = the step number, so answers can be told apart.
struct counting_policy : hp::policy {
    int calls = 0;
    bool throw_next = false;
    harbour::dynamics::command command(
        const harbour::dynamics::state&, const harbour::guidance::docking_goal&) override
    {
        return {};
    }
    harbour::dynamics::command command_at(const hp::step_info& info,
        const harbour::dynamics::state&, const harbour::guidance::docking_goal&) override
    {
        ++calls;
        if (throw_next) {
            throw harbour::common::domain_error("network output is NaN");
        }
        return {0.001 * static_cast<double>(info.step), 500.0};
    }
};

struct commander_fixture : ::testing::Test {
    counting_policy policy;
    hp::commander_side side{hp::commander_settings{}, &policy};
    hp::actions out;

    void feed(std::initializer_list<hp::state_sample> states)
    {
        std::vector<hp::arrived_state> a;
        for (const auto& s : states) {
            a.push_back({s, 0.0});
        }
        side.on_states(a, out);
    }
    std::vector<hp::command_sample> commands() const { return out.all<hp::command_sample>(); }
    std::vector<hp::run_event> events() const { return out.all<hp::run_event>(); }
};

} // namespace

TEST_F(commander_fixture, answers_each_state_and_docks_at_the_first_docked_state)
{
    side.on_goal(hp::goal_sample{"boat1", 0, {}}, out);
    feed({state_at(1, 0)});
    ASSERT_EQ(commands().size(), 1u);
    EXPECT_EQ(commands()[0].step, 0);
    EXPECT_DOUBLE_EQ(commands()[0].c.rpm, 500.0);
    // At the berth: rpm 0, rudder 0, DOCKED with that state, nothing answered after it.
    feed({state_at(1, 1, 75.0, 35.0, 15.0 * deg)});
    ASSERT_EQ(commands().size(), 2u);
    EXPECT_DOUBLE_EQ(commands()[1].c.rpm, 0.0);
    ASSERT_EQ(events().size(), 1u);
    EXPECT_EQ(events()[0].kind, hp::event_kind::docked);
    EXPECT_EQ(events()[0].step, 1);
    EXPECT_EQ(events()[0].origin, "pilot");
    feed({state_at(1, 2, 75.0, 35.0, 15.0 * deg)});
    EXPECT_EQ(commands().size(), 2u);
    EXPECT_EQ(policy.calls, 1);
}

TEST_F(commander_fixture, a_state_sent_again_gets_the_same_answer_without_asking_twice)
{
    side.on_goal(hp::goal_sample{"boat1", 1, {}}, out);
    feed({state_at(1, 0)});
    feed({state_at(1, 1)});
    feed({state_at(1, 1)}); // the plant re-sent it
    feed({state_at(1, 0)}); // an old one, out of order
    ASSERT_EQ(commands().size(), 3u);
    EXPECT_EQ(commands()[2].step, 1);
    EXPECT_DOUBLE_EQ(commands()[2].c.rudder_rad, commands()[1].c.rudder_rad);
    EXPECT_EQ(policy.calls, 2);
    EXPECT_EQ(side.counters().states_repeated, 1u);
    EXPECT_EQ(side.counters().states_ignored, 1u);
}

TEST_F(commander_fixture, a_state_before_its_goal_waits_and_other_commanders_runs_are_left)
{
    feed({state_at(1, 0)});
    EXPECT_TRUE(commands().empty());
    side.on_goal(hp::goal_sample{"boat1", 1, {}}, out);
    ASSERT_EQ(commands().size(), 1u);
    auto rc = start_of(2);
    rc.commander = "controller";
    side.on_control(rc, out);
    feed({state_at(2, 0)});
    EXPECT_EQ(commands().size(), 1u);
}

TEST_F(commander_fixture, a_runs_last_states_keep_its_goal_when_the_next_goal_came_first)
{
    // A shadow commander, which no step waits for: run 2's goal (another berth) reaches it
    // before run 1's last states. Those are still answered, and judged, with run 1's goal.
    hp::commander_settings shadow;
    shadow.answer_every_state = true;
    hp::commander_side side_2{shadow, &policy};
    harbour::guidance::docking_goal far;
    far.x_m = 10.0;
    far.y_m = 10.0;
    side_2.on_goal(hp::goal_sample{"boat1", 1, {}}, out);
    std::vector<hp::arrived_state> first{{state_at(1, 0), 0.0}};
    side_2.on_states(first, out);
    side_2.on_goal(hp::goal_sample{"boat1", 2, far}, out);
    std::vector<hp::arrived_state> rest{{state_at(1, 1), 0.0},
        {state_at(1, 2, 75.0, 35.0, 15.0 * deg), 0.0},
        {state_at(2, 0, 10.0, 10.0, 15.0 * deg), 0.0}};
    side_2.on_states(rest, out);
    const auto c = commands();
    ASSERT_EQ(c.size(), 4u);
    EXPECT_EQ(c[1].run_id, 1u);
    EXPECT_EQ(c[1].step, 1);
    EXPECT_DOUBLE_EQ(c[1].c.rpm, 500.0);
    // Run 1 docks at its own berth, run 2 at the other one.
    ASSERT_EQ(events().size(), 2u);
    EXPECT_EQ(events()[0].run_id, 1u);
    EXPECT_EQ(events()[0].kind, hp::event_kind::docked);
    EXPECT_EQ(events()[0].step, 2);
    EXPECT_EQ(events()[1].run_id, 2u);
    EXPECT_EQ(events()[1].kind, hp::event_kind::docked);
    EXPECT_EQ(side_2.counters().waited_for_goal, 0u);
}

TEST_F(commander_fixture, policy_failure_and_bad_inputs_fault_with_rpm_0)
{
    side.on_goal(hp::goal_sample{"boat1", 0, {}}, out);
    policy.throw_next = true;
    feed({state_at(1, 0)});
    ASSERT_EQ(commands().size(), 1u);
    EXPECT_DOUBLE_EQ(commands()[0].c.rpm, 0.0);
    ASSERT_EQ(events().size(), 1u);
    EXPECT_EQ(events()[0].kind, hp::event_kind::fault);
    EXPECT_EQ(events()[0].reason, "network output is NaN");
    policy.throw_next = false;
    feed({state_at(2, 0, std::nan(""))});
    ASSERT_EQ(events().size(), 2u);
    EXPECT_NE(events()[1].reason.find("non-finite ShipState"), std::string::npos);
}

TEST_F(commander_fixture, absolute_tolerances_of_the_goal_decide_docking_and_negative_ones_fault)
{
    // A berth at 0° heading: 5 % of 0° allows no heading error, the goal's 0.75° does.
    harbour::guidance::docking_goal g{60.0, 20.0, 0.0, 0.05};
    g.tolerance_x_m = 3.75;
    g.tolerance_y_m = 1.75;
    g.tolerance_psi_rad = 0.75 * deg;
    side.on_goal(hp::goal_sample{"boat1", 1, g}, out);
    feed({state_at(1, 0, 60.0 - 3.8, 20.0, 0.0)}); // 3.8 m short: steered on
    EXPECT_TRUE(events().empty());
    feed({state_at(1, 1, 60.0 - 3.7, 20.0 + 1.7, 0.7 * deg)});
    ASSERT_EQ(events().size(), 1u);
    EXPECT_EQ(events()[0].kind, hp::event_kind::docked);
    g.tolerance_y_m = -1.0;
    side.on_goal(hp::goal_sample{"boat1", 2, g}, out);
    feed({state_at(2, 0, 60.0, 20.0, 0.0)});
    ASSERT_EQ(events().size(), 2u);
    EXPECT_EQ(events()[1].kind, hp::event_kind::fault);
    EXPECT_NE(events()[1].reason.find("invalid DockingGoal"), std::string::npos);
}

TEST_F(commander_fixture, no_state_is_answered_rpm_0_with_the_rudder_held_in_any_mode)
{
    side.on_goal(hp::goal_sample{"boat1", 0, {}}, out);
    const auto arrive = [&](hp::state_sample s, std::optional<double> age) {
        std::vector<hp::arrived_state> a{{std::move(s), age}};
        side.on_states(a, out);
    };
    arrive(state_at(1, 0), 0.01);
    arrive(state_at(1, 1), 0.01);
    const double steered = commands().back().c.rudder_rad;
    ASSERT_GT(steered, 0.0);
    // A feed that lost its fix: pose not valid, values meaningless (even at the berth, or NaN).
    auto lost = state_at(1, 2, 75.0, 35.0, 15.0 * deg);
    lost.valid = hp::valid_velocity;
    arrive(lost, 0.01);
    auto nan_pose = state_at(1, 3, std::nan(""));
    nan_pose.valid = hp::valid_velocity;
    arrive(nan_pose, 0.01);
    // Too old by its measurement time, whatever the run's mode.
    arrive(state_at(1, 4), 0.8);
    // No measurement time (a lockstep step): never stale.
    arrive(state_at(1, 5), std::nullopt);
    const auto c = commands();
    ASSERT_EQ(c.size(), 6u);
    for (std::size_t k = 2; k <= 4; ++k) {
        EXPECT_DOUBLE_EQ(c[k].c.rpm, 0.0) << "step " << k;
        EXPECT_DOUBLE_EQ(c[k].c.rudder_rad, steered) << "held, step " << k;
    }
    EXPECT_DOUBLE_EQ(c[5].c.rpm, 500.0);
    EXPECT_TRUE(events().empty()) << "neither DOCKED nor FAULT on no state";
    EXPECT_EQ(policy.calls, 3);
    EXPECT_EQ(side.counters().no_state, 3u);
    EXPECT_EQ(side.counters().stale, 1u);
    int said = 0;
    for (const auto& l : out.all<hp::log_line>()) {
        said += l.text.find("no state") != std::string::npos;
    }
    EXPECT_EQ(said, 1) << "said once per stretch";
    // Old, but measured at the berth: the boat was there, so it docked.
    arrive(state_at(1, 6, 75.0, 35.0, 15.0 * deg), 0.8);
    ASSERT_EQ(events().size(), 1u);
    EXPECT_EQ(events()[0].kind, hp::event_kind::docked);
    EXPECT_EQ(events()[0].step, 6);
}

TEST_F(commander_fixture, a_policy_that_needs_only_the_pose_steers_without_velocity)
{
    struct pose_only : counting_policy {
        hp::state_needs needs(std::string_view) const override { return {true, false}; }
    } p;
    hp::commander_side pose_side{hp::commander_settings{}, &p};
    pose_side.on_goal(hp::goal_sample{"boat1", 0, {}}, out);
    auto s = state_at(1, 0);
    s.valid = hp::valid_pose;
    std::vector<hp::arrived_state> a{{s, 0.0}};
    pose_side.on_states(a, out);
    ASSERT_EQ(commands().size(), 1u);
    EXPECT_DOUBLE_EQ(commands()[0].c.rpm, 500.0);
    // The default policy needs velocity too.
    side.on_goal(hp::goal_sample{"boat1", 0, {}}, out);
    side.on_states(a, out);
    ASSERT_EQ(commands().size(), 2u);
    EXPECT_DOUBLE_EQ(commands()[1].c.rpm, 0.0);
}

TEST_F(commander_fixture, of_a_batch_only_the_newest_state_per_vessel_is_answered)
{
    side.on_goal(hp::goal_sample{"boat1", 0, {}}, out);
    side.on_goal(hp::goal_sample{"boat2", 0, {}}, out);
    feed({state_at(1, 0), state_at(1, 1), state_at(7, 0, 0, 0, 0, "boat2"), state_at(1, 2)});
    ASSERT_EQ(commands().size(), 2u);
    EXPECT_EQ(commands()[0].step, 2);
    EXPECT_EQ(commands()[0].vessel, "boat1");
    EXPECT_EQ(commands()[1].vessel, "boat2");
    EXPECT_EQ(side.counters().states_skipped, 2u);
}

TEST(wave_side, answers_in_waves_only_removes_its_own_displacement_and_repeats)
{
    hp::wave_side side(hp::wave_settings{});
    hp::actions out;
    side.on_control(start_of(1), out);
    side.on_state(state_at(1, 0), out);
    EXPECT_TRUE(out.all<hp::wave_sample>().empty()) << "calm runs get no wave forces";
    // A state that overtakes its START waits for it.
    side.on_state(state_at(2, 0), out);
    EXPECT_TRUE(out.all<hp::wave_sample>().empty());
    side.on_control(start_of(2, 0.0, hp::step_mode::lockstep, hp::sea_condition::waves), out);
    auto forces = out.all<hp::wave_sample>();
    ASSERT_EQ(forces.size(), 1u);
    EXPECT_EQ(forces[0].step, 0);
    EXPECT_NE(forces[0].mean.x_n, 0.0);
    // State 1 carries eta of force 0; the same pose minus it must give the force at the origin.
    side.on_state(state_at(2, 1, forces[0].eta_surge_m, forces[0].eta_sway_m), out);
    side.on_state(state_at(2, 1, forces[0].eta_surge_m, forces[0].eta_sway_m), out);
    forces = out.all<hp::wave_sample>();
    ASSERT_EQ(forces.size(), 3u);
    EXPECT_EQ(side.counters().states_repeated, 1u);
    EXPECT_DOUBLE_EQ(forces[2].mean.x_n, forces[1].mean.x_n);
    // Bad parameters: FAULT naming them.
    auto bad = start_of(3, 0.0, hp::step_mode::lockstep, hp::sea_condition::waves);
    bad.waves.amplitude_m = -1.0;
    side.on_control(bad, out);
    const auto events = out.all<hp::run_event>();
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].kind, hp::event_kind::fault);
    EXPECT_NE(events[0].reason.find("bad wave parameters"), std::string::npos);
}

// Found by samples_fuzz: a finite sim time beyond what the sim clock holds (±9.2e9 s) went into
// the nanosecond conversion (undefined behaviour); it is a FAULT like a non-finite one.
TEST(wave_side, a_sim_time_beyond_the_sim_clock_ends_the_run_fault)
{
    hp::wave_side side(hp::wave_settings{});
    hp::actions out;
    side.on_control(start_of(1, 0.0, hp::step_mode::lockstep, hp::sea_condition::waves), out);
    side.on_state(state_at(1, 0), out);
    ASSERT_EQ(out.all<hp::wave_sample>().size(), 1u);
    auto far = state_at(1, 1);
    far.t_s = -2.46e269;
    side.on_state(far, out);
    const auto events = out.all<hp::run_event>();
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].kind, hp::event_kind::fault);
    EXPECT_EQ(events[0].step, 1);
    EXPECT_EQ(events[0].reason,
        "wave forces for step 1: wave model: sim time -2.46e+269 s is beyond the sim clock's "
        "±9.2e+09 s");
    EXPECT_EQ(side.counters().faults, 1u);
    // The run is over for the provider: later states get no answer.
    side.on_state(state_at(1, 2), out);
    EXPECT_EQ(out.all<hp::wave_sample>().size(), 1u);
    EXPECT_TRUE(harbour::common::sim_duration::representable(9.1e9));
    EXPECT_FALSE(harbour::common::sim_duration::representable(9.3e9));
    EXPECT_FALSE(harbour::common::sim_duration::representable(std::nan("")));
}

// Found by samples_fuzz: finite wave parameters whose forces overflow (a regular wave 1e180 m
// high) were answered with infinite forces, which the plant rejects; the run then ended ABORTED
// for a silent wave provider. It ends FAULT naming the response, and nothing non-finite is sent.
TEST(wave_side, a_non_finite_response_ends_the_run_fault_and_is_never_sent)
{
    hp::wave_side side(hp::wave_settings{});
    hp::actions out;
    auto rc = start_of(1, 0.0, hp::step_mode::lockstep, hp::sea_condition::waves);
    rc.waves.amplitude_m = 4.72e180;
    side.on_control(rc, out);
    side.on_state(state_at(1, 0), out);
    EXPECT_TRUE(out.all<hp::wave_sample>().empty());
    const auto events = out.all<hp::run_event>();
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].kind, hp::event_kind::fault);
    EXPECT_EQ(
        events[0].reason.rfind("wave forces for step 0: wave model: non-finite response (X ", 0),
        0u)
        << events[0].reason;
    EXPECT_EQ(side.counters().faults, 1u);
    EXPECT_EQ(side.counters().forces_out, 0u);
}

TEST(freshness_guard, tells_each_change_once)
{
    sim_clock clock;
    hp::freshness_guard g(hp::seconds(0.5));
    EXPECT_FALSE(g.check(clock.now));
    EXPECT_EQ(g.last_change(), hp::freshness_guard::change::none);
    g.on_sample(clock.now);
    EXPECT_TRUE(g.check(clock.now));
    EXPECT_EQ(g.last_change(), hp::freshness_guard::change::became_fresh);
    clock.advance(0.4);
    EXPECT_TRUE(g.check(clock.now));
    EXPECT_EQ(g.last_change(), hp::freshness_guard::change::none);
    clock.advance(0.2);
    EXPECT_FALSE(g.check(clock.now));
    EXPECT_EQ(g.last_change(), hp::freshness_guard::change::became_stale);
    g.on_sample(clock.now);
    g.on_source_lost();
    EXPECT_FALSE(g.check(clock.now)) << "a lost source is stale at once";
    EXPECT_TRUE(g.check_age(hp::seconds(0.3)));
    EXPECT_FALSE(g.check_age(hp::seconds(0.7)));
}

TEST(peer_table, a_link_needs_both_sides_and_the_check_says_what_is_missing)
{
    world w;
    hp::run_needs needs;
    needs.vessel = "boat1";
    needs.commander = "pilot";
    auto r = w.table.check_plant_run(needs);
    EXPECT_FALSE(r.ready);
    EXPECT_EQ(r.missing, "commander 'pilot' for vessel 'boat1' (none announced)");
    w.link_all();
    r = w.table.check_plant_run(needs);
    EXPECT_TRUE(r.ready) << r.missing;
    ASSERT_EQ(r.answerers.size(), 1u);
    EXPECT_EQ(r.answerers[0], w.pilot);
    // The logger's ShipCommand reader has not matched the pilot's writer on the pilot's side.
    auto p = w.announce(w.pilot, hp::role::commander, "pilot");
    p.matches = {{w.plant, hp::endpoint::state_reader | hp::endpoint::command_writer}};
    w.table.announce(p);
    needs.wait_for = {hp::role::logger};
    r = w.table.check_plant_run(needs);
    EXPECT_FALSE(r.ready);
    EXPECT_EQ(r.missing,
        "logger 'logger' (its ShipCommand reader and 'pilot' not matched both ways yet)");
    // A commander serving another vessel only does not count.
    p.vessel = "boat9";
    p.matches.push_back({w.logger, hp::endpoint::command_writer});
    w.table.announce(p);
    r = w.table.check_plant_run(needs);
    EXPECT_FALSE(r.ready);
    p.vessel.clear();
    w.table.announce(p);
    EXPECT_TRUE(w.table.check_plant_run(needs).ready);
    needs.min_state_readers = 4;
    r = w.table.check_plant_run(needs);
    EXPECT_FALSE(r.ready);
    EXPECT_EQ(r.missing, "4 ShipState readers (3 announced and matched both ways)");
    // Liveness: not alive while announced but silent; gone when no endpoint matches it.
    w.table.set_alive(w.logger, false);
    EXPECT_EQ(w.table.status(w.logger), hp::liveness::not_alive);
    w.leave(w.logger);
    EXPECT_EQ(w.table.status(w.logger), hp::liveness::gone);
    EXPECT_EQ(w.table.describe(w.logger), "logger 'logger'");
}

TEST(peer_table, a_peer_that_shares_no_endpoint_is_judged_by_its_presence)
{
    world w;
    // A trainer reads RunEvents and writes models: none of a status client's endpoints meets it.
    const hp::peer_id trainer = make_id(9);
    w.table.announce(w.announce(trainer, hp::role::trainer, "trainer"));
    EXPECT_EQ(w.table.status(trainer), hp::liveness::gone);
    EXPECT_EQ(w.table.presence_status(trainer), hp::liveness::alive);
    w.table.set_alive(trainer, false); // stopped: its Presence writer's lease ran out
    EXPECT_EQ(w.table.presence_status(trainer), hp::liveness::not_alive);
    w.table.set_alive(trainer, true);
    w.table.remove(trainer); // its Presence disposed: it left
    EXPECT_EQ(w.table.presence_status(trainer), hp::liveness::gone);
}
