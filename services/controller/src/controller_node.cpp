#include "harbour/controller/controller_node.hpp"

#include <spdlog/spdlog.h>

namespace harbour::controller {

controller_node::controller_node(
    controller_options options, std::shared_ptr<const controller_model> initial, vessel_models own)
    : vessel_(options.commander.vessel)
{
    auto pol = std::make_unique<ann_policy>(options.policy, std::move(initial), std::move(own));
    policy_ = pol.get();
    options.commander.source = commander::command_source::ann;
    node_ = std::make_unique<commander::commander_node>(options.commander, std::move(pol));
    model_changed_ = std::make_unique<dds::guard_condition>(node_->participant());
    node_->attach(*model_changed_, [this] {
        model_changed_->reset();
        announce_model();
    });
    // Triggering a guard is all the offering thread does; the Presence write happens on the loop.
    policy_->on_offer([guard = model_changed_.get()] { guard->trigger(); });
    updates_
        = std::make_unique<model_updates>(node_->participant(), options.commander.vessel, *policy_);
    node_->attach(updates_->condition(), [this] { updates_->on_trigger(); });
    // The models given at start are announced on the loop's first wake.
    model_changed_->trigger();
}

controller_node::~controller_node()
{
    // The ModelUpdate worker offers to the policy, which the commander owns: stop it first.
    updates_.reset();
}

// A controller serving one vessel announces the model that answers it; one serving every vessel
// the model it took last, for whichever vessel (Presence has room for one), so that whoever
// published a model sees it taken.
void controller_node::announce_model()
{
    const auto m = vessel_.empty() ? policy_->last_offered() : policy_->model_for(vessel_);
    node_->presence().set_model(m ? m->id : std::string(), m ? m->version : 0);
}

void controller_node::run()
{
    const auto vessels = policy_->vessels_with_models();
    if (const auto m = policy_->newest()) {
        spdlog::info("model {} from {} (default model)", m->describe(), m->origin);
    } else if (vessels.empty()) {
        spdlog::info("no model yet: waiting for a ModelUpdate (states meanwhile get rpm 0)");
    } else {
        spdlog::info("no default model: vessels without a model of their own get rpm 0 until a "
                     "ModelUpdate for them or for every vessel");
    }
    for (const auto& v : vessels) {
        const auto m = policy_->newest(v);
        spdlog::info("model {} from {} for '{}'", m->describe(), m->origin, v);
    }
    node_->run();
    spdlog::info("{}", summary());
}

void controller_node::stop()
{
    node_->stop();
}

const dds::guard_condition& controller_node::wake_guard() const
{
    return node_->wake_guard();
}

commander::commander_counters controller_node::commander_counters() const
{
    return node_->counters();
}

std::string controller_node::summary() const
{
    return policy_->summary(vessel_) + "; " + updates_->summary();
}

} // namespace harbour::controller
