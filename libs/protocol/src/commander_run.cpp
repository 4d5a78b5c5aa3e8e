#include "harbour/protocol/commander_run.hpp"

#include "harbour/common/error.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace harbour::protocol {

namespace {

class function_policy : public policy {
public:
    explicit function_policy(
        std::function<dynamics::command(const dynamics::state&, const guidance::docking_goal&)> f)
        : f_(std::move(f))
    {
    }
    dynamics::command command(const dynamics::state& s, const guidance::docking_goal& g) override
    {
        return f_(s, g);
    }

private:
    std::function<dynamics::command(const dynamics::state&, const guidance::docking_goal&)> f_;
};

bool finite_goal(const guidance::docking_goal& g)
{
    return std::isfinite(g.x_m) && std::isfinite(g.y_m) && std::isfinite(g.psi_rad)
        && std::isfinite(g.tolerance) && g.tolerance >= 0.0 && std::isfinite(g.tolerance_x_m)
        && g.tolerance_x_m >= 0.0 && std::isfinite(g.tolerance_y_m) && g.tolerance_y_m >= 0.0
        && std::isfinite(g.tolerance_psi_rad) && g.tolerance_psi_rad >= 0.0;
}

} // namespace

std::unique_ptr<policy> make_policy(
    std::function<dynamics::command(const dynamics::state&, const guidance::docking_goal&)> fn)
{
    return std::make_unique<function_policy>(std::move(fn));
}

commander_side::commander_side(commander_settings settings, policy* p)
    : settings_(std::move(settings))
    , policy_(p)
{
    if (policy_ == nullptr) {
        throw std::invalid_argument("commander_side: no policy");
    }
}

commander_side::vessel_memory& commander_side::memory(std::string_view id)
{
    for (auto& v : vessels_) {
        if (v->id == id) {
            return *v;
        }
    }
    vessels_.push_back(std::make_unique<vessel_memory>());
    vessels_.back()->id = std::string(id);
    return *vessels_.back();
}

const guidance::docking_goal* commander_side::goal_for(const vessel_memory& v, std::uint32_t run_id)
{
    for (auto it = v.goals.rbegin(); it != v.goals.rend(); ++it) {
        if (it->run_id == run_id || it->run_id == 0) {
            return &it->goal;
        }
    }
    return nullptr;
}

void commander_side::publish_command(
    vessel_memory& v, const state_sample& s, const dynamics::command& c, actions& out)
{
    command_sample m;
    m.vessel = s.vessel;
    m.run_id = s.run_id;
    m.step = s.step;
    m.t_s = s.t_s;
    m.c = c;
    m.source = settings_.source;
    out.push(std::move(m));
    ++counters_.commands_out;
    v.answered = true;
    v.answered_run = s.run_id;
    v.answered_step = s.step;
    v.answer = c;
}

void commander_side::publish_event(
    const state_sample& s, event_kind kind, const std::string& reason, actions& out)
{
    run_event e;
    e.vessel = s.vessel;
    e.run_id = s.run_id;
    e.kind = kind;
    e.step = s.step;
    e.t_s = s.t_s;
    e.s = s.s;
    e.origin = settings_.name;
    e.reason = reason;
    out.push(std::move(e));
}

void commander_side::fault(
    vessel_memory& v, const state_sample& s, const std::string& reason, actions& out)
{
    ++counters_.faults;
    v.done.insert(s.run_id);
    publish_event(s, event_kind::fault, reason, out);
    out.log(log_level::warn,
        fmt::format("{} run {}: FAULT at step {}: {}", v.id, s.run_id, s.step, reason));
}

std::string commander_side::no_state_reason(const vessel_memory& v, const arrived_state& a) const
{
    const auto& s = a.state;
    const state_needs need = policy_->needs(v.id);
    if (need.pose && (s.valid & valid_pose) == 0) {
        return "pose not valid";
    }
    if (need.velocity && (s.valid & valid_velocity) == 0) {
        return "velocity not valid";
    }
    if (a.age_s && !(*a.age_s <= settings_.stale_after_s)) {
        return fmt::format(
            "ShipState is {:.2f} s old (> {:.2f} s)", *a.age_s, settings_.stale_after_s);
    }
    return {};
}

// Answers a state that cannot be steered on: rpm 0, the rudder where the policy left it; said once
// per stretch. Always false (nothing left to answer).
bool commander_side::hold(
    vessel_memory& v, const arrived_state& a, const std::string& why, actions& out)
{
    const auto& s = a.state;
    ++counters_.no_state;
    if (a.age_s && !(*a.age_s <= settings_.stale_after_s)) {
        ++counters_.stale;
    }
    if (!v.no_state) {
        out.log(log_level::warn,
            fmt::format("{} run {} step {}: no state: {}: rpm 0, rudder held at {:.1f}°", v.id,
                s.run_id, s.step, why.empty() ? std::string("pose not finite") : why,
                v.last_rudder_rad * 180.0 / std::numbers::pi));
    }
    v.no_state = true;
    publish_command(v, s, dynamics::command{v.last_rudder_rad, 0.0}, out);
    return false;
}

// The docking check on a state (every state, in order), false when the run ended here or the
// state was no state (answered already).
bool commander_side::check(vessel_memory& v, const arrived_state& a, actions& out)
{
    const auto& s = a.state;
    const auto why = no_state_reason(v, a);
    if (why.empty()) {
        if (v.no_state) {
            v.no_state = false;
            out.log(log_level::info,
                fmt::format("{} run {} step {}: steering again", v.id, s.run_id, s.step));
        }
        if (!finite(s.s) || !std::isfinite(s.t_s)) {
            fault(v, s,
                fmt::format("non-finite ShipState at step {} (x {}, y {}, psi {})", s.step, s.s.x,
                    s.s.y, s.s.psi),
                out);
            return false;
        }
    }
    // Every state whose pose was measured is checked for docking, even one too old, or without
    // the velocity, to steer on: the boat was at the berth when it was measured.
    const bool pose = (s.valid & valid_pose) != 0 && std::isfinite(s.s.x) && std::isfinite(s.s.y)
        && std::isfinite(s.s.psi);
    if (!pose) {
        return hold(v, a, why, out);
    }
    const auto& g = *goal_for(v, s.run_id);
    if (!finite_goal(g)) {
        fault(v, s, "invalid DockingGoal (non-finite target or negative tolerance)", out);
        return false;
    }
    if (guidance::is_docked(s.s, g)) {
        publish_command(v, s, dynamics::command{0.0, 0.0}, out);
        publish_event(s, event_kind::docked, "", out);
        v.done.insert(s.run_id);
        ++counters_.docked;
        const auto e = guidance::error_to(s.s, g);
        out.log(log_level::info,
            fmt::format("{} run {}: DOCKED at step {} (t {:.1f} s), error x {:.2f} m, y {:.2f} m, "
                        "psi {:.2f}°",
                v.id, s.run_id, s.step, s.t_s, e.x_m, e.y_m, e.psi_rad * 180.0 / std::numbers::pi));
        return false;
    }
    if (!why.empty()) {
        return hold(v, a, why, out);
    }
    return true;
}

void commander_side::answer(vessel_memory& v, const arrived_state& a, actions& out)
{
    const auto& s = a.state;
    step_info info;
    info.vessel = v.id;
    info.run_id = s.run_id;
    info.step = s.step;
    info.t_s = s.t_s;
    info.realtime = v.realtime.count(s.run_id) != 0;
    info.age_s = a.age_s.value_or(0.0);
    info.pose_valid = (s.valid & valid_pose) != 0;
    info.velocity_valid = (s.valid & valid_velocity) != 0;
    dynamics::command c;
    try {
        c = policy_->command_at(info, s.s, *goal_for(v, s.run_id));
    } catch (const common::domain_error& e) {
        publish_command(v, s, dynamics::command{0.0, 0.0}, out);
        fault(v, s, e.what(), out);
        return;
    }
    if (!(std::isfinite(c.rudder_rad) && std::isfinite(c.rpm))) {
        publish_command(v, s, dynamics::command{0.0, 0.0}, out);
        fault(v, s,
            fmt::format(
                "policy gave a non-finite command (rudder {} rad, rpm {})", c.rudder_rad, c.rpm),
            out);
        return;
    }
    v.last_rudder_rad = c.rudder_rad;
    publish_command(v, s, c, out);
}

bool commander_side::take_one(const arrived_state& a, actions& out)
{
    const auto& s = a.state;
    ++counters_.states_in;
    if (!serves(s.vessel)) {
        ++counters_.states_ignored;
        return false;
    }
    vessel_memory& v = memory(s.vessel);
    if (v.answered && v.answered_run == s.run_id && s.step <= v.answered_step) {
        if (s.step == v.answered_step) {
            // The plant sent it again: its reader may have missed our answer.
            ++counters_.states_repeated;
            command_sample m;
            m.vessel = s.vessel;
            m.run_id = s.run_id;
            m.step = s.step;
            m.t_s = s.t_s;
            m.c = v.answer;
            m.source = settings_.source;
            out.push(std::move(m));
            ++counters_.commands_out;
        } else {
            ++counters_.states_ignored; // older than what was answered: out of order
        }
        return false;
    }
    if (v.done.count(s.run_id) != 0 || v.others.count(s.run_id) != 0) {
        ++counters_.states_ignored;
        return false;
    }
    if (s.run_id != v.current_run) {
        v.current_run = s.run_id;
        v.last_rudder_rad = 0.0;
        v.no_state = false;
        ++counters_.runs;
        policy_->on_run_start(v.id, s.run_id);
    }
    if (!goal_for(v, s.run_id)) {
        // The goal and the first state travel on different topics; keep the newest state (a
        // shadow: every state, each needs its label) and answer it when the goal arrives.
        ++counters_.waited_for_goal;
        if (!v.pending.empty()
            && (!settings_.answer_every_state || v.pending.front().state.run_id != s.run_id)) {
            v.pending.clear();
        } else if (v.pending.size() >= max_pending) {
            v.pending.erase(v.pending.begin());
        }
        v.pending.push_back(a);
        return false;
    }
    return check(v, a, out);
}

void commander_side::on_states(std::span<const arrived_state> states, actions& out)
{
    newest_.clear();
    for (const auto& a : states) {
        if (!take_one(a, out)) {
            continue;
        }
        if (settings_.answer_every_state) {
            answer(memory(a.state.vessel), a, out);
            continue;
        }
        bool replaced = false;
        for (auto& n : newest_) {
            if (n->state.vessel == a.state.vessel) {
                ++counters_.states_skipped;
                n = &a;
                replaced = true;
                break;
            }
        }
        if (!replaced) {
            newest_.push_back(&a);
        }
    }
    for (const arrived_state* a : newest_) {
        answer(memory(a->state.vessel), *a, out);
    }
}

void commander_side::on_goal(const goal_sample& g, actions& out)
{
    ++counters_.goals_in;
    if (!serves(g.vessel)) {
        return;
    }
    vessel_memory& v = memory(g.vessel);
    // A goal sent again for its run replaces the one held; at most four runs are remembered.
    std::erase_if(v.goals, [&](const goal_sample& h) { return h.run_id == g.run_id; });
    v.goals.push_back(g);
    if (v.goals.size() > 4) {
        v.goals.erase(v.goals.begin());
    }
    if (!v.pending.empty() && goal_for(v, v.pending.front().state.run_id) != nullptr) {
        const auto waiting = std::move(v.pending);
        v.pending.clear();
        for (const auto& a : waiting) {
            if (v.done.count(a.state.run_id) != 0) {
                break; // docked or faulted at an earlier one
            }
            if (check(v, a, out)) {
                answer(v, a, out);
            }
        }
    }
}

void commander_side::on_control(const run_control& rc, actions&)
{
    if (!serves(rc.vessel) || rc.action != run_action::start) {
        return;
    }
    vessel_memory& v = memory(rc.vessel);
    if (!rc.commander.empty() && rc.commander != settings_.name) {
        v.others.insert(rc.run_id);
    }
    if (rc.mode == step_mode::realtime) {
        v.realtime.insert(rc.run_id);
    }
}

} // namespace harbour::protocol
