#include "harbour/controller/ann_policy.hpp"

#include "harbour/common/error.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace harbour::controller {

ann_policy::ann_policy(
    policy_options options, std::shared_ptr<const controller_model> initial, vessel_models own)
    : opt_(options)
{
    if (initial) {
        last_offered_ = initial;
        models_.emplace(std::string(), std::move(initial));
    }
    for (auto& [vessel, m] : own) {
        if (vessel.empty() || !m) {
            throw std::invalid_argument("ann_policy: a vessel model needs a vessel id and a model");
        }
        models_.emplace(vessel, std::move(m));
        ++counters_.vessel_models;
    }
}

ann_policy::vessel_memory& ann_policy::memory(std::string_view vessel)
{
    for (auto& v : vessels_) {
        if (v.id == vessel) {
            return v;
        }
    }
    vessel_memory& mem = vessels_.emplace_back();
    mem.id = std::string(vessel);
    return mem;
}

const std::shared_ptr<const controller_model>* ann_policy::slot_locked(
    std::string_view vessel) const
{
    const auto it = models_.find(vessel);
    return it == models_.end() ? nullptr : &it->second;
}

void ann_policy::offer(std::string_view vessel, std::shared_ptr<const controller_model> m)
{
    if (!m) {
        return;
    }
    // Released below, outside the lock, on the caller's (worker's) thread: the models steps
    // stopped using, and a parked model that never answered a step.
    std::vector<std::shared_ptr<const controller_model>> retired;
    std::shared_ptr<const controller_model> replaced;
    {
        std::lock_guard lock(models_mutex_);
        retired.swap(retired_);
        const auto it = models_.find(vessel);
        last_offered_ = m;
        if (it == models_.end()) {
            models_.emplace(std::string(vessel), std::move(m));
            if (!vessel.empty()) {
                ++counters_.vessel_models;
            }
        } else {
            replaced = std::exchange(it->second, std::move(m));
        }
        offers_.fetch_add(1, std::memory_order_release);
    }
    if (on_offer_) {
        on_offer_();
    }
}

std::shared_ptr<const controller_model> ann_policy::last_offered() const
{
    std::lock_guard lock(models_mutex_);
    return last_offered_;
}

std::shared_ptr<const controller_model> ann_policy::newest(std::string_view vessel) const
{
    std::lock_guard lock(models_mutex_);
    const auto* m = slot_locked(vessel);
    return m ? *m : nullptr;
}

std::shared_ptr<const controller_model> ann_policy::model_for(std::string_view vessel) const
{
    std::lock_guard lock(models_mutex_);
    const auto* m = slot_locked(vessel);
    if (!m) {
        m = slot_locked({});
    }
    return m ? *m : nullptr;
}

std::vector<std::string> ann_policy::vessels_with_models() const
{
    std::lock_guard lock(models_mutex_);
    std::vector<std::string> ids;
    for (const auto& [vessel, m] : models_) {
        if (!vessel.empty()) {
            ids.push_back(vessel);
        }
    }
    return ids;
}

void ann_policy::take_offered(const step_context& ctx, vessel_memory& mem)
{
    std::lock_guard lock(models_mutex_);
    mem.seen_offers = offers_.load(std::memory_order_relaxed);
    const auto* own = ctx.vessel.empty() ? nullptr : slot_locked(ctx.vessel);
    const auto* m = own ? own : slot_locked({});
    if (!m || *m == mem.model) {
        return;
    }
    const char* whose = own ? "its own" : "the default";
    if (mem.model) {
        ++counters_.swaps;
        spdlog::info(
            "model {} in force from {} run {} step {} (t {:.1f} s; {} model), replacing {}",
            (*m)->describe(), ctx.vessel, ctx.run_id, ctx.step, ctx.t_s, whose,
            mem.model->describe());
        // Kept, not freed here: freeing a big network would cost this step its time (another
        // vessel may be using it anyway). The next offer() frees it on its own thread.
        retired_.push_back(std::move(mem.model));
    } else {
        spdlog::info("model {} in force from {} run {} step {} (t {:.1f} s; {} model)",
            (*m)->describe(), ctx.vessel, ctx.run_id, ctx.step, ctx.t_s, whose);
    }
    mem.model = *m;
}

dynamics::command ann_policy::command(const dynamics::state& s, const guidance::docking_goal& g)
{
    return decide(step_context{}, s, g);
}

dynamics::command ann_policy::command_at(
    const commander::step_info& info, const dynamics::state& s, const guidance::docking_goal& g)
{
    return decide(step_context{info.vessel, info.run_id, info.step, info.t_s, info.realtime,
                      info.age_s, info.pose_valid, info.velocity_valid},
        s, g);
}

dynamics::command ann_policy::decide(
    const step_context& ctx, const dynamics::state& s, const guidance::docking_goal& g)
{
    vessel_memory& mem = memory(ctx.vessel);
    // A swap only ever happens here, between two steps of this vessel: the step below uses one
    // model. Without a new offer this is one atomic load.
    if (offers_.load(std::memory_order_acquire) != mem.seen_offers) {
        take_offered(ctx, mem);
    }
    mem.run_id = ctx.run_id;
    const controller_model* current = mem.model.get();
    if (current == nullptr) {
        ++counters_.no_model;
        if (!warned_no_model_) {
            warned_no_model_ = true;
            spdlog::warn("{} run {} step {}: no model yet (no --model, no ModelUpdate): rpm 0",
                ctx.vessel, ctx.run_id, ctx.step);
        }
        return dynamics::command{0.0, 0.0};
    }
    dynamics::command c;
    try {
        c = predict_command(*current, s, g);
    } catch (const common::domain_error& e) {
        ++counters_.non_finite;
        throw common::domain_error(std::string("model ") + current->describe() + ": " + e.what());
    }
    if (!(std::isfinite(c.rudder_rad) && std::isfinite(c.rpm))) {
        ++counters_.non_finite;
        throw common::domain_error("model " + current->describe() + " gave a non-finite command");
    }
    const auto& lim = opt_.lim;
    if (std::abs(c.rudder_rad) > lim.rudder_max_rad) {
        ++counters_.rudder_clamped;
        c.rudder_rad = std::clamp(c.rudder_rad, -lim.rudder_max_rad, lim.rudder_max_rad);
    }
    if (c.rpm < lim.rpm_min || c.rpm > lim.rpm_max) {
        ++counters_.rpm_clamped;
        c.rpm = std::clamp(c.rpm, lim.rpm_min, lim.rpm_max);
    }
    ++counters_.answered;
    return c;
}

protocol::state_needs ann_policy::needs(std::string_view vessel) const
{
    const auto m = model_for(vessel);
    return protocol::state_needs{true, !m || m->features != ann::feature_set::paper};
}

std::string ann_policy::summary(std::string_view vessel) const
{
    const auto& c = counters_;
    const auto m = model_for(vessel);
    return fmt::format("network answers {} (rudder clamped {}, rpm clamped {}); "
                       "before any model {}; non-finite outputs {}; model swaps {}; model {}; "
                       "vessel models {}",
        c.answered.load(), c.rudder_clamped.load(), c.rpm_clamped.load(), c.no_model.load(),
        c.non_finite.load(), c.swaps.load(), m ? m->describe() : std::string("none"),
        c.vessel_models.load());
}

} // namespace harbour::controller
