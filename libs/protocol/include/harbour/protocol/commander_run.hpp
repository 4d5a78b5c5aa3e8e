#pragma once
// The commander side of the run protocol (docs/protocol.md), for every vessel at once: answers
// every ShipState of a run with the ShipCommand of a policy; at the first state that passes the
// shared docking check (guidance::is_docked against the run's DockingGoal) it answers rpm 0,
// rudder 0, raises DOCKED with that state and answers no later state of the run. A non-finite
// state, an invalid goal, or a policy that throws common::domain_error ends the run with FAULT
// (after a policy failure the state is first answered with rpm 0, rudder 0, so a boat that still
// listens stops driving). A state seen again (the plant re-sends an unanswered one) gets the same
// answer again, without asking the policy twice.
//
// No state. A state the policy cannot steer on — its pose, or a velocity the policy needs, not
// valid, or older than stale_after_s by its own measurement time — is "no state", whatever the
// run's mode and wherever the state came from: answered with rpm 0 and the rudder held where the
// policy last put it, counted, said once per stretch, and never taken as a FAULT (a navigation
// feed that loses its fix is not a broken boat). One whose pose is valid is still checked for
// docking: the boat was at the berth when it was measured. A lockstep state has no measurement
// time and is never stale.
//
// The pilot and the ANN controller are this with different policies. No DDS, no threads.

#include "harbour/protocol/types.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::protocol {

// What is known about the state a policy answers, beyond its values.
struct step_info {
    std::string_view vessel;
    std::uint32_t run_id = 0;
    std::int64_t step = 0;
    double t_s = 0.0; // sim time of the state (s)
    bool realtime = false; // the run's RunControl asked for real time (false if not seen)
    // Wall time from the state's measurement to now (s, ≥ 0): how old the state is when answered.
    // Meaningful on one host or with synchronised clocks; 0 when unknown (a lockstep step).
    double age_s = 0.0;
    // Whether x, y, psi and u, v, r were measured (a GNSS feed may lack some).
    bool pose_valid = true;
    bool velocity_valid = true;
};

// The parts of a state a policy steers on.
struct state_needs {
    bool pose = true; // x, y, psi
    bool velocity = true; // u, v, r
};

// State → command. Called one at a time, never concurrently with itself.
class policy {
public:
    virtual ~policy() = default;
    // What the policy needs of a state of `vessel`; a state lacking it is not given to it.
    virtual state_needs needs(std::string_view vessel) const
    {
        (void)vessel;
        return state_needs{};
    }
    // The command for state `s` of a run heading for `goal`. May throw common::domain_error
    // (the run then ends FAULT with its message).
    virtual dynamics::command command(const dynamics::state& s, const guidance::docking_goal& goal)
        = 0;
    // The same with what is known about the step; this is the one called. The default ignores
    // `info` and calls command().
    virtual dynamics::command command_at(
        const step_info& info, const dynamics::state& s, const guidance::docking_goal& goal)
    {
        (void)info;
        return command(s, goal);
    }
    // A new run begins for `vessel` (its first state arrived).
    virtual void on_run_start(std::string_view vessel, std::uint32_t run_id)
    {
        (void)vessel;
        (void)run_id;
    }
};

// Wraps a plain function as a policy.
std::unique_ptr<policy> make_policy(
    std::function<dynamics::command(const dynamics::state&, const guidance::docking_goal&)> fn);

struct commander_settings {
    std::string name = "pilot"; // origin of its RunEvents; runs naming another commander are left
    std::string vessel; // answer only this vessel; empty: every vessel
    command_source source = command_source::pilot;
    // A state older than this by its measurement time is no state (s).
    double stale_after_s = 0.3;
    // Answer every state of a vessel that arrived together, in order, rather than only the
    // newest: for a commander in shadow, whose answers label each state a run visited and which
    // no step waits for (so it may receive several at once).
    bool answer_every_state = false;
};

struct commander_counters {
    std::uint64_t states_in = 0;
    std::uint64_t states_ignored = 0; // finished run, another commander's run, filtered vessel
    std::uint64_t states_skipped = 0; // real time: superseded by a newer state before answered
    std::uint64_t states_repeated = 0; // a state answered before came again: same answer re-sent
    std::uint64_t waited_for_goal = 0; // states that arrived before their run's DockingGoal
    std::uint64_t no_state = 0; // answered with rpm 0: not valid or stale (see above)
    std::uint64_t stale = 0; // of those, too old by their measurement time
    std::uint64_t commands_out = 0;
    std::uint64_t goals_in = 0;
    std::uint64_t runs = 0;
    std::uint64_t docked = 0;
    std::uint64_t faults = 0;
};

// A state as it arrived, with its age: wall time from its measurement (state_sample::
// measured_ns) to its arrival (s, ≥ 0); none when it has no measurement time.
struct arrived_state {
    state_sample state;
    std::optional<double> age_s;
};

class commander_side {
public:
    // `p` must not be null. Throws std::invalid_argument otherwise.
    commander_side(commander_settings settings, policy* p);

    const commander_settings& settings() const { return settings_; }
    const commander_counters& counters() const { return counters_; }

    void on_control(const run_control& rc, actions& out);
    void on_goal(const goal_sample& g, actions& out);
    // States that arrived together, in arrival order. Every one is checked for docking (none may
    // be skipped); of several states of one vessel only the newest is answered (every one with
    // answer_every_state).
    void on_states(std::span<const arrived_state> states, actions& out);

private:
    struct vessel_memory {
        std::string id;
        // The newest goals, newest last, a few runs deep: the next run's goal may arrive before
        // the last states of the run before it (a shadow, which no step waits for, still has
        // them to answer).
        std::vector<goal_sample> goals;
        std::uint32_t current_run = 0;
        // States of one run to answer once its goal is known: the newest, or with
        // answer_every_state all of them (at most max_pending, the oldest dropped first).
        std::vector<arrived_state> pending;
        // The last answer given, re-sent when the same state comes again.
        bool answered = false;
        std::uint32_t answered_run = 0;
        std::int64_t answered_step = -1;
        dynamics::command answer{};
        double last_rudder_rad = 0.0; // the policy's last rudder in this run, held on no state
        bool no_state = false; // the last state was no state (said once per stretch)
        std::set<std::uint32_t> done; // runs this commander ended (DOCKED/FAULT)
        std::set<std::uint32_t> others; // runs whose RunControl names another commander
        std::set<std::uint32_t> realtime; // runs whose RunControl asked for real time
    };

    bool serves(std::string_view id) const
    {
        return settings_.vessel.empty() || settings_.vessel == id;
    }
    vessel_memory& memory(std::string_view id);
    // The goal of run `run_id` (or one for any run, run id 0); null if none is known.
    static const guidance::docking_goal* goal_for(const vessel_memory& v, std::uint32_t run_id);
    void publish_command(
        vessel_memory& v, const state_sample& s, const dynamics::command& c, actions& out);
    void publish_event(
        const state_sample& s, event_kind kind, const std::string& reason, actions& out);
    void fault(vessel_memory& v, const state_sample& s, const std::string& reason, actions& out);
    // Why `a` cannot be steered on; empty if it can.
    std::string no_state_reason(const vessel_memory& v, const arrived_state& a) const;
    bool check(vessel_memory& v, const arrived_state& a, actions& out);
    bool hold(vessel_memory& v, const arrived_state& a, const std::string& why, actions& out);
    void answer(vessel_memory& v, const arrived_state& a, actions& out);
    // Returns true if the state still needs a policy answer.
    bool take_one(const arrived_state& a, actions& out);

    static constexpr std::size_t max_pending = 10000;

    commander_settings settings_;
    policy* policy_;
    commander_counters counters_;
    std::vector<std::unique_ptr<vessel_memory>> vessels_;
    std::vector<const arrived_state*> newest_; // per call: newest state per vessel to answer
};

} // namespace harbour::protocol
