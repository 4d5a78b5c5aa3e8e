#pragma once
// A commander node: the commander side of the run protocol (protocol::commander_side: answer
// every ShipState of a run with the policy's ShipCommand, DOCKED at the first docked state, FAULT
// on bad input or a failing policy, the same answer again for a state sent again) behind the
// harbour topics, with its Presence (role commander, its name) so that a plant knows when it can
// hear and answer. The pilot and the ANN controller are this node with different policies.

#include "harbour/dds/dds.hpp"
#include "harbour/dynamics/ship.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/node/presence.hpp"
#include "harbour/protocol/commander_run.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace harbour::commander {

// The protocol's types, under the names commanders have always used.
using step_info = protocol::step_info;
using policy = protocol::policy;
using protocol::make_policy;
using commander_counters = protocol::commander_counters;

enum class command_source { pilot, ann, manual };

struct commander_options {
    dds_domainid_t domain = 0;
    // The participant's Cyclone configuration; empty: CYCLONEDDS_URI (node::dds_config).
    std::string dds_config;
    std::string vessel; // answer only this vessel; empty: every vessel
    std::string name = "pilot"; // origin of its RunEvents; runs whose RunControl names another
                                // commander are left alone
    command_source source = command_source::pilot;
    // true: states are answered on Cyclone's receive thread as they arrive (fastest); false: on
    // the loop thread after a waitset wake. Either way the policy and the attach() callbacks run
    // one at a time, under the node's lock, never concurrently.
    bool listener_dispatch = true;
    // A state older than this by its measurement time is answered rpm 0, rudder held (s).
    // 0.3 s: a receiver that goes silent stops the boat within half a second of its last
    // sentence, with a 10 Hz feed's own age (≤ 0.1 s) well inside it.
    double stale_after_s = 0.3;
    // Shadow (docs/dashboard.md): answer the states of every run whatever RunControl.commander
    // names (every state, not only the newest of those that arrived together), but publish the
    // commands on the shadow topic (dds::shadow_command_topic_name) and raise no RunEvents, so
    // that the plant never obeys it and no run ends by it. Announced as a monitor, never as a
    // commander a run could wait for.
    bool shadow = false;
};

class commander_node {
public:
    // Creates the participant and its endpoints. Throws dds::error, std::invalid_argument for a
    // null policy.
    commander_node(commander_options options, std::unique_ptr<policy> p);
    ~commander_node();
    commander_node(const commander_node&) = delete;
    commander_node& operator=(const commander_node&) = delete;

    // The participant, for extra readers a commander needs (e.g. ModelUpdate).
    const dds::participant& participant() const;
    // Calls on_trigger on the loop thread, under the node's lock, whenever `condition` triggers;
    // on_trigger must take what made it trigger. Before run() only.
    void attach(const dds::entity& condition, std::function<void()> on_trigger);
    // The node's presence (a controller announces the model in force; under the node's lock,
    // e.g. from the policy or an attach() callback).
    node::presence_link& presence();

    // Answers states until stop() or a triggered wake_guard (shutdown signal).
    void run();
    void stop();
    const dds::guard_condition& wake_guard() const;

    // A copy taken under the node's lock.
    commander_counters counters() const;
    std::string summary() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::commander
