#pragma once
// harbour-controller's node: a commander (services/commander_common: the run protocol, the shared
// docking check, DOCKED/FAULT RunEvents) whose policy is the trained network (ann_policy), plus
// the ModelUpdate reader that swaps models between steps (model_updates). ShipCommands and
// RunEvents carry source COMMANDER_ANN and origin options.commander.name.
//
// Its Presence names the model that answers the next step of what it serves — the default
// model, or for a controller serving one vessel that vessel's — as soon as the model is taken
// (parked after its checks), so that `harbour train --publish` sees it arrive. The policy only
// wakes the loop (a guard condition, from the ModelUpdate worker); the loop thread announces,
// so no step ever waits for a Presence write.

#include "harbour/commander/commander_node.hpp"
#include "harbour/controller/ann_policy.hpp"
#include "harbour/controller/model_updates.hpp"

#include <memory>
#include <string>

namespace harbour::controller {

struct controller_options {
    commander::commander_options commander; // domain, vessel, name, dispatch (source is set)
    policy_options policy;
};

class controller_node {
public:
    // `initial` (the default model) may be null (the model then comes by ModelUpdate); `own`:
    // models for single vessels. Throws dds::error.
    controller_node(controller_options options, std::shared_ptr<const controller_model> initial,
        vessel_models own = {});
    ~controller_node();
    controller_node(const controller_node&) = delete;
    controller_node& operator=(const controller_node&) = delete;

    // Answers states until stop() or the wake guard fires (shutdown signal).
    void run();
    void stop();
    const dds::guard_condition& wake_guard() const;

    const ann_policy& policy() const { return *policy_; }
    commander::commander_counters commander_counters() const; // a copy, under the node lock
    // Commander, network and model-update counts on one line (printed by run() at exit).
    std::string summary() const;

private:
    // On the loop thread, under the node's lock: the model in force into the Presence.
    void announce_model();

    std::string vessel_; // the one vessel served; empty: every vessel
    ann_policy* policy_; // owned by node_
    std::unique_ptr<commander::commander_node> node_;
    std::unique_ptr<dds::guard_condition> model_changed_; // the policy took a model
    std::unique_ptr<model_updates> updates_; // destroyed before node_ (it uses the policy)
};

} // namespace harbour::controller
