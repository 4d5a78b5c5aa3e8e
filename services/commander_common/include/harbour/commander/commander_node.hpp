#pragma once
// A commander node (docs/protocol.md): answers every ShipState of a run with a ShipCommand for
// that step, computed by a policy; at the first state that passes the shared docking check
// (guidance::is_docked against the run's DockingGoal) it answers rpm 0, rudder 0, publishes
// RunEvent DOCKED with that state, and answers no later state of the run. A non-finite state, an
// invalid goal, or a policy that throws common::domain_error ends the run with RunEvent FAULT
// (after a policy failure the state is first answered with rpm 0, rudder 0, so a boat that
// still listens stops driving).
//
// The pilot and the ANN controller are this node with different policies.

#include "harbour/dds/dds.hpp"
#include "harbour/dynamics/ship.hpp"
#include "harbour/guidance/docking.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace harbour::commander {

// What the node knows about the state a policy answers, beyond the state's values.
struct step_info {
    std::string_view vessel;
    std::uint32_t run_id = 0;
    std::int64_t step = 0;
    double t_s = 0.0; // sim time of the state (s)
    bool realtime = false; // the run's RunControl asked for MODE_REALTIME (false if not seen)
    // Wall time from the writer's source timestamp to now (s, ≥ 0): how old the state is when
    // answered. Meaningful on one host or with synchronised clocks; 0 when unknown.
    double age_s = 0.0;
    // ShipState.valid: whether x, y, psi and u, v, r were measured (a GNSS feed may lack some).
    bool pose_valid = true;
    bool velocity_valid = true;
};

// State → command. Called under the node's mutex, on Cyclone's receive thread (listener
// dispatch) or the loop thread (waitset dispatch); never concurrently with itself or with the
// callbacks given to commander_node::attach.
class policy {
public:
    virtual ~policy() = default;
    // The command for state `s` of a run heading for `goal`. May throw common::domain_error
    // (the run then ends FAULT with its message).
    virtual dynamics::command command(const dynamics::state& s, const guidance::docking_goal& goal)
        = 0;
    // The same with what the node knows about the step; the node calls this one. The default
    // ignores `info` and calls command().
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

enum class command_source { pilot, ann, manual };

struct commander_options {
    dds_domainid_t domain = 0;
    std::string vessel; // answer only this vessel; empty: every vessel
    std::string name = "pilot"; // origin of its RunEvents; runs whose RunControl names another
                                // commander are left alone
    command_source source = command_source::pilot;
    // true: states are answered on Cyclone's receive thread as they arrive (fastest); false: on
    // the loop thread after a waitset wake. Either way the policy and the attach() callbacks run
    // one at a time, under the node's mutex, never concurrently.
    bool listener_dispatch = true;
};

struct commander_counters {
    std::uint64_t states_in = 0;
    std::uint64_t states_ignored = 0; // finished run, another commander's run, filtered vessel
    std::uint64_t states_skipped = 0; // real time: superseded by a newer state before answered
    std::uint64_t waited_for_goal = 0; // states that arrived before their run's DockingGoal
    std::uint64_t commands_out = 0;
    std::uint64_t goals_in = 0;
    std::uint64_t runs = 0;
    std::uint64_t docked = 0;
    std::uint64_t faults = 0;
};

class commander_node {
public:
    // Creates the participant and its endpoints. Throws dds::error.
    commander_node(commander_options options, std::unique_ptr<policy> p);
    ~commander_node();
    commander_node(const commander_node&) = delete;
    commander_node& operator=(const commander_node&) = delete;

    // The participant, for extra readers a commander needs (e.g. ModelUpdate).
    const dds::participant& participant() const;
    // Calls on_trigger on the loop thread, under the node's mutex, whenever `condition` (a read
    // condition of such a reader, say) triggers; on_trigger must take what made it trigger.
    // Before run() only.
    void attach(const dds::entity& condition, std::function<void()> on_trigger);

    // Answers states until stop() or a triggered wake_guard (shutdown signal).
    void run();
    void stop();
    const dds::guard_condition& wake_guard() const;

    const commander_counters& counters() const;
    std::string summary() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::commander
