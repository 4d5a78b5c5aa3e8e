// The plant and a commander as libraries in one process: a run docks, counters add up, and
// both nodes stop on request. Waitset dispatch here, listener dispatch in the process tests.

#include "harbour/commander/commander_node.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/plant/plant_node.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <numbers>
#include <thread>
#include <vector>

namespace dds = harbour::dds;
using namespace std::chrono_literals;

TEST(plant_commander, compose_in_one_process)
{
    constexpr int domain = 28;
    harbour::plant::plant_options po;
    po.domain = domain;
    po.dispatch = harbour::plant::dispatch::waitset;
    harbour::plant::plant_node plant(po);
    harbour::commander::commander_options co;
    co.domain = domain;
    co.name = "pilot";
    co.listener_dispatch = false;
    const double rudder_max = po.ship.lim.rudder_max_rad;
    harbour::commander::commander_node pilot(co,
        harbour::commander::make_policy([rudder_max](const harbour::dynamics::state& s,
                                            const harbour::guidance::docking_goal& g) {
            return harbour::guidance::pilot_command(s, g, {}, rudder_max);
        }));
    std::thread plant_thread([&] { plant.run(); });
    std::thread pilot_thread([&] { pilot.run(); });

    dds::participant pp(domain);
    dds::topic<harbour_msg_DockingGoal> t_goal(pp);
    dds::topic<harbour_msg_RunControl> t_control(pp);
    dds::topic<harbour_msg_RunEvent> t_event(pp);
    dds::writer<harbour_msg_DockingGoal> w_goal(pp, t_goal, dds::qos::latched());
    dds::writer<harbour_msg_RunControl> w_control(pp, t_control, dds::qos::latched());
    dds::reader<harbour_msg_RunEvent> r_event(pp, t_event, dds::qos::events());
    dds::topic<harbour_msg_ShipState> t_state(pp);
    dds::reader<harbour_msg_ShipState> r_state(pp, t_state, dds::qos::state_stream());
    harbour_msg_DockingGoal g{};
    dds::set_string(g.vessel_id, "boat1");
    g.run_id = 1;
    g.x = 75;
    g.y = 35;
    g.psi = 15 * std::numbers::pi / 180;
    g.tolerance = 0.05;
    w_goal.write(g);
    harbour_msg_RunControl c{};
    dds::set_string(c.vessel_id, "boat1");
    c.run_id = 1;
    c.action = harbour_msg_ACTION_START;
    c.psi0 = 45 * std::numbers::pi / 180;
    c.dt = 0.1;
    c.substeps = 10;
    c.mode = harbour_msg_MODE_LOCKSTEP;
    c.time_limit_s = 400;
    c.step_timeout_s = 2;
    dds::set_string(c.commander, "pilot");
    w_control.write(c);

    dds::read_condition rc(r_event);
    dds::read_condition sc(r_state);
    dds::waitset ws(pp);
    ws.attach(rc, 1);
    ws.attach(sc, 2);
    std::vector<harbour_msg_RunEvent> events;
    std::vector<harbour_msg_ShipState> states;
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    long long docked_step = -1;
    // Until DOCKED at k and the plant's last state, k+1, are both seen: the run is over.
    while (std::chrono::steady_clock::now() < deadline
        && (docked_step < 0 || states.empty() || states.back().step < docked_step + 1)) {
        ws.wait(500ms);
        r_event.take(events);
        r_state.take(states);
        for (const auto& e : events) {
            if (e.kind == harbour_msg_EVENT_DOCKED) {
                docked_step = e.step;
            }
        }
    }
    const bool docked = docked_step >= 0;
    plant.stop();
    pilot.stop();
    plant_thread.join();
    pilot_thread.join();
    ASSERT_TRUE(docked);
    EXPECT_EQ(plant.counters().runs_started, 1u);
    EXPECT_EQ(pilot.counters().docked, 1u);
    // States 0..k were answered once each (k the docked one) and every answer integrated. A
    // state the plant re-sent after a 0.25 s stall is answered again with the same command,
    // which the plant ignores: those repeats are the only extra answers allowed.
    EXPECT_EQ(
        pilot.counters().commands_out - pilot.counters().states_repeated, plant.counters().steps);
    EXPECT_GE(plant.counters().steps, 1050u); // 45° docks after about 110 s
    EXPECT_LE(plant.counters().commands_ignored, pilot.counters().states_repeated);
    EXPECT_LE(pilot.counters().states_repeated, plant.counters().states_resent);
}
