#include "harbour/protocol/run_client.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace harbour::protocol {

run_client::run_client(client_settings settings, std::vector<planned_run> plan)
    : settings_(std::move(settings))
    , plan_(std::move(plan))
    , results_(plan_.size())
    , stage_(plan_.size(), stage::planned)
    , log_deadline_(plan_.size())
{
    for (std::size_t i = 0; i < plan_.size(); ++i) {
        results_[i].run_id = plan_[i].control.run_id;
    }
    for (const auto& v : settings_.vessels) {
        slots_.push_back(slot{v, std::nullopt, {}});
    }
}

void run_client::start(wall_time now, actions& out)
{
    for (auto& s : slots_) {
        launch(s, now, out);
    }
}

void run_client::launch(slot& s, wall_time now, actions& out)
{
    if (!accepting_ || next_ >= plan_.size() || s.running) {
        return;
    }
    const std::size_t i = next_++;
    planned_run& p = plan_[i];
    p.control.vessel = s.vessel;
    p.control.action = run_action::start;
    results_[i].vessel = s.vessel;
    s.running = i;
    s.started = now;
    stage_[i] = stage::running;
    // The goal first: a commander keeps the run's first state until its goal is there, but a
    // goal already in place saves it the wait.
    out.push(goal_sample{s.vessel, p.control.run_id, p.goal});
    out.push(p.control);
}

run_client::slot* run_client::slot_of(const std::string& vessel)
{
    for (auto& s : slots_) {
        if (s.vessel == vessel) {
            return &s;
        }
    }
    return nullptr;
}

std::optional<std::size_t> run_client::index_of(
    const std::string& vessel, std::uint32_t run_id) const
{
    for (std::size_t i = 0; i < plan_.size(); ++i) {
        if (stage_[i] != stage::planned && plan_[i].control.run_id == run_id
            && results_[i].vessel == vessel) {
            return i;
        }
    }
    return std::nullopt;
}

void run_client::finish(std::size_t index)
{
    stage_[index] = stage::finished;
}

void run_client::on_event(const run_event& e, wall_time now, actions& out)
{
    const auto found = index_of(e.vessel, e.run_id);
    if (!found) {
        return; // another client's run, or history from before this one
    }
    const std::size_t i = *found;
    run_result& r = results_[i];
    if (e.kind == event_kind::logged) {
        if (stage_[i] == stage::finished && r.logged_complete) {
            return;
        }
        r.logged_complete = e.reason == "complete";
        r.logged_detail = *r.logged_complete ? std::string() : e.reason;
        if (stage_[i] == stage::awaiting_log) {
            finish(i);
        }
        return;
    }
    if (!is_terminal(e.kind) || stage_[i] != stage::running) {
        return;
    }
    r.ended_by_event = true;
    r.outcome = std::string(name_of(e.kind));
    r.origin = e.origin;
    r.reason = e.reason;
    r.step = e.step;
    r.t_s = e.t_s;
    r.final_state = e.s;
    r.err = guidance::error_to(e.s, plan_[i].goal);
    slot* s = slot_of(e.vessel);
    if (s != nullptr) {
        r.wall_s = to_seconds(now - s->started);
        s->running.reset();
    }
    if (settings_.expect_logged && !logger_gone_ && !r.logged_complete) {
        stage_[i] = stage::awaiting_log;
        log_deadline_[i] = now + seconds(settings_.logged_patience_s);
    } else {
        finish(i);
    }
    if (s != nullptr) {
        launch(*s, now, out);
    }
}

void run_client::give_up(std::size_t i, const std::string& reason, wall_time now, actions& out)
{
    run_result& r = results_[i];
    if (stage_[i] == stage::running) {
        r.outcome = "ABORTED";
        r.origin = settings_.origin;
        r.reason = settings_.origin + ": " + reason;
        if (slot* s = slot_of(r.vessel)) {
            r.wall_s = to_seconds(now - s->started);
            s->running.reset();
        }
        run_control stop;
        stop.vessel = r.vessel;
        stop.run_id = r.run_id;
        stop.action = run_action::stop;
        out.push(std::move(stop));
    }
    finish(i);
}

void run_client::on_process_exit(const std::string& name, const std::string& how, bool is_plant,
    bool is_logger, wall_time now, actions& out)
{
    const std::string why = name + " (" + how + ") exited";
    accepting_ = false;
    if (stop_reason_.empty()) {
        stop_reason_ = why;
    }
    if (is_logger) {
        logger_gone_ = true;
        for (std::size_t i = 0; i < plan_.size(); ++i) {
            if (stage_[i] == stage::awaiting_log) {
                finish(i);
            }
        }
    }
    if (is_plant) {
        for (std::size_t i = 0; i < plan_.size(); ++i) {
            if (stage_[i] == stage::running) {
                give_up(i, why, now, out);
            }
        }
        return;
    }
    if (!exit_deadline_) {
        // The runs going on may still end properly: a silent commander is the plant's to
        // report, with its reason, within the run's step timeout.
        double longest = 0.0;
        for (std::size_t i = 0; i < plan_.size(); ++i) {
            if (stage_[i] == stage::running) {
                longest = std::max(longest, plan_[i].control.step_timeout_s);
            }
        }
        exit_deadline_ = now + seconds(longest + settings_.exit_grace_s);
        exit_reason_ = why;
    }
}

void run_client::stop(const std::string& reason, wall_time now, actions& out)
{
    accepting_ = false;
    if (stop_reason_.empty()) {
        stop_reason_ = reason;
    }
    for (std::size_t i = 0; i < plan_.size(); ++i) {
        if (stage_[i] == stage::running) {
            give_up(i, reason, now, out);
        } else if (stage_[i] == stage::awaiting_log) {
            finish(i);
        }
    }
}

void run_client::on_tick(wall_time now, actions& out)
{
    for (std::size_t i = 0; i < plan_.size(); ++i) {
        if (stage_[i] == stage::awaiting_log && now >= log_deadline_[i]) {
            finish(i); // logged_complete stays empty: the logger gave no verdict
        }
    }
    for (auto& s : slots_) {
        if (!s.running) {
            continue;
        }
        const std::size_t i = *s.running;
        if (exit_deadline_ && now >= *exit_deadline_) {
            give_up(i, exit_reason_, now, out);
            continue;
        }
        const double timeout = plan_[i].run_timeout_s;
        if (now - s.started >= seconds(timeout)) {
            accepting_ = false;
            const std::string why
                = fmt::format("no terminal RunEvent within {:.6f} s of wall time", timeout);
            if (stop_reason_.empty()) {
                stop_reason_ = why;
            }
            give_up(i, why, now, out);
        }
    }
}

std::optional<wall_time> run_client::next_deadline() const
{
    std::optional<wall_time> next;
    const auto earliest = [&](wall_time t) { next = next ? std::min(*next, t) : t; };
    for (std::size_t i = 0; i < plan_.size(); ++i) {
        if (stage_[i] == stage::awaiting_log) {
            earliest(log_deadline_[i]);
        }
    }
    for (const auto& s : slots_) {
        if (s.running) {
            earliest(s.started + seconds(plan_[*s.running].run_timeout_s));
            if (exit_deadline_) {
                earliest(*exit_deadline_);
            }
        }
    }
    return next;
}

bool run_client::done() const
{
    for (std::size_t i = 0; i < plan_.size(); ++i) {
        if (stage_[i] == stage::running || stage_[i] == stage::awaiting_log) {
            return false;
        }
        if (stage_[i] == stage::planned && accepting_) {
            return false;
        }
    }
    return true;
}

std::vector<std::size_t> run_client::take_finished()
{
    std::vector<std::size_t> out;
    while (reported_ < plan_.size()
        && (stage_[reported_] == stage::finished
            || (stage_[reported_] == stage::planned && !accepting_))) {
        out.push_back(reported_++);
    }
    return out;
}

} // namespace harbour::protocol
