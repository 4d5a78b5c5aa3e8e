#pragma once
// The driving side of the run protocol, for the suites that drive real plant, pilot, controller
// and wave processes on one DDS domain: latched DockingGoal and RunControl writers, RunEvent and
// ShipState readers, and what they have received — on the one node loop every harbour process
// runs (dds::node), with a Presence so that a plant counts this participant as the ShipState
// reader it is (and as commander or wave provider when a suite plays one: announce()). A suite
// derives to add its own topics: it watch()es their read conditions and takes their samples in
// its drain().

#include "harbour/dds/dds.hpp"
#include "harbour/node/presence.hpp"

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
    // `max_wait` bounds each wait in pump_until (dds::forever: up to the deadline). `name` is the
    // Presence name: a suite that plays the commander uses the name its runs give as
    // RunControl.commander.
    explicit cli_harness(
        int domain, std::chrono::nanoseconds max_wait = dds::forever, std::string name = "test")
        : n_(domain)
        , t_goal_(n_.pp())
        , t_control_(n_.pp())
        , t_event_(n_.pp())
        , t_state_(n_.pp())
        , w_goal_(n_.pp(), t_goal_, dds::qos::latched())
        , w_control_(n_.pp(), t_control_, dds::qos::latched())
        , r_event_(n_.pp(), t_event_, dds::qos::events())
        , r_state_(n_.pp(), t_state_, dds::qos::state_stream())
        , c_event_(r_event_)
        , c_state_(r_state_)
        , presence_(n_, std::move(name), protocol::role_bit(protocol::role::client), "")
        , max_wait_(max_wait)
    {
        presence_.add(protocol::endpoint::event_reader, r_event_);
        presence_.add(protocol::endpoint::state_reader, r_state_);
        // As the CLI does: the processes' Presence then says when their RunControl and
        // DockingGoal readers are linked to these writers (peers()).
        presence_.add(protocol::endpoint::control_writer, w_control_);
        presence_.add(protocol::endpoint::goal_writer, w_goal_);
        watch(c_event_, 1);
        watch(c_state_, 2);
        if (max_wait_ != dds::forever) {
            n_.on_timer([](std::chrono::steady_clock::time_point) {},
                [this] { return std::chrono::steady_clock::now() + max_wait_; });
        }
    }
    cli_harness(const cli_harness&) = delete;
    cli_harness& operator=(const cli_harness&) = delete;
    virtual ~cli_harness() { n_.close(); }

    // Publishes the goal and a START for `r`: calm water, seed 1, dt 0.1 s in 10 substeps;
    // `edit` may change the RunControl before it is written (a sea state, another seed).
    template <class Edit> void start(const run_spec& r, Edit edit)
    {
        announce_now();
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

    // Runs the node loop, taking what the readers hold, until pred() holds (true) or the timeout
    // passes (false).
    template <class P> bool pump_until(P pred, std::chrono::milliseconds timeout)
    {
        announce_now();
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        const bool ok = n_.run_until(
            [&] {
                drain();
                return pred();
            },
            deadline);
        auto lock = n_.lock();
        drain();
        return ok || pred();
    }

    // The first event of run `run` other than STARTED and LOGGED: of any vessel, or of `vessel`.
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
    // What the other processes announced and which of their endpoints are linked (read it in a
    // pump_until predicate, which runs under the node's lock).
    const protocol::peer_table& peers() const { return presence_.peers(); }
    const std::vector<harbour_msg_ShipState>& all_states() const { return states_; }

protected:
    const dds::participant& participant() const { return n_.pp(); }
    dds::topic<harbour_msg_ShipState>& state_topic() { return t_state_; }
    // Takes what the readers hold whenever `c` triggers (the token is kept for old callers).
    void watch(const dds::read_condition& c, dds_attach_t token)
    {
        (void)token;
        n_.on_trigger(c, [this] { drain(); });
    }
    // A role this participant plays and one of its endpoints (endpoint::* bit), announced in its
    // Presence: a commander's ShipCommand writer, a wave provider's WaveForce writer.
    template <class E> void announce(protocol::role r, std::uint32_t bit, const E& endpoint)
    {
        roles_ |= protocol::role_bit(r);
        presence_.add(bit, endpoint);
        auto lock = n_.lock();
        presence_.set_roles(roles_);
    }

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
    void announce_now()
    {
        if (!announced_) {
            announced_ = true;
            presence_.start();
        }
    }

    std::optional<harbour_msg_RunEvent> first_terminal(
        const std::optional<std::string>& vessel, std::uint32_t run) const
    {
        for (const auto& e : events_) {
            if (e.run_id == run && e.kind != harbour_msg_EVENT_STARTED
                && e.kind != harbour_msg_EVENT_LOGGED
                && (!vessel || dds::get_string(e.vessel_id) == *vessel)) {
                return e;
            }
        }
        return std::nullopt;
    }

    dds::node n_;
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
    node::presence_link presence_;
    std::uint32_t roles_ = protocol::role_bit(protocol::role::client);
    bool announced_ = false;
    std::chrono::nanoseconds max_wait_;
    std::vector<harbour_msg_RunEvent> events_;
    std::vector<harbour_msg_ShipState> states_;
};

} // namespace harbour::test
