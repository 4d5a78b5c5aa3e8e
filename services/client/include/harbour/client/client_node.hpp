#pragma once
// The driving side of the run protocol behind the harbour topics: DockingGoal and RunControl out,
// RunEvent in, and a Presence (role client, or more roles for a test that also plays commander or
// wave provider). `harbour campaign|predict|demo`, the integration tests and the benchmarks all
// drive runs through it; the logic is protocol::run_client's.
//
// The caller's thread runs the node loop: run_plan() and pump_until() return when what they wait
// for has happened, a deadline passed, or a signal arrived; nothing sleeps or polls.

#include "harbour/dds/dds.hpp"
#include "harbour/node/presence.hpp"
#include "harbour/protocol/run_client.hpp"

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace harbour::client {

struct client_options {
    dds_domainid_t domain = 0;
    std::string name = "campaign"; // its Presence name, and the origin of its own verdicts
    std::uint32_t roles = protocol::role_bit(protocol::role::client);
    std::string vessel; // announced vessel scope ("" every vessel)
    // The Cyclone configuration ("file://…" or XML) for this participant; empty: CYCLONEDDS_URI.
    std::string dds_config;
};

class client_node {
public:
    // Creates the participant, the writers and the event reader. Throws dds::error.
    explicit client_node(client_options options);
    ~client_node();
    client_node(const client_node&) = delete;
    client_node& operator=(const client_node&) = delete;

    dds::node& node();
    node::presence_link& presence();
    // Announces the Presence (after a caller added endpoints of its own to it).
    void start();

    // Runs `plan` over the settings' vessels until every run is finished or given up, a signal
    // arrived (the runs going on are STOPped) or stop_plan() was called. `progress` is called
    // for every run in plan order, as soon as it and the runs before it have finished (under
    // the node's lock, on this thread). Returns the results by plan index.
    std::vector<protocol::run_result> run_plan(const protocol::client_settings& settings,
        std::vector<protocol::planned_run> plan,
        const std::function<void(std::size_t, const protocol::run_result&)>& progress);
    // A process of the session exited; any thread (a process-exit watcher).
    void process_exited(
        const std::string& name, const std::string& how, bool is_plant, bool is_logger);
    // Why the plan stopped early (empty if it ran to the end).
    std::string stop_reason();

    // Publishes actions (goals, controls) now; under no lock.
    void publish(const protocol::actions& a);
    // Runs the node loop until pred() (under the lock) holds or `timeout` passes.
    bool pump_until(const std::function<bool()>& pred, std::chrono::nanoseconds timeout);
    // Every RunEvent received, in arrival order (read under the node's lock, e.g. in pred()).
    const std::vector<protocol::run_event>& events() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::client
