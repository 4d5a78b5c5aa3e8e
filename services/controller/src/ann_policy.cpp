#include "harbour/controller/ann_policy.hpp"

#include "harbour/common/error.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace harbour::controller {

ann_policy::ann_policy(policy_options options, std::shared_ptr<const controller_model> initial)
    : opt_(options)
    , current_(std::move(initial))
    , newest_(current_)
{
}

ann_policy::vessel_memory& ann_policy::memory(std::string_view vessel)
{
    for (auto& v : vessels_) {
        if (v.id == vessel) {
            return v;
        }
    }
    vessels_.push_back(vessel_memory{std::string(vessel)});
    return vessels_.back();
}

void ann_policy::offer(std::shared_ptr<const controller_model> m)
{
    if (!m) {
        return;
    }
    std::shared_ptr<const controller_model> retired;
    {
        std::lock_guard lock(pending_mutex_);
        // Whatever sits in the slot — an older parked model never used, or the one a swap
        // retired — is released here, outside the lock, on the caller's (worker's) thread.
        retired = std::move(pending_);
        pending_ = m;
        newest_ = std::move(m);
        has_pending_.store(true, std::memory_order_release);
    }
}

std::shared_ptr<const controller_model> ann_policy::newest() const
{
    std::lock_guard lock(pending_mutex_);
    return newest_;
}

void ann_policy::take_pending(const step_context& ctx)
{
    std::lock_guard lock(pending_mutex_);
    if (!has_pending_.load(std::memory_order_relaxed)) {
        return;
    }
    // The retired model stays in the slot (has_pending_ false) until offer() frees it.
    std::swap(current_, pending_);
    has_pending_.store(false, std::memory_order_relaxed);
    if (pending_) {
        ++counters_.swaps;
        spdlog::info("model {} in force from {} run {} step {} (t {:.1f} s), replacing {}",
            current_->describe(), ctx.vessel, ctx.run_id, ctx.step, ctx.t_s, pending_->describe());
    } else {
        spdlog::info("model {} in force from {} run {} step {} (t {:.1f} s)", current_->describe(),
            ctx.vessel, ctx.run_id, ctx.step, ctx.t_s);
    }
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
    // A swap only ever happens here, between two steps: the step below uses one model.
    if (has_pending_.load(std::memory_order_acquire)) {
        take_pending(ctx);
    }
    vessel_memory& mem = memory(ctx.vessel);
    if (ctx.run_id != mem.run_id) {
        mem = vessel_memory{mem.id, 0.0, false, false, ctx.run_id};
    }
    if (!current_) {
        ++counters_.no_model;
        if (!warned_no_model_) {
            warned_no_model_ = true;
            spdlog::warn("{} run {} step {}: no model yet (no --model, no ModelUpdate): rpm 0",
                ctx.vessel, ctx.run_id, ctx.step);
        }
        return dynamics::command{0.0, 0.0};
    }
    if (ctx.realtime && ctx.age_s > opt_.stale_after_s) {
        ++counters_.stale;
        if (!mem.stale) {
            spdlog::warn("{} run {} step {}: ShipState is {:.2f} s old (> {:.2f} s): rpm 0, "
                         "rudder held at {:.1f}°",
                ctx.vessel, ctx.run_id, ctx.step, ctx.age_s, opt_.stale_after_s,
                mem.last_rudder_rad * 180.0 / std::numbers::pi);
        }
        mem.stale = true;
        return dynamics::command{mem.last_rudder_rad, 0.0};
    }
    if (mem.stale) {
        mem.stale = false;
        spdlog::info(
            "{} run {} step {}: fresh ShipState again, steering", ctx.vessel, ctx.run_id, ctx.step);
    }
    // The network would be fed a default in place of what was not measured: hold instead.
    const bool needs_velocity = current_->features != ann::feature_set::paper;
    if (!ctx.pose_valid || (needs_velocity && !ctx.velocity_valid)) {
        ++counters_.incomplete;
        if (!mem.incomplete) {
            spdlog::warn("{} run {} step {}: ShipState without valid {} ({} features need it): "
                         "rpm 0, rudder held at {:.1f}°",
                ctx.vessel, ctx.run_id, ctx.step, ctx.pose_valid ? "velocity" : "pose",
                ann::to_string(current_->features), mem.last_rudder_rad * 180.0 / std::numbers::pi);
        }
        mem.incomplete = true;
        return dynamics::command{mem.last_rudder_rad, 0.0};
    }
    mem.incomplete = false;
    dynamics::command c;
    try {
        c = predict_command(*current_, s, g);
    } catch (const common::domain_error& e) {
        ++counters_.non_finite;
        throw common::domain_error(std::string("model ") + current_->describe() + ": " + e.what());
    }
    if (!(std::isfinite(c.rudder_rad) && std::isfinite(c.rpm))) {
        ++counters_.non_finite;
        throw common::domain_error("model " + current_->describe() + " gave a non-finite command");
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
    mem.last_rudder_rad = c.rudder_rad;
    return c;
}

std::string ann_policy::summary() const
{
    const auto& c = counters_;
    const auto m = newest();
    return fmt::format("network answers {} (rudder clamped {}, rpm clamped {}); stale states {}; "
                       "incomplete states {}; "
                       "before any model {}; non-finite outputs {}; model swaps {}; model {}",
        c.answered.load(), c.rudder_clamped.load(), c.rpm_clamped.load(), c.stale.load(),
        c.incomplete.load(), c.no_model.load(), c.non_finite.load(), c.swaps.load(),
        m ? m->describe() : std::string("none"));
}

} // namespace harbour::controller
