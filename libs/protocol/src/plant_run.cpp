#include "harbour/protocol/plant_run.hpp"

#include "harbour/common/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace harbour::protocol {

namespace {

constexpr double deg_per_rad = 180.0 / std::numbers::pi;

bool finite_number(double a)
{
    return std::isfinite(a);
}

std::string fmt_s(double s)
{
    return fmt::format("{:.1f} s", s);
}

} // namespace

std::string invalid_control(const run_control& rc)
{
    if (!finite(rc.initial)) {
        return "initial state is not finite";
    }
    if (!(finite_number(rc.dt_s) && rc.dt_s > 0.0 && rc.dt_s <= 10.0)) {
        return fmt::format("dt = {} s must be in (0, 10]", rc.dt_s);
    }
    if (rc.substeps < 1 || rc.substeps > 10000) {
        return fmt::format("substeps = {} must be in [1, 10000]", rc.substeps);
    }
    // The sim clock counts nanoseconds in 64 bits: a run must end before it runs out.
    if (!(finite_number(rc.time_limit_s) && rc.time_limit_s > 0.0
            && rc.time_limit_s <= common::sim_duration::max_seconds)) {
        return fmt::format("time_limit_s = {} must be in (0, {:g}]", rc.time_limit_s,
            common::sim_duration::max_seconds);
    }
    if (!(finite_number(rc.step_timeout_s) && rc.step_timeout_s > 0.0
            && rc.step_timeout_s <= max_wall_wait_s)) {
        return fmt::format(
            "step_timeout_s = {} must be in (0, {}]", rc.step_timeout_s, max_wall_wait_s);
    }
    if (rc.mode == step_mode::realtime && !(finite_number(rc.warp) && rc.warp > 0.0)) {
        return fmt::format("warp = {} must be > 0 in real time", rc.warp);
    }
    // A real-time step lasts dt / warp of wall time. A warp so small that a step outlasts a day
    // is a mistake, and a tiny enough one gives a period the wall clock's nanoseconds cannot hold.
    if (rc.mode == step_mode::realtime && !(rc.dt_s / rc.warp <= max_wall_wait_s)) {
        return fmt::format("warp = {} makes a step last {:g} s of wall time (dt / warp must be "
                           "at most {} s)",
            rc.warp, rc.dt_s / rc.warp, max_wall_wait_s);
    }
    return {};
}

plant_vessel::plant_vessel(std::string vessel, dynamics::ship_params ship,
    const plant_settings& settings, const peer_table& peers, plant_counters& counters)
    : vessel_(std::move(vessel))
    , model_(std::move(ship))
    , settings_(settings)
    , peers_(peers)
    , counters_(counters)
{
}

double plant_vessel::t_of(std::int64_t k) const
{
    return common::sim_time::at_step(k, dt_).seconds();
}

// The pose everyone sees: the maneuvering state plus the first-order wave-frequency displacement
// (body-frame surge/sway rotated to earth by ψ), as a GPS on the boat would see it.
dynamics::state plant_vessel::published_pose() const
{
    dynamics::state p = s_;
    const double c = std::cos(s_.psi), sn = std::sin(s_.psi);
    p.x = s_.x + eta_[0] * c - eta_[1] * sn;
    p.y = s_.y + eta_[0] * sn + eta_[1] * c;
    p.psi = s_.psi + eta_[2];
    return p;
}

state_sample plant_vessel::make_state() const
{
    state_sample m;
    m.vessel = vessel_;
    m.run_id = run_id_;
    m.step = k_;
    m.t_s = t_of(k_);
    m.s = published_pose();
    m.source = state_source::simulation;
    m.valid = valid_pose | valid_velocity;
    if (ph_ == phase::realtime && settings_.utc_now_ns) {
        m.measured_ns = settings_.utc_now_ns();
    }
    return m;
}

void plant_vessel::publish_state(actions& out)
{
    out.push(make_state());
    ++counters_.states_out;
}

void plant_vessel::publish_event(
    std::uint32_t run_id, event_kind kind, std::string reason, actions& out)
{
    const state_sample pose = make_state();
    run_event e;
    e.vessel = vessel_;
    e.run_id = run_id;
    e.kind = kind;
    // −1: the run ended before its first state (a lockstep run never ready, or stopped while
    // discovering), so nobody waits for a state 0 that was never published.
    e.step = ph_ == phase::discovering && kind != event_kind::started ? -1 : k_;
    e.t_s = pose.t_s;
    e.s = pose.s;
    e.origin = settings_.name;
    const auto level = kind == event_kind::started                 ? log_level::debug
        : kind == event_kind::aborted || kind == event_kind::fault ? log_level::warn
                                                                   : log_level::info;
    out.log(level,
        fmt::format("{} run {}: {} at step {} (t {:.1f} s){}{}", vessel_, run_id, name_of(kind), k_,
            e.t_s, reason.empty() ? "" : ": ", reason));
    e.reason = std::move(reason);
    out.push(std::move(e));
}

void plant_vessel::end_run(
    bool publish, event_kind kind, std::string reason, wall_time now, actions& out)
{
    if (publish) {
        switch (kind) {
        case event_kind::timeout:
            ++counters_.runs_timeout;
            break;
        case event_kind::aborted:
            ++counters_.runs_aborted;
            break;
        case event_kind::fault:
            ++counters_.runs_fault;
            break;
        case event_kind::stopped:
            ++counters_.runs_stopped;
            break;
        default:
            break;
        }
        publish_event(run_id_, kind, std::move(reason), out);
    } else {
        ++counters_.runs_ended_by_commander;
        out.log(log_level::info,
            fmt::format("{} run {}: ended by '{}' after step {} (t {:.1f} s)", vessel_, run_id_,
                commander_, k_, t_of(k_)));
    }
    if (held_) {
        counters_.held_s += to_seconds(now - held_since_);
        held_ = false;
    }
    finished_.insert(run_id_);
    ph_ = phase::idle;
    end_pending_ = false;
    participants_ = {};
    if (start_pending_) {
        start_pending_ = false;
        start_run(pending_rc_, now, out);
    }
}

void plant_vessel::on_control(const run_control& rc, wall_time now, actions& out)
{
    const bool active = ph_ != phase::idle;
    switch (rc.action) {
    case run_action::start:
        if ((active && rc.run_id == run_id_) || finished_.count(rc.run_id) != 0
            || (start_pending_ && pending_rc_.run_id == rc.run_id)) {
            // A late-joining plant sees the last START again (RunControl is latched); a run
            // that is going on, waiting, or over is not started again.
            out.log(log_level::debug,
                fmt::format("{} run {}: START ignored (already {})", vessel_, rc.run_id,
                    active ? "running" : "finished"));
            return;
        }
        if (active) {
            if (start_pending_) {
                publish_event(pending_rc_.run_id, event_kind::aborted,
                    fmt::format("superseded by run {} before it started", rc.run_id), out);
                finished_.insert(pending_rc_.run_id);
            }
            start_pending_ = true;
            pending_rc_ = rc;
            start_deadline_ = now + seconds(settings_.supersede_grace_s);
            return;
        }
        start_run(rc, now, out);
        return;
    case run_action::stop:
    case run_action::reset:
        if (active && (rc.run_id == 0 || rc.run_id == run_id_)) {
            end_run(true, event_kind::stopped,
                rc.action == run_action::stop ? "stopped by RunControl" : "reset by RunControl",
                now, out);
        }
        if (rc.action == run_action::reset) {
            s_ = {};
            k_ = 0;
            eta_[0] = eta_[1] = eta_[2] = 0;
        }
        return;
    }
}

void plant_vessel::start_run(const run_control& rc, wall_time now, actions& out)
{
    rc_ = rc;
    run_id_ = rc.run_id;
    k_ = 0;
    s_ = rc.initial;
    eta_[0] = eta_[1] = eta_[2] = 0;
    pending_eta_[0] = pending_eta_[1] = pending_eta_[2] = 0;
    have_cmd_ = have_wave_ = false;
    cmd_ = {};
    wave_ = {};
    rejected_this_step_ = 0;
    end_pending_ = false;
    held_ = false;
    participants_ = {};
    commander_ = rc.commander.empty() ? std::string("commander") : rc.commander;
    std::string bad = invalid_control(rc);
    if (bad.empty() && settings_.realtime_only && rc.mode == step_mode::lockstep) {
        bad = "lockstep, but this plant feeds a simulated receiver: its states reach the "
              "commander through the navigation feed on the wall clock; run in real time";
    }
    if (!bad.empty()) {
        ++counters_.controls_rejected;
        publish_event(rc.run_id, event_kind::fault, "invalid RunControl: " + bad, out);
        finished_.insert(rc.run_id);
        ph_ = phase::idle;
        return;
    }
    dt_s_ = rc.dt_s;
    dt_ = common::sim_duration::from_seconds(rc.dt_s);
    waves_ = rc.condition == sea_condition::waves;
    ++counters_.runs_started;
    out.log(log_level::info,
        fmt::format("{} run {}: START {} {} from ({:.2f} m, {:.2f} m, {:.2f}°), commander '{}'",
            vessel_, run_id_, rc.mode == step_mode::lockstep ? "lockstep" : "real time",
            waves_ ? "waves" : "calm", rc.initial.x, rc.initial.y, rc.initial.psi * deg_per_rad,
            commander_));
    if (rc.mode == step_mode::lockstep) {
        ph_ = phase::discovering;
        discovery_since_ = now;
        discovery_warned_ = false;
        deadline_ = now + seconds(std::max(rc.step_timeout_s, settings_.min_discovery_timeout_s));
        try_begin(now, out);
    } else {
        ph_ = phase::realtime;
        period_s_ = rc.dt_s / rc.warp;
        rt_start_ = now;
        command_fresh_.set_max_age(seconds(rc.step_timeout_s));
        command_fresh_.reset();
        held_rudder_rad_ = 0;
        publish_event(run_id_, event_kind::started, "", out);
        publish_state(out);
    }
}

void plant_vessel::try_begin(wall_time now, actions& out)
{
    run_needs needs;
    needs.vessel = vessel_;
    needs.commander = rc_.commander;
    needs.waves = waves_;
    needs.wait_for = settings_.wait_for;
    needs.min_state_readers = settings_.min_state_readers;
    readiness r = peers_.check_plant_run(needs);
    if (!r.ready) {
        last_missing_ = std::move(r.missing);
        return;
    }
    participants_ = std::move(r);
    if (held_) {
        held_ = false;
        counters_.held_s += to_seconds(now - held_since_);
    }
    publish_event(run_id_, event_kind::started, "", out);
    ph_ = phase::waiting;
    publish_state_and_wait(now, out);
}

void plant_vessel::publish_state_and_wait(wall_time now, actions& out)
{
    publish_state(out);
    have_cmd_ = false;
    have_wave_ = false;
    rejected_this_step_ = 0;
    waiting_since_ = now;
    deadline_ = now + seconds(rc_.step_timeout_s);
    resend_interval_s_ = settings_.resend_after_s;
    resend_at_ = now + seconds(resend_interval_s_);
}

bool plant_vessel::integrate(const dynamics::command& c, wall_time now, actions& out)
{
    try {
        const auto before = model_.counters();
        s_ = model_.step(s_, c, have_wave_ ? wave_ : dynamics::body_force{}, dt_s_, rc_.substeps);
        const auto& after = model_.counters();
        counters_.rudder_clamped += after.rudder - before.rudder;
        counters_.rpm_clamped += after.rpm - before.rpm;
    } catch (const common::domain_error& e) {
        end_run(true, event_kind::fault, e.what(), now, out);
        return false;
    }
    ++k_;
    ++counters_.steps;
    std::copy(std::begin(pending_eta_), std::end(pending_eta_), std::begin(eta_));
    if (!finite(published_pose())) {
        // Finite but huge displacements (a wave provider's overflow) superposed on the pose: no
        // state like that is published; the run ends with the displacement named.
        const std::string reason = fmt::format("the displacement of WaveForce({}) (surge {} m, "
                                               "sway {} m, yaw {} rad) makes the pose non-finite",
            k_ - 1, eta_[0], eta_[1], eta_[2]);
        eta_[0] = eta_[1] = eta_[2] = 0;
        end_run(true, event_kind::fault, reason, now, out);
        return false;
    }
    return true;
}

bool plant_vessel::after_state(wall_time now, actions& out)
{
    if (end_pending_) {
        end_run(false, event_kind::docked, "", now, out);
        return true;
    }
    if (t_of(k_) >= rc_.time_limit_s) {
        end_run(true, event_kind::timeout,
            fmt::format("time limit {} reached", fmt_s(rc_.time_limit_s)), now, out);
        return true;
    }
    return false;
}

void plant_vessel::try_advance(wall_time now, actions& out)
{
    if (ph_ != phase::waiting || !have_cmd_ || (waves_ && !have_wave_)) {
        return;
    }
    const double waited = to_seconds(now - waiting_since_);
    counters_.wait_s += waited;
    counters_.max_wait_s = std::max(counters_.max_wait_s, waited);
    if (!integrate(cmd_, now, out)) {
        return;
    }
    publish_state_and_wait(now, out);
    after_state(now, out);
}

void plant_vessel::on_command(const command_sample& c, wall_time now, actions& out)
{
    ++counters_.commands_in;
    if (ph_ == phase::idle || ph_ == phase::discovering || c.run_id != run_id_) {
        ++counters_.commands_ignored;
        return;
    }
    if (ph_ == phase::waiting && (c.step != k_ || have_cmd_)) {
        ++counters_.commands_ignored; // another step, or the answer to a re-sent state
        return;
    }
    if (!(finite_number(c.c.rudder_rad) && finite_number(c.c.rpm))) {
        // Never integrated. Lockstep: as if no answer came yet (a valid one may still come within
        // the step timeout, else the run is ABORTED and the reason counts these). Real time: the
        // previous valid command stays in force until it goes stale.
        ++counters_.commands_nonfinite;
        ++rejected_this_step_;
        out.log(log_level::warn,
            fmt::format("{} run {}: non-finite ShipCommand for step {} rejected (rudder {} rad, "
                        "rpm {})",
                vessel_, run_id_, c.step, c.c.rudder_rad, c.c.rpm));
        return;
    }
    cmd_ = c.c;
    have_cmd_ = true;
    if (ph_ == phase::realtime) {
        const bool was_fresh = command_fresh_.fresh();
        command_fresh_.on_sample(now);
        if (!was_fresh) {
            out.log(log_level::info,
                fmt::format("{} run {}: commands from '{}' in force (step {})", vessel_, run_id_,
                    commander_, c.step));
        }
        return;
    }
    try_advance(now, out);
}

void plant_vessel::on_commander_lost(wall_time, actions& out)
{
    if (ph_ != phase::realtime || !command_fresh_.source_alive()) {
        return;
    }
    command_fresh_.on_source_lost();
    out.log(log_level::warn,
        fmt::format("{} run {}: ShipCommand writer of '{}' lost (liveliness): rpm 0, rudder held "
                    "at {:.1f}° from t {:.1f} s",
            vessel_, run_id_, commander_, cmd_.rudder_rad * deg_per_rad, t_of(k_)));
}

void plant_vessel::on_wave(const wave_sample& w, wall_time now, actions& out)
{
    ++counters_.waves_in;
    if (!waves_ || ph_ == phase::idle || ph_ == phase::discovering || w.run_id != run_id_) {
        ++counters_.waves_ignored;
        return;
    }
    if (ph_ == phase::waiting && (w.step != k_ || have_wave_)) {
        ++counters_.waves_ignored;
        return;
    }
    if (!(finite_number(w.mean.x_n) && finite_number(w.mean.y_n) && finite_number(w.mean.n_nm)
            && finite_number(w.eta_surge_m) && finite_number(w.eta_sway_m)
            && finite_number(w.eta_yaw_rad))) {
        ++counters_.waves_nonfinite;
        out.log(log_level::warn,
            fmt::format(
                "{} run {}: non-finite WaveForce for step {} rejected", vessel_, run_id_, w.step));
        return;
    }
    wave_ = w.mean;
    have_wave_ = true;
    // Superposed from the next published state on (the force is held over [t_k, t_k+1]).
    pending_eta_[0] = w.eta_surge_m;
    pending_eta_[1] = w.eta_sway_m;
    pending_eta_[2] = w.eta_yaw_rad;
    if (ph_ == phase::waiting) {
        try_advance(now, out);
    }
}

void plant_vessel::on_event(const run_event& e, wall_time now, actions& out)
{
    if (e.origin == settings_.name) {
        return;
    }
    if (e.kind != event_kind::docked && e.kind != event_kind::fault) {
        return;
    }
    if (ph_ == phase::idle || e.run_id != run_id_) {
        // History from before this plant started, or a run that is over: remember it, so that
        // a replayed START of it is ignored.
        finished_.insert(e.run_id);
        return;
    }
    out.log(log_level::debug,
        fmt::format("{} run {}: {} from '{}' at step {}", vessel_, run_id_, name_of(e.kind),
            e.origin, e.step));
    if (ph_ == phase::realtime) {
        end_pending_ = true; // ends after the next step
        return;
    }
    if (ph_ == phase::discovering || k_ > e.step) {
        // The state following the commander's last command is already out.
        end_run(false, e.kind, "", now, out);
        return;
    }
    end_pending_ = true;
    end_step_ = e.step;
}

void plant_vessel::step_realtime(wall_time now, actions& out)
{
    dynamics::command c;
    const bool fresh = command_fresh_.check(now);
    if (fresh) {
        c = cmd_;
        held_rudder_rad_ = c.rudder_rad;
    } else {
        if (command_fresh_.last_change() == freshness_guard::change::became_stale) {
            out.log(log_level::warn,
                fmt::format("{} run {}: no fresh ShipCommand from '{}' ({}): rpm 0, rudder held "
                            "at {:.1f}° from t {:.1f} s",
                    vessel_, run_id_, commander_,
                    command_fresh_.source_alive() ? "older than " + fmt_s(rc_.step_timeout_s)
                                                  : std::string("writer lost"),
                    held_rudder_rad_ * deg_per_rad, t_of(k_)));
        }
        c = dynamics::command{held_rudder_rad_, 0.0};
        ++counters_.stale_commands;
    }
    if (!integrate(c, now, out)) {
        return;
    }
    publish_state(out);
    after_state(now, out);
}

wall_time plant_vessel::next_rt_step() const
{
    return rt_start_ + seconds(period_s_ * static_cast<double>(k_ + 1));
}

// During a lockstep run: a recorder that is not alive holds the step timeout; one that is gone
// ends the run (what it missed is lost). Any other participant matched with us that is not alive
// (a stopped process, or a dead one DDS has not timed out yet) holds it too, for its reliable
// readers hold our writers and our answerers' back; once it is gone the run goes on. Only the
// run's own answerers never hold it: a silent commander is what the step timeout is for.
void plant_vessel::watch_participants(wall_time now, actions& out)
{
    if (ph_ != phase::waiting && ph_ != phase::realtime) {
        return;
    }
    std::string not_alive;
    for (const auto& id : participants_.recorders) {
        switch (peers_.status(id)) {
        case liveness::alive:
            break;
        case liveness::not_alive:
            not_alive = peers_.describe(id);
            break;
        case liveness::gone:
            end_run(true, event_kind::aborted,
                fmt::format("{} lost at step {}: its participant left, so the samples it had "
                            "not received are lost",
                    peers_.describe(id), k_),
                now, out);
            return;
        }
    }
    if (not_alive.empty()) {
        for (const auto& id : peers_.stalled()) {
            if (std::find(participants_.answerers.begin(), participants_.answerers.end(), id)
                == participants_.answerers.end()) {
                not_alive = peers_.describe(id);
                break;
            }
        }
    }
    if (ph_ == phase::realtime) {
        return;
    }
    if (!not_alive.empty() && !held_) {
        held_ = true;
        held_since_ = now;
        held_for_ = not_alive;
        ++counters_.holds;
        out.log(log_level::warn,
            fmt::format("{} run {}: held at step {}: {} not alive (its samples wait in the "
                        "writers' histories)",
                vessel_, run_id_, k_, not_alive));
    } else if (not_alive.empty() && held_) {
        held_ = false;
        const auto held_for = now - held_since_;
        counters_.held_s += to_seconds(held_for);
        deadline_ += held_for;
        resend_at_ = now + seconds(resend_interval_s_);
        out.log(log_level::info,
            fmt::format("{} run {}: {} alive again after {:.1f} s: going on from step {}", vessel_,
                run_id_, held_for_, to_seconds(held_for), k_));
    }
}

void plant_vessel::on_peers(wall_time now, actions& out)
{
    if (ph_ == phase::discovering) {
        try_begin(now, out);
        return;
    }
    watch_participants(now, out);
}

std::string plant_vessel::silent_reason() const
{
    std::string reason;
    const auto why = [&](std::size_t index) -> std::string {
        if (index >= participants_.answerers.size()) {
            return {};
        }
        const auto& id = participants_.answerers[index];
        switch (peers_.status(id)) {
        case liveness::alive:
            return {};
        case liveness::not_alive:
            return " (" + peers_.describe(id) + " not alive)";
        case liveness::gone:
            return " (" + peers_.describe(id) + " has left)";
        }
        return {};
    };
    if (!have_cmd_) {
        reason = fmt::format("no {}ShipCommand from '{}' for step {} within {}",
            rejected_this_step_ > 0 ? "valid " : "", commander_, k_, fmt_s(rc_.step_timeout_s));
        if (rejected_this_step_ > 0) {
            reason += fmt::format(" ({} non-finite rejected)", rejected_this_step_);
        }
        reason += why(0);
    }
    if (waves_ && !have_wave_) {
        reason += (reason.empty() ? "" : "; ")
            + fmt::format("no WaveForce from the wave provider for step {} within {}", k_,
                fmt_s(rc_.step_timeout_s))
            + why(1);
    }
    if (output_blocked_) {
        reason += "; ShipState writer blocked: a reader is not acknowledging";
    }
    return reason;
}

void plant_vessel::on_tick(wall_time now, actions& out)
{
    if (start_pending_ && now >= start_deadline_ && ph_ != phase::idle) {
        end_run(true, event_kind::aborted, fmt::format("superseded by run {}", pending_rc_.run_id),
            now, out);
    }
    switch (ph_) {
    case phase::idle:
        return;
    case phase::discovering:
        try_begin(now, out);
        if (ph_ == phase::discovering && !discovery_warned_
            && now - discovery_since_ > seconds(1.0)) {
            discovery_warned_ = true;
            out.log(log_level::warn,
                fmt::format("{} run {}: still waiting for {}", vessel_, run_id_, last_missing_));
        }
        if (ph_ == phase::discovering && now >= deadline_) {
            // A process of a waited-for role that is there but not running (stopped, hung) is
            // waited for as long as DDS keeps it: the run starts when it runs again.
            for (const role r : settings_.wait_for) {
                if (const auto id = peers_.stalled_of(r, vessel_)) {
                    if (!held_) {
                        held_ = true;
                        held_since_ = now;
                        ++counters_.holds;
                        out.log(log_level::warn,
                            fmt::format("{} run {}: held before step 0: {} not alive", vessel_,
                                run_id_, peers_.describe(*id)));
                    }
                    deadline_ = now + seconds(1.0);
                    return;
                }
            }
            end_run(true, event_kind::aborted,
                fmt::format("not ready within {}: waiting for {}",
                    fmt_s(std::max(rc_.step_timeout_s, settings_.min_discovery_timeout_s)),
                    last_missing_),
                now, out);
        }
        return;
    case phase::waiting:
        watch_participants(now, out);
        if (ph_ != phase::waiting || held_) {
            return;
        }
        if (now >= deadline_) {
            if (end_pending_) {
                // The commander ended the run but never sent its last command.
                end_run(false, event_kind::docked, "", now, out);
                return;
            }
            end_run(true, event_kind::aborted, silent_reason(), now, out);
            return;
        }
        if (now >= resend_at_ && !output_blocked_) {
            out.push(make_state());
            ++counters_.states_resent;
            resend_interval_s_ = std::min(resend_interval_s_ * 2.0, settings_.resend_max_s);
            resend_at_ = now + seconds(resend_interval_s_);
        }
        return;
    case phase::realtime:
        watch_participants(now, out);
        for (int i = 0;
             i < settings_.max_catch_up_steps && ph_ == phase::realtime && now >= next_rt_step();
             ++i) {
            step_realtime(now, out);
        }
        return;
    }
}

std::optional<wall_time> plant_vessel::next_deadline() const
{
    std::optional<wall_time> next;
    const auto earliest = [&](wall_time t) { next = next ? std::min(*next, t) : t; };
    if (start_pending_) {
        earliest(start_deadline_);
    }
    switch (ph_) {
    case phase::idle:
        break;
    case phase::discovering:
        // Readiness normally changes with an input (a presence, a match); the deadline ends the
        // wait, and a one-second tick gives the "still waiting" warning.
        earliest(deadline_);
        if (!discovery_warned_) {
            earliest(discovery_since_ + seconds(1.0) + std::chrono::milliseconds(1));
        }
        break;
    case phase::waiting:
        if (!held_) {
            earliest(deadline_);
            earliest(resend_at_);
        }
        break;
    case phase::realtime:
        earliest(next_rt_step());
        break;
    }
    return next;
}

} // namespace harbour::protocol
