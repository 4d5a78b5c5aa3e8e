// The run client on a simulated clock: K vessels kept busy, results in plan order, the logger's
// verdict awaited, and every way a wait ends (timeout, a process's exit, a signal).

#include "harbour/protocol/run_client.hpp"
#include "protocol_fixture.hpp"

#include <gtest/gtest.h>

namespace hp = harbour::protocol;
using namespace harbour::protocol::test;

namespace {

std::vector<hp::planned_run> plan_of(int n, double run_timeout_s = 120.0)
{
    std::vector<hp::planned_run> plan;
    for (int i = 0; i < n; ++i) {
        hp::planned_run p;
        p.control = start_of(static_cast<std::uint32_t>(10 + i), 15.0 * i);
        p.run_timeout_s = run_timeout_s;
        plan.push_back(p);
    }
    return plan;
}

hp::run_event ended(
    const hp::run_control& rc, hp::event_kind kind, std::string origin, std::string reason = {})
{
    hp::run_event e;
    e.vessel = rc.vessel;
    e.run_id = rc.run_id;
    e.kind = kind;
    e.step = 100;
    e.t_s = 10.0;
    e.origin = std::move(origin);
    e.reason = std::move(reason);
    return e;
}

std::vector<hp::run_control> starts(const hp::actions& out)
{
    std::vector<hp::run_control> s;
    for (const auto& c : out.all<hp::run_control>()) {
        if (c.action == hp::run_action::start) {
            s.push_back(c);
        }
    }
    return s;
}

} // namespace

TEST(run_client, keeps_every_vessel_busy_and_reports_in_plan_order)
{
    sim_clock clock;
    hp::client_settings cs;
    cs.vessels = {"boat1", "boat2"};
    hp::run_client client(cs, plan_of(3));
    hp::actions out;
    client.start(clock.now, out);
    auto s = starts(out);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s[0].vessel, "boat1");
    EXPECT_EQ(s[0].run_id, 10u);
    EXPECT_EQ(s[1].vessel, "boat2");
    EXPECT_EQ(out.all<hp::goal_sample>().size(), 2u);
    // Run 11 (boat2) ends first: boat2 takes run 12 at once; nothing is reported before run 10.
    out.clear();
    clock.advance(1.0);
    client.on_event(ended(s[1], hp::event_kind::docked, "pilot"), clock.now, out);
    ASSERT_EQ(starts(out).size(), 1u);
    EXPECT_EQ(starts(out)[0].run_id, 12u);
    EXPECT_EQ(starts(out)[0].vessel, "boat2");
    client.on_event(ended(s[1], hp::event_kind::logged, "logger", "complete"), clock.now, out);
    EXPECT_TRUE(client.take_finished().empty());
    client.on_event(ended(s[0], hp::event_kind::docked, "pilot"), clock.now, out);
    EXPECT_TRUE(client.take_finished().empty()) << "run 10 waits for the logger's verdict";
    client.on_event(
        ended(s[0], hp::event_kind::logged, "logger", "states 5..9 missing"), clock.now, out);
    EXPECT_EQ(client.take_finished(), (std::vector<std::size_t>{0, 1}));
    const auto& r = client.results();
    EXPECT_EQ(r[0].outcome, "DOCKED");
    EXPECT_EQ(r[0].logged_complete, false);
    EXPECT_EQ(r[0].logged_detail, "states 5..9 missing");
    EXPECT_EQ(r[1].logged_complete, true);
    EXPECT_NEAR(r[1].wall_s, 1.0, 1e-9);
    EXPECT_FALSE(client.done());
    auto run12 = starts(out)[0];
    client.on_event(ended(run12, hp::event_kind::timeout, "plant"), clock.now, out);
    client.on_event(ended(run12, hp::event_kind::logged, "logger", "complete"), clock.now, out);
    EXPECT_TRUE(client.done());
    EXPECT_EQ(client.take_finished(), (std::vector<std::size_t>{2}));
    EXPECT_TRUE(client.stop_reason().empty());
}

TEST(run_client, a_run_without_an_end_is_given_up_and_stopped)
{
    sim_clock clock;
    hp::client_settings cs;
    cs.expect_logged = false;
    hp::run_client client(cs, plan_of(2, 5.0));
    hp::actions out;
    client.start(clock.now, out);
    EXPECT_EQ(*client.next_deadline(), clock.now + hp::seconds(5.0));
    clock.advance(5.0);
    out.clear();
    client.on_tick(clock.now, out);
    const auto stops = out.all<hp::run_control>();
    ASSERT_EQ(stops.size(), 1u);
    EXPECT_EQ(stops[0].action, hp::run_action::stop);
    EXPECT_TRUE(client.done()) << "no new run after a run that never ended";
    EXPECT_EQ(client.results()[0].outcome, "ABORTED");
    EXPECT_EQ(client.results()[0].origin, "campaign");
    EXPECT_EQ(client.results()[1].outcome, "-");
    EXPECT_EQ(client.take_finished().size(), 2u);
}

TEST(run_client, a_dead_process_gets_the_plants_verdict_or_a_deadline)
{
    sim_clock clock;
    hp::run_client client(hp::client_settings{}, plan_of(3));
    hp::actions out;
    client.start(clock.now, out);
    const auto first = starts(out)[0];
    client.on_process_exit("pilot", "killed by SIGKILL", false, false, clock.now, out);
    EXPECT_EQ(client.stop_reason(), "pilot (killed by SIGKILL) exited");
    // The plant names the silent commander within its step timeout: that is the result.
    clock.advance(2.0);
    client.on_event(ended(first, hp::event_kind::aborted, "plant", "no ShipCommand from 'pilot'"),
        clock.now, out);
    client.on_process_exit("logger", "exit 0", false, true, clock.now, out);
    EXPECT_TRUE(client.done());
    EXPECT_EQ(client.results()[0].reason, "no ShipCommand from 'pilot'");
    EXPECT_EQ(client.results()[1].outcome, "-");

    // The plant dies: every run going on is given up at once.
    hp::run_client c2(hp::client_settings{}, plan_of(1));
    out.clear();
    c2.start(clock.now, out);
    c2.on_process_exit("plant", "killed by SIGKILL", true, false, clock.now, out);
    EXPECT_TRUE(c2.done());
    EXPECT_EQ(c2.results()[0].reason, "campaign: plant (killed by SIGKILL) exited");
}

TEST(run_client, a_signal_stops_the_runs_going_on)
{
    sim_clock clock;
    hp::run_client client(hp::client_settings{}, plan_of(2));
    hp::actions out;
    client.start(clock.now, out);
    out.clear();
    client.stop("interrupted by signal 2", clock.now, out);
    EXPECT_TRUE(client.done());
    EXPECT_EQ(out.all<hp::run_control>().size(), 1u);
    EXPECT_EQ(client.results()[0].reason, "campaign: interrupted by signal 2");
}

TEST(run_client, the_verdict_may_overtake_the_end_and_history_is_ignored)
{
    sim_clock clock;
    hp::run_client client(hp::client_settings{}, plan_of(1));
    hp::actions out;
    client.start(clock.now, out);
    const auto rc = starts(out)[0];
    auto old = ended(rc, hp::event_kind::docked, "pilot");
    old.run_id = 3; // another campaign's run, from the event history
    client.on_event(old, clock.now, out);
    EXPECT_FALSE(client.done());
    client.on_event(ended(rc, hp::event_kind::logged, "logger", "complete"), clock.now, out);
    client.on_event(ended(rc, hp::event_kind::docked, "pilot"), clock.now, out);
    EXPECT_TRUE(client.done());
    EXPECT_EQ(client.results()[0].logged_complete, true);
}
