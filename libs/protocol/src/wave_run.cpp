#include "harbour/protocol/wave_run.hpp"

#include "harbour/common/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace harbour::protocol {

namespace {
constexpr double deg_per_rad = 180.0 / std::numbers::pi;
}

wave_side::wave_side(wave_settings settings)
    : settings_(std::move(settings))
{
    waves::validate(settings_.hull);
}

wave_side::vessel_run& wave_side::find_or_add(const std::string& id)
{
    for (auto& v : vessels_) {
        if (v->id == id) {
            return *v;
        }
    }
    vessels_.push_back(std::make_unique<vessel_run>());
    vessels_.back()->id = id;
    return *vessels_.back();
}

void wave_side::fault(vessel_run& v, std::uint32_t run_id, std::int64_t step, double t_s,
    const dynamics::state& s, const std::string& reason, actions& out)
{
    run_event e;
    e.vessel = v.id;
    e.run_id = run_id;
    e.kind = event_kind::fault;
    e.step = step;
    e.t_s = t_s;
    e.s = s;
    e.origin = settings_.name;
    e.reason = reason;
    out.push(std::move(e));
    out.log(log_level::error,
        fmt::format("{} run {}: FAULT at step {}: {}", v.id, run_id, step, reason));
}

void wave_side::on_control(const run_control& rc, actions& out)
{
    if (!settings_.vessel.empty() && rc.vessel != settings_.vessel) {
        return;
    }
    vessel_run& v = find_or_add(rc.vessel);
    const auto drop_early
        = [&] { std::erase_if(v.early, [&](const auto& s) { return s.run_id == rc.run_id; }); };
    if (rc.action == run_action::stop) {
        if (v.active && v.run_id == rc.run_id) {
            v.active = false;
        }
        return;
    }
    if (rc.action == run_action::reset) {
        v.active = false;
        return;
    }
    if (v.started.count(rc.run_id) != 0) {
        return;
    }
    v.started.insert(rc.run_id);
    v.active = false;
    v.model.reset();
    v.run_id = rc.run_id;
    v.last_step = -1;
    v.last = {};
    if (rc.condition != sea_condition::waves) {
        ++counters_.runs_calm;
        drop_early();
        return;
    }
    waves::wave_params p = rc.waves;
    p.seed = rc.seed;
    try {
        v.model = waves::make_wave_model(p, settings_.hull);
    } catch (const common::input_error& e) {
        ++counters_.runs_rejected;
        drop_early();
        fault(
            v, rc.run_id, 0, 0.0, rc.initial, std::string("bad wave parameters: ") + e.what(), out);
        return;
    }
    v.active = true;
    ++counters_.runs_started;
    if (p.model == "irregular") {
        out.log(log_level::info,
            fmt::format("{} run {}: irregular waves Hs {:.3f} m, Tp {:.2f} s, gamma {:.1f}, {} "
                        "components, towards {:.1f} deg, seed {}",
                v.id, v.run_id, p.hs_m, p.tp_s, p.gamma, p.components,
                p.direction_rad * deg_per_rad, p.seed));
    } else {
        out.log(log_level::info,
            fmt::format("{} run {}: {} waves a {:.3f} m, lambda {:.3f} m, towards {:.1f} deg", v.id,
                v.run_id, p.model, p.amplitude_m, waves::wavelength_of(p, settings_.hull),
                p.direction_rad * deg_per_rad));
    }
    // States of this run that overtook its START, in step order.
    std::vector<state_sample> mine;
    for (const auto& s : v.early) {
        if (s.run_id == rc.run_id) {
            mine.push_back(s);
        }
    }
    drop_early();
    std::sort(
        mine.begin(), mine.end(), [](const auto& a, const auto& b) { return a.step < b.step; });
    for (const auto& s : mine) {
        answer(v, s, out);
    }
}

void wave_side::on_state(const state_sample& s, actions& out)
{
    ++counters_.states_in;
    if (!settings_.vessel.empty() && s.vessel != settings_.vessel) {
        ++counters_.states_ignored;
        return;
    }
    vessel_run& v = find_or_add(s.vessel);
    if (v.started.count(s.run_id) == 0) {
        ++counters_.states_early;
        if (v.early.size() >= settings_.max_early_states) {
            v.early.erase(v.early.begin());
        }
        v.early.push_back(s);
        return;
    }
    if (!v.active || s.run_id != v.run_id) {
        ++counters_.states_ignored;
        return;
    }
    answer(v, s, out);
}

void wave_side::answer(vessel_run& v, const state_sample& s, actions& out)
{
    if (s.step == v.last_step) {
        ++counters_.states_repeated;
        out.push(v.last);
        ++counters_.forces_out;
        return;
    }
    if (s.step < v.last_step) {
        ++counters_.states_ignored;
        return;
    }
    // ShipState(k) carries the maneuvering pose plus the displacement of WaveForce(k−1).
    const bool follows = s.step == v.last_step + 1;
    const double eta_s = follows ? v.last.eta_surge_m : 0.0;
    const double eta_w = follows ? v.last.eta_sway_m : 0.0;
    const double eta_y = follows ? v.last.eta_yaw_rad : 0.0;
    waves::ship_pose pose;
    pose.psi_rad = s.s.psi - eta_y;
    const double c = std::cos(pose.psi_rad), sn = std::sin(pose.psi_rad);
    pose.x_m = s.s.x - (eta_s * c - eta_w * sn);
    pose.y_m = s.s.y - (eta_s * sn + eta_w * c);
    const waves::ship_velocity vel{s.s.u, s.s.v, s.s.r};
    waves::wave_response r;
    try {
        if (!std::isfinite(s.t_s)) {
            throw common::domain_error("wave model: non-finite sim time");
        }
        if (!common::sim_duration::representable(s.t_s)) {
            throw common::domain_error(
                fmt::format("wave model: sim time {} s is beyond the sim clock's ±{:g} s", s.t_s,
                    common::sim_duration::max_seconds));
        }
        r = v.model->evaluate(
            pose, vel, common::sim_time(common::sim_duration::from_seconds(s.t_s)));
        // Finite parameters can still overflow (an amplitude of 1e180 m is finite): never send
        // the plant a force it would reject, which would end the run ABORTED for a silent
        // provider instead of FAULT for the reason.
        if (!(std::isfinite(r.mean.x_n) && std::isfinite(r.mean.y_n) && std::isfinite(r.mean.n_nm)
                && std::isfinite(r.eta.surge_m) && std::isfinite(r.eta.sway_m)
                && std::isfinite(r.eta.yaw_rad))) {
            const auto what = fmt::format("X {} N, Y {} N, N {} N·m, eta {} m, {} m, {} rad",
                r.mean.x_n, r.mean.y_n, r.mean.n_nm, r.eta.surge_m, r.eta.sway_m, r.eta.yaw_rad);
            throw common::domain_error("wave model: non-finite response (" + what + ")");
        }
    } catch (const common::domain_error& e) {
        ++counters_.faults;
        v.active = false;
        fault(v, v.run_id, s.step, s.t_s, s.s,
            "wave forces for step " + std::to_string(s.step) + ": " + e.what(), out);
        return;
    }
    wave_sample w;
    w.vessel = s.vessel;
    w.run_id = s.run_id;
    w.step = s.step;
    w.t_s = s.t_s;
    w.mean = dynamics::body_force{r.mean.x_n, r.mean.y_n, r.mean.n_nm};
    w.eta_surge_m = r.eta.surge_m;
    w.eta_sway_m = r.eta.sway_m;
    w.eta_yaw_rad = r.eta.yaw_rad;
    v.last_step = s.step;
    v.last = w;
    out.push(std::move(w));
    ++counters_.forces_out;
}

} // namespace harbour::protocol
