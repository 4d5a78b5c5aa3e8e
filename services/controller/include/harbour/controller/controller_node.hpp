#pragma once
// harbour-controller's node: a commander (services/commander_common: the run protocol, the shared
// docking check, DOCKED/FAULT RunEvents) whose policy is the trained network (ann_policy), plus
// the ModelUpdate reader that swaps models between steps (model_updates). ShipCommands and
// RunEvents carry source COMMANDER_ANN and origin options.commander.name.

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
    // `initial` may be null (the model then comes by ModelUpdate). Throws dds::error.
    controller_node(controller_options options, std::shared_ptr<const controller_model> initial);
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
    ann_policy* policy_; // owned by node_
    std::unique_ptr<commander::commander_node> node_;
    std::unique_ptr<model_updates> updates_; // destroyed before node_ (it uses the policy)
};

} // namespace harbour::controller
