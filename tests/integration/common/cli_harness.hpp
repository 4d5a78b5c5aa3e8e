#pragma once
// The CLI's side of the run protocol, for the suites that drive real plant, pilot, controller and
// wave processes on one DDS domain: latched DockingGoal and RunControl writers, RunEvent and
// ShipState readers on one waitset, and what they have received. A suite derives to add its own
// topics: it watch()es their read conditions and takes their samples in its drain().

#include "harbour/dds/dds.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace harbour::test {

inline constexpr double deg = std::numbers::pi / 180.0;

// A run to START; its goal is always the berth at (75 m, 35 m, 15°).
struct run_spec {
    std::string vessel = "boat1";
    std::uint32_t run_id = 1;
    double heading_deg = 0;
    double u0 = 0; // initial surge (m/s)
    harbour_msg_StepMode mode = harbour_msg_MODE_LOCKSTEP;
    double warp = 1.0;
    double time_limit_s = 400;
    double step_timeout_s = 2.0;
    std::string commander = "pilot";
    double tolerance = 0.05; // of the docking goal
};

class cli_harness {
public:
    // `max_wait` bounds each waitset wait in pump_until (dds::forever: up to the deadline).
    explicit cli_harness(int domain, std::chrono::nanoseconds max_wait = dds::forever)
        : pp_(domain)
        , t_goal_(pp_)
        , t_control_(pp_)
        , t_event_(pp_)
        , t_state_(pp_)
        , w_goal_(pp_, t_goal_, dds::qos::latched())
        , w_control_(pp_, t_control_, dds::qos::latched())
        , r_event_(pp_, t_event_, dds::qos::events())
        , r_state_(pp_, t_state_, dds::qos::state_stream())
        , c_event_(r_event_)
        , c_state_(r_state_)
        , ws_(pp_)
        , max_wait_(max_wait)
    {
        ws_.attach(c_event_, 1);
        ws_.attach(c_state_, 2);
    }
    cli_harness(const cli_harness&) = delete;
    cli_harness& operator=(const cli_harness&) = delete;
    virtual ~cli_harness() = default;

    // Publishes the goal and a START for `r`: calm water, seed 1, dt 0.1 s in 10 substeps;
    // `edit` may change the RunControl before it is written (a sea state, another seed).
    template <class Edit> void start(const run_spec& r, Edit edit)
    {
        harbour_msg_DockingGoal g{};
        dds::set_string(g.vessel_id, r.vessel);
        g.run_id = r.run_id;
        g.x = 75.0;
        g.y = 35.0;
        g.psi = 15.0 * deg;
        g.tolerance = r.tolerance;
        w_goal_.write(g);
        harbour_msg_RunControl c{};
        dds::set_string(c.vessel_id, r.vessel);
        c.run_id = r.run_id;
        c.action = harbour_msg_ACTION_START;
        c.psi0 = r.heading_deg * deg;
        c.u0 = r.u0;
        c.condition = harbour_msg_CONDITION_CALM;
        dds::set_string(c.waves.model, "calm");
        c.seed = 1;
        c.dt = 0.1;
        c.substeps = 10;
        c.mode = r.mode;
        c.warp = r.warp;
        c.time_limit_s = r.time_limit_s;
        c.step_timeout_s = r.step_timeout_s;
        dds::set_string(c.commander, r.commander);
        edit(c);
        w_control_.write(c);
    }
    void start(const run_spec& r)
    {
        start(r, [](harbour_msg_RunControl&) {});
    }

    // Publishes a STOP for run `run_id` of `vessel`.
    void stop(std::uint32_t run_id, const std::string& vessel = "boat1")
    {
        harbour_msg_RunControl c{};
        dds::set_string(c.vessel_id, vessel);
        c.run_id = run_id;
        c.action = harbour_msg_ACTION_STOP;
        w_control_.write(c);
    }

    // Takes what the readers hold until pred() holds (true) or the timeout passes (false).
    template <class P> bool pump_until(P pred, std::chrono::milliseconds timeout)
    {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            drain();
            if (pred()) {
                return true;
            }
            const auto now = std::chrono::steady_clock::now();
            if (now >= deadline) {
                return false;
            }
            ws_.wait(std::min<std::chrono::nanoseconds>(deadline - now, max_wait_));
        }
    }

    // The first event of run `run` other than STARTED: of any vessel, or of `vessel`.
    std::optional<harbour_msg_RunEvent> terminal(std::uint32_t run) const
    {
        return first_terminal(std::nullopt, run);
    }
    std::optional<harbour_msg_RunEvent> terminal(const std::string& vessel, std::uint32_t run) const
    {
        return first_terminal(vessel, run);
    }

    // Pumps until run `run` has ended (or the timeout passes), then terminal().
    std::optional<harbour_msg_RunEvent> wait_terminal(
        std::uint32_t run, std::chrono::milliseconds timeout)
    {
        pump_until([&] { return terminal(run).has_value(); }, timeout);
        return terminal(run);
    }
    std::optional<harbour_msg_RunEvent> wait_terminal(
        const std::string& vessel, std::uint32_t run, std::chrono::milliseconds timeout)
    {
        pump_until([&] { return terminal(vessel, run).has_value(); }, timeout);
        return terminal(vessel, run);
    }

    const std::vector<harbour_msg_RunEvent>& events() const { return events_; }
    const std::vector<harbour_msg_ShipState>& all_states() const { return states_; }

protected:
    dds::participant& participant() { return pp_; }
    dds::topic<harbour_msg_ShipState>& state_topic() { return t_state_; }
    void watch(const dds::read_condition& c, dds_attach_t token) { ws_.attach(c, token); }

    // Takes every sample the readers hold; a suite with readers of its own takes theirs after.
    virtual void drain()
    {
        r_event_.take(events_);
        r_state_.take(states_);
    }

    // The samples of run `run` (of any vessel, or of `vessel`), in the order they came.
    template <class T>
    static std::vector<T> of_run(const std::vector<T>& all, std::uint32_t run,
        const std::optional<std::string>& vessel = std::nullopt)
    {
        std::vector<T> out;
        for (const auto& s : all) {
            if (s.run_id == run && (!vessel || dds::get_string(s.vessel_id) == *vessel)) {
                out.push_back(s);
            }
        }
        return out;
    }

private:
    std::optional<harbour_msg_RunEvent> first_terminal(
        const std::optional<std::string>& vessel, std::uint32_t run) const
    {
        for (const auto& e : events_) {
            if (e.run_id == run && e.kind != harbour_msg_EVENT_STARTED
                && (!vessel || dds::get_string(e.vessel_id) == *vessel)) {
                return e;
            }
        }
        return std::nullopt;
    }

    dds::participant pp_;
    dds::topic<harbour_msg_DockingGoal> t_goal_;
    dds::topic<harbour_msg_RunControl> t_control_;
    dds::topic<harbour_msg_RunEvent> t_event_;
    dds::topic<harbour_msg_ShipState> t_state_;
    dds::writer<harbour_msg_DockingGoal> w_goal_;
    dds::writer<harbour_msg_RunControl> w_control_;
    dds::reader<harbour_msg_RunEvent> r_event_;
    dds::reader<harbour_msg_ShipState> r_state_;
    dds::read_condition c_event_;
    dds::read_condition c_state_;
    dds::waitset ws_;
    std::chrono::nanoseconds max_wait_;
    std::vector<harbour_msg_RunEvent> events_;
    std::vector<harbour_msg_ShipState> states_;
};

} // namespace harbour::test
