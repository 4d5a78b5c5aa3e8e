#include "harbour/controller/controller_node.hpp"

#include <spdlog/spdlog.h>

namespace harbour::controller {

controller_node::controller_node(
    controller_options options, std::shared_ptr<const controller_model> initial)
{
    auto pol = std::make_unique<ann_policy>(options.policy, std::move(initial));
    policy_ = pol.get();
    options.commander.source = commander::command_source::ann;
    node_ = std::make_unique<commander::commander_node>(options.commander, std::move(pol));
    updates_
        = std::make_unique<model_updates>(node_->participant(), options.commander.vessel, *policy_);
    node_->attach(updates_->condition(), [this] { updates_->on_trigger(); });
}

controller_node::~controller_node()
{
    // The ModelUpdate worker offers to the policy, which the commander owns: stop it first.
    updates_.reset();
}

void controller_node::run()
{
    if (const auto m = policy_->newest()) {
        spdlog::info("model {} from {}", m->describe(), m->origin);
    } else {
        spdlog::info("no model yet: waiting for a ModelUpdate (states meanwhile get rpm 0)");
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
    return policy_->summary() + "; " + updates_->summary();
}

} // namespace harbour::controller
