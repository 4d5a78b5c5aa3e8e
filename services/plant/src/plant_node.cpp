// The plant node: RunControl in, ShipState and RunEvent out, ShipCommand and WaveForce as the
// answers a step waits for (lockstep) or the latest inputs (real time). docs/protocol.md has the
// protocol this implements; the comments here say why things are done the way they are.
//
// Hot path (lockstep): waitset wake → take the commands → integrate → write the next state. No
// allocation, no formatting (spdlog debug calls check the level before formatting), no sleeps.

#include "harbour/plant/plant_node.hpp"

#include "harbour/common/error.hpp"
#include "harbour/common/sim_time.hpp"
#include "harbour/dynamics/model.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace harbour::plant {

namespace {

using steady = std::chrono::steady_clock;
using fsec = std::chrono::duration<double>;

constexpr dds_attach_t tok_control = 1;
constexpr dds_attach_t tok_command = 2;
constexpr dds_attach_t tok_wave = 3;
constexpr dds_attach_t tok_event = 4;
constexpr dds_attach_t tok_guard = 5;
constexpr dds_attach_t tok_command_status = 6;
constexpr dds_attach_t tok_state_status = 7;
constexpr dds_attach_t tok_wave_status = 8;

// Longest a lockstep run waits for its commander (and wave provider) to be discovered before
// ShipState(0): at least this, or the run's step timeout if longer.
constexpr double min_discovery_timeout_s = 5.0;
// How long a START that arrives during an active run waits for that run's terminal event
// before it supersedes the run (ABORTED "superseded by run N").
constexpr double supersede_grace_s = 0.1;
// How long a newly seen commander or wave provider must have been matched on this side before
// the first ShipState(0) is sent to it (its side of the match completes meanwhile).
constexpr std::chrono::milliseconds first_contact_settle{250};
// Lockstep discovery (before ShipState(0)) is re-checked this often besides on status wakes.
constexpr std::chrono::milliseconds discovery_recheck{50};
// Real time: at most this many overdue steps are integrated in one go before the loop looks at
// its inputs again (a stalled process catches up in bursts, not in one unbounded loop).
constexpr int max_catch_up_steps = 50;

enum class phase {
    idle,
    discovering, // lockstep: START accepted, waiting until the commander can hear ShipState(0)
    waiting, // lockstep: ShipState(k) out, waiting for ShipCommand(k) (and WaveForce(k))
    realtime, // real time: stepping on the wall clock
};

bool finite(double a)
{
    return std::isfinite(a);
}

struct vessel {
    std::string id;
    std::unique_ptr<dynamics::plant_model> model;
    phase ph = phase::idle;
    harbour_msg_RunControl rc{};
    std::uint32_t run_id = 0;
    std::int64_t k = 0;
    dynamics::state s{}; // low-frequency (maneuvering) state at step k
    common::sim_duration dt{};
    double dt_s = 0.1;
    int substeps = 10;
    bool waves = false;
    std::string commander;

    // Answers for step k (lockstep) or the latest ones (real time).
    bool have_cmd = false;
    dynamics::command cmd{};
    bool have_wave = false;
    dynamics::body_force wave{};
    double eta_surge_m = 0, eta_sway_m = 0, eta_yaw_rad = 0; // superposed on the published pose
    double pending_eta[3] = {0, 0, 0}; // from WaveForce(k): superposed from ShipState(k+1) on
    std::uint64_t rejected_this_step = 0;
    steady::time_point deadline{};
    steady::time_point waiting_since{};

    // A terminal RunEvent from the commander for this run: end after the state that follows
    // command(end_step).
    bool end_pending = false;
    std::int64_t end_step = -1;

    // Real time.
    steady::time_point rt_start{};
    double period_s = 0.1; // wall seconds per step = dt / warp
    steady::time_point cmd_received{};
    bool commander_alive = false; // a valid command came and its writer has not gone since
    bool stale = true; // the last step ran with rpm 0
    double held_rudder_rad = 0;

    std::set<std::uint32_t> finished; // run ids that ended (START replays are ignored)

    steady::time_point discovery_since{};
    bool discovery_warned = false;

    // A START that arrived while a run was active, held for supersede_grace_s.
    bool start_pending = false;
    harbour_msg_RunControl pending_rc{};
    steady::time_point start_deadline{};
};

std::string fmt_s(double s)
{
    return fmt::format("{:.1f} s", s);
}

} // namespace

struct plant_node::impl {
    plant_options opt;
    dds::participant pp;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::topic<harbour_msg_ShipCommand> t_command;
    dds::topic<harbour_msg_WaveForce> t_wave;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::reader<harbour_msg_RunControl> r_control;
    dds::reader<harbour_msg_ShipCommand> r_command;
    dds::reader<harbour_msg_WaveForce> r_wave;
    dds::reader<harbour_msg_RunEvent> r_event;
    dds::writer<harbour_msg_ShipState> w_state;
    dds::writer<harbour_msg_RunEvent> w_event;
    dds::read_condition c_control, c_command, c_wave, c_event;
    dds::guard_condition guard;
    dds::waitset ws;
    std::atomic<bool> stop_requested{false};
    // Guards everything below: the loop thread and the receive callbacks both use it.
    std::mutex mutex;
    std::string fatal; // an exception from a receive callback, rethrown by run()
    // Every ShipState and RunEvent leaves through it, in order; writes never block (a receive
    // callback must not) and what could not go at once is sent by the loop thread.
    dds::outbox out;
    // When each answering process was first seen with both endpoints matched.
    std::vector<std::pair<dds_guid_t, steady::time_point>> first_contact;
    plant_counters counters;
    std::vector<std::unique_ptr<vessel>> vessels;

    explicit impl(plant_options o)
        : opt(std::move(o))
        , pp(opt.domain)
        , t_control(pp)
        , t_state(pp)
        , t_command(pp)
        , t_wave(pp)
        , t_event(pp)
        , r_control(pp, t_control, dds::qos::latched())
        , r_command(pp, t_command, dds::qos::state_stream())
        , r_wave(pp, t_wave, dds::qos::state_stream())
        , r_event(pp, t_event, dds::qos::events())
        , w_state(pp, t_state, dds::qos::state_stream_nonblocking())
        , w_event(pp, t_event, dds::qos::events_nonblocking())
        , c_control(r_control)
        , c_command(r_command)
        , c_wave(r_wave)
        , c_event(r_event)
        , guard(pp)
        , ws(pp)
    {
        // Validate the ship once here, so a bad ship file fails at start-up, not at the first run.
        dynamics::plant_model check(opt.ship);
        (void)check;
        ws.attach(c_control, tok_control);
        if (opt.dispatch == dispatch::listener) {
            // The lockstep hot path on Cyclone's receive thread: no hop to this loop's thread.
            r_command.on_data_available([this] { on_answers_callback(true, false); });
            r_wave.on_data_available([this] { on_answers_callback(false, true); });
        } else {
            ws.attach(c_command, tok_command);
            ws.attach(c_wave, tok_wave);
        }
        ws.attach(c_event, tok_event);
        ws.attach(guard, tok_guard);
        r_command.set_status_mask(DDS_LIVELINESS_CHANGED_STATUS | DDS_SUBSCRIPTION_MATCHED_STATUS);
        ws.attach(r_command, tok_command_status);
        w_state.set_status_mask(DDS_PUBLICATION_MATCHED_STATUS);
        ws.attach(w_state, tok_state_status);
        r_wave.set_status_mask(DDS_SUBSCRIPTION_MATCHED_STATUS);
        ws.attach(r_wave, tok_wave_status);
    }

    // Deleting the participant first deletes every reader, and Cyclone waits for a running
    // data-available callback: none can run while the members below are being destroyed.
    ~impl() { pp.reset(); }

    bool serves(std::string_view id) const { return opt.vessel.empty() || opt.vessel == id; }

    vessel* find(std::string_view id)
    {
        for (auto& v : vessels) {
            if (v->id == id) {
                return v.get();
            }
        }
        return nullptr;
    }

    vessel& find_or_add(std::string_view id)
    {
        if (vessel* v = find(id)) {
            return *v;
        }
        auto v = std::make_unique<vessel>();
        v->id = std::string(id);
        v->model = std::make_unique<dynamics::plant_model>(opt.ship);
        vessels.push_back(std::move(v));
        return *vessels.back();
    }

    // --- publishing -------------------------------------------------------------------------

    template <class T> void send(const dds::writer<T>& w, const T& sample)
    {
        if (!out.write(w, sample)) {
            guard.trigger(); // the loop thread drains the outbox
        }
    }

    // The pose everyone sees: the maneuvering state plus the first-order wave-frequency
    // displacement (body-frame surge/sway rotated to earth by ψ), as a GPS on the boat would.
    void fill_pose(const vessel& v, double& x, double& y, double& psi) const
    {
        const double c = std::cos(v.s.psi), sn = std::sin(v.s.psi);
        x = v.s.x + v.eta_surge_m * c - v.eta_sway_m * sn;
        y = v.s.y + v.eta_surge_m * sn + v.eta_sway_m * c;
        psi = v.s.psi + v.eta_yaw_rad;
    }

    double t_of(const vessel& v, std::int64_t k) const
    {
        return common::sim_time::at_step(k, v.dt).seconds();
    }

    void publish_state(vessel& v)
    {
        harbour_msg_ShipState m{};
        dds::set_string(m.vessel_id, v.id);
        m.run_id = v.run_id;
        m.step = v.k;
        m.t = t_of(v, v.k);
        fill_pose(v, m.x, m.y, m.psi);
        m.u = v.s.u;
        m.v = v.s.v;
        m.r = v.s.r;
        m.source = harbour_msg_SOURCE_SIMULATION;
        m.valid = harbour_msg_STATE_VALID_POSE | harbour_msg_STATE_VALID_VELOCITY;
        send(w_state, m);
        ++counters.states_out;
    }

    void publish_event(
        const vessel& v, std::uint32_t run_id, harbour_msg_EventKind kind, std::string_view reason)
    {
        harbour_msg_RunEvent e{};
        dds::set_string(e.vessel_id, v.id);
        e.run_id = run_id;
        e.kind = kind;
        e.step = v.k;
        e.t = t_of(v, v.k);
        fill_pose(v, e.x, e.y, e.psi);
        e.u = v.s.u;
        e.v = v.s.v;
        e.r = v.s.r;
        dds::set_string_truncated(e.origin, opt.name);
        dds::set_string_truncated(e.reason, reason);
        send(w_event, e);
        const auto level = kind == harbour_msg_EVENT_STARTED ? spdlog::level::debug
            : kind == harbour_msg_EVENT_ABORTED || kind == harbour_msg_EVENT_FAULT
            ? spdlog::level::warn
            : spdlog::level::info;
        spdlog::log(level, "{} run {}: {} at step {} (t {:.1f} s){}{}", v.id, run_id,
            dds::event_kind_name(kind), v.k, e.t, reason.empty() ? "" : ": ", reason);
    }

    // Ends the active run; publishes `kind` unless the run was ended by someone else's event.
    void end_run(vessel& v, bool publish, harbour_msg_EventKind kind, std::string_view reason)
    {
        if (publish) {
            publish_event(v, v.run_id, kind, reason);
            switch (kind) {
            case harbour_msg_EVENT_TIMEOUT:
                ++counters.runs_timeout;
                break;
            case harbour_msg_EVENT_ABORTED:
                ++counters.runs_aborted;
                break;
            case harbour_msg_EVENT_FAULT:
                ++counters.runs_fault;
                break;
            case harbour_msg_EVENT_STOPPED:
                ++counters.runs_stopped;
                break;
            default:
                break;
            }
        } else {
            ++counters.runs_ended_by_commander;
            spdlog::info("{} run {}: ended by '{}' after step {} (t {:.1f} s)", v.id, v.run_id,
                v.commander, v.k, t_of(v, v.k));
        }
        v.finished.insert(v.run_id);
        v.ph = phase::idle;
        v.end_pending = false;
        if (v.start_pending) {
            v.start_pending = false;
            start_run(v, v.pending_rc);
        }
    }

    // --- RunControl ---------------------------------------------------------------------------

    static std::string invalid_control(const harbour_msg_RunControl& rc)
    {
        if (!(finite(rc.x0) && finite(rc.y0) && finite(rc.psi0) && finite(rc.u0) && finite(rc.v0)
                && finite(rc.r0))) {
            return "initial state is not finite";
        }
        if (!(finite(rc.dt) && rc.dt > 0.0 && rc.dt <= 10.0)) {
            return fmt::format("dt = {} s must be in (0, 10]", rc.dt);
        }
        if (rc.substeps < 1 || rc.substeps > 10000) {
            return fmt::format("substeps = {} must be in [1, 10000]", rc.substeps);
        }
        if (!(finite(rc.time_limit_s) && rc.time_limit_s > 0.0)) {
            return fmt::format("time_limit_s = {} must be > 0", rc.time_limit_s);
        }
        if (rc.mode != harbour_msg_MODE_LOCKSTEP && rc.mode != harbour_msg_MODE_REALTIME) {
            return fmt::format("unknown mode {}", static_cast<int>(rc.mode));
        }
        if (rc.condition != harbour_msg_CONDITION_CALM
            && rc.condition != harbour_msg_CONDITION_WAVES) {
            return fmt::format("unknown condition {}", static_cast<int>(rc.condition));
        }
        if (!(finite(rc.step_timeout_s) && rc.step_timeout_s > 0.0)) {
            return fmt::format("step_timeout_s = {} must be > 0", rc.step_timeout_s);
        }
        if (rc.mode == harbour_msg_MODE_REALTIME && !(finite(rc.warp) && rc.warp > 0.0)) {
            return fmt::format("warp = {} must be > 0 in real time", rc.warp);
        }
        return {};
    }

    void on_control(const harbour_msg_RunControl& rc)
    {
        const std::string_view id = dds::get_string(rc.vessel_id);
        if (!serves(id)) {
            return;
        }
        vessel& v = find_or_add(id);
        const bool active = v.ph != phase::idle;
        switch (rc.action) {
        case harbour_msg_ACTION_START:
            if ((active && rc.run_id == v.run_id) || v.finished.count(rc.run_id) != 0) {
                // A late-joining plant sees the last START again (TRANSIENT_LOCAL); a run that
                // is going on or is over is not restarted.
                spdlog::debug("{} run {}: START ignored (already {})", v.id, rc.run_id,
                    active ? "running" : "finished");
                return;
            }
            if (active) {
                // The campaign sends the next START as soon as it sees the commander's DOCKED,
                // which may reach this plant after the START (two writers, no common order).
                // Hold the START briefly: a terminal event for the old run ends it cleanly and
                // starts the new one at once; only after the grace is the old run superseded.
                if (v.start_pending) {
                    publish_event(v, v.pending_rc.run_id, harbour_msg_EVENT_ABORTED,
                        fmt::format("superseded by run {} before it started", rc.run_id));
                }
                v.start_pending = true;
                v.pending_rc = rc;
                v.start_deadline = steady::now()
                    + std::chrono::duration_cast<steady::duration>(fsec(supersede_grace_s));
                return;
            }
            start_run(v, rc);
            return;
        case harbour_msg_ACTION_STOP:
        case harbour_msg_ACTION_RESET:
            if (active && (rc.run_id == 0 || rc.run_id == v.run_id)) {
                end_run(v, true, harbour_msg_EVENT_STOPPED,
                    rc.action == harbour_msg_ACTION_STOP ? "stopped by RunControl"
                                                         : "reset by RunControl");
            }
            if (rc.action == harbour_msg_ACTION_RESET) {
                v.s = {};
                v.k = 0;
                v.eta_surge_m = v.eta_sway_m = v.eta_yaw_rad = 0;
            }
            return;
        }
        spdlog::warn(
            "{}: RunControl with unknown action {} ignored", v.id, static_cast<int>(rc.action));
    }

    void start_run(vessel& v, const harbour_msg_RunControl& rc)
    {
        v.rc = rc;
        v.run_id = rc.run_id;
        v.k = 0;
        v.s = dynamics::state{rc.x0, rc.y0, rc.psi0, rc.u0, rc.v0, rc.r0};
        v.eta_surge_m = v.eta_sway_m = v.eta_yaw_rad = 0;
        v.have_cmd = v.have_wave = false;
        v.pending_eta[0] = v.pending_eta[1] = v.pending_eta[2] = 0;
        v.cmd = {};
        v.wave = {};
        v.rejected_this_step = 0;
        v.end_pending = false;
        v.commander = dds::get_string(rc.commander).empty()
            ? std::string("commander")
            : std::string(dds::get_string(rc.commander));
        const std::string bad = invalid_control(rc);
        if (!bad.empty()) {
            ++counters.controls_rejected;
            publish_event(v, rc.run_id, harbour_msg_EVENT_FAULT, "invalid RunControl: " + bad);
            v.finished.insert(rc.run_id);
            v.ph = phase::idle;
            return;
        }
        v.dt_s = rc.dt;
        v.dt = common::sim_duration::from_seconds(rc.dt);
        v.substeps = static_cast<int>(rc.substeps);
        v.waves = rc.condition == harbour_msg_CONDITION_WAVES;
        ++counters.runs_started;
        spdlog::info("{} run {}: START {} {} from ({:.2f} m, {:.2f} m, {:.2f}°), commander '{}'",
            v.id, v.run_id, rc.mode == harbour_msg_MODE_LOCKSTEP ? "lockstep" : "real time",
            v.waves ? "waves" : "calm", rc.x0, rc.y0, rc.psi0 * 180.0 / std::numbers::pi,
            v.commander);
        const auto now = steady::now();
        if (rc.mode == harbour_msg_MODE_LOCKSTEP) {
            v.ph = phase::discovering;
            v.discovery_since = now;
            v.discovery_warned = false;
            v.deadline = now
                + std::chrono::duration_cast<steady::duration>(
                    fsec(std::max(rc.step_timeout_s, min_discovery_timeout_s)));
            try_begin(v);
        } else {
            v.ph = phase::realtime;
            v.period_s = rc.dt / rc.warp;
            v.rt_start = now;
            v.commander_alive = false;
            v.stale = true;
            v.held_rudder_rad = 0;
            publish_event(v, v.run_id, harbour_msg_EVENT_STARTED, "");
            publish_state(v);
        }
    }

    // Lockstep: ShipState(0) goes out only when the commander (and in waves the wave provider)
    // will receive it. A reliable writer delivers to the readers matched when it writes, and a
    // VOLATILE reader that matches the writer only afterwards skips what was written before.
    // This plant sees its own side of the match only; the other side completes within
    // milliseconds of it on loopback, so a process is trusted once it has been seen with both
    // endpoints for first_contact_settle (once per process, not per run).
    //
    // Contacts are noted whenever a match changes, not only once a START is waiting, so the
    // settle time runs out while the launcher is still discovering: the first run of a campaign
    // does not pay it (it did: 0.25 s in calm, and 0.5 s in waves, where the provider was only
    // looked at once the commander had settled).
    void note_contacts()
    {
        const auto readers = w_state.matched_reader_participants();
        const auto now = steady::now();
        const auto note = [&](const std::vector<dds_guid_t>& writers) {
            for (const auto& p : writers) {
                const bool reads_state = std::any_of(readers.begin(), readers.end(),
                    [&](const dds_guid_t& q) { return dds::same_guid(p, q); });
                const bool known = std::any_of(first_contact.begin(), first_contact.end(),
                    [&](const auto& c) { return dds::same_guid(c.first, p); });
                if (reads_state && !known) {
                    first_contact.emplace_back(p, now);
                }
            }
        };
        note(r_command.matched_writer_participants());
        note(r_wave.matched_writer_participants());
    }

    bool participants_ready(const vessel& v)
    {
        note_contacts();
        const auto readers = w_state.matched_reader_participants();
        if (readers.size() < opt.min_state_readers) {
            return false;
        }
        const auto now = steady::now();
        const auto settled = [&](const dds_guid_t& p) {
            if (std::none_of(readers.begin(), readers.end(),
                    [&](const dds_guid_t& q) { return dds::same_guid(p, q); })) {
                return false;
            }
            for (const auto& [guid, since] : first_contact) {
                if (dds::same_guid(guid, p)) {
                    return now - since >= first_contact_settle;
                }
            }
            return false;
        };
        const auto commanders = r_command.matched_writer_participants();
        if (std::none_of(commanders.begin(), commanders.end(), settled)) {
            return false;
        }
        if (v.waves) {
            const auto providers = r_wave.matched_writer_participants();
            if (std::none_of(providers.begin(), providers.end(), settled)) {
                return false;
            }
        }
        return true;
    }

    void try_begin(vessel& v)
    {
        if (!participants_ready(v)) {
            return;
        }
        publish_event(v, v.run_id, harbour_msg_EVENT_STARTED, "");
        v.ph = phase::waiting;
        publish_state_and_wait(v, steady::now());
    }

    void publish_state_and_wait(vessel& v, steady::time_point now)
    {
        publish_state(v);
        v.have_cmd = false;
        v.have_wave = false;
        v.rejected_this_step = 0;
        v.waiting_since = now;
        v.deadline = now + std::chrono::duration_cast<steady::duration>(fsec(v.rc.step_timeout_s));
    }

    // --- answers ------------------------------------------------------------------------------

    void on_command(const harbour_msg_ShipCommand& c, steady::time_point now)
    {
        ++counters.commands_in;
        vessel* v = find(dds::get_string(c.vessel_id));
        if (v == nullptr || v->ph == phase::idle || v->ph == phase::discovering
            || c.run_id != v->run_id) {
            ++counters.commands_ignored;
            return;
        }
        if (v->ph == phase::waiting && (c.step != v->k || v->have_cmd)) {
            ++counters.commands_ignored;
            return;
        }
        if (!(finite(c.rudder) && finite(c.rpm))) {
            // Never integrated. Lockstep: as if no answer came yet (a valid one may still come
            // within the step timeout, else the run is ABORTED and the reason counts these).
            // Real time: the previous valid command stays in force until it goes stale.
            ++counters.commands_nonfinite;
            ++v->rejected_this_step;
            spdlog::warn("{} run {}: non-finite ShipCommand for step {} rejected (rudder {} rad, "
                         "rpm {})",
                v->id, v->run_id, c.step, c.rudder, c.rpm);
            return;
        }
        v->cmd = dynamics::command{c.rudder, c.rpm};
        v->have_cmd = true;
        if (v->ph == phase::realtime) {
            v->cmd_received = now;
            if (!v->commander_alive) {
                spdlog::info("{} run {}: commands from '{}' in force (step {})", v->id, v->run_id,
                    v->commander, c.step);
            }
            v->commander_alive = true;
        }
    }

    void on_command_writer_gone(std::string_view id)
    {
        vessel* v = find(id);
        if (v == nullptr || v->ph != phase::realtime || !v->commander_alive) {
            return;
        }
        v->commander_alive = false;
        spdlog::warn("{} run {}: ShipCommand writer of '{}' lost (liveliness): rpm 0, rudder held "
                     "at {:.1f}° from t {:.1f} s",
            v->id, v->run_id, v->commander, v->cmd.rudder_rad * 180.0 / std::numbers::pi,
            t_of(*v, v->k));
    }

    void on_wave(const harbour_msg_WaveForce& w)
    {
        ++counters.waves_in;
        vessel* v = find(dds::get_string(w.vessel_id));
        if (v == nullptr || !v->waves || v->ph == phase::idle || v->ph == phase::discovering
            || w.run_id != v->run_id) {
            ++counters.waves_ignored;
            return;
        }
        if (v->ph == phase::waiting && (w.step != v->k || v->have_wave)) {
            ++counters.waves_ignored;
            return;
        }
        if (!(finite(w.x_n) && finite(w.y_n) && finite(w.n_nm) && finite(w.eta_surge_m)
                && finite(w.eta_sway_m) && finite(w.eta_yaw_rad))) {
            ++counters.waves_nonfinite;
            spdlog::warn(
                "{} run {}: non-finite WaveForce for step {} rejected", v->id, v->run_id, w.step);
            return;
        }
        v->wave = dynamics::body_force{w.x_n, w.y_n, w.n_nm};
        v->have_wave = true;
        // Superposed from the next published state on (the force is held over [t_k, t_k+1]).
        v->pending_eta[0] = w.eta_surge_m;
        v->pending_eta[1] = w.eta_sway_m;
        v->pending_eta[2] = w.eta_yaw_rad;
    }

    void on_event(const harbour_msg_RunEvent& e)
    {
        const std::string_view origin = dds::get_string(e.origin);
        if (origin == opt.name) {
            return;
        }
        const std::string_view id = dds::get_string(e.vessel_id);
        if (!serves(id)) {
            return;
        }
        const bool terminal
            = e.kind == harbour_msg_EVENT_DOCKED || e.kind == harbour_msg_EVENT_FAULT;
        if (!terminal) {
            return;
        }
        vessel* v = find(id);
        if (v == nullptr) {
            // History from before this plant started: remember so a replayed START is ignored.
            find_or_add(id).finished.insert(e.run_id);
            return;
        }
        if (v->ph == phase::idle || e.run_id != v->run_id) {
            v->finished.insert(e.run_id);
            return;
        }
        spdlog::debug("{} run {}: {} from '{}' at step {}", v->id, v->run_id,
            dds::event_kind_name(e.kind), origin, e.step);
        if (v->ph == phase::realtime) {
            v->end_pending = true; // ends after the next step
            return;
        }
        if (v->ph == phase::discovering || v->k > e.step) {
            // The state following the commander's last command is already out.
            end_run(*v, false, e.kind, "");
            return;
        }
        v->end_pending = true;
        v->end_step = e.step;
    }

    // --- stepping -----------------------------------------------------------------------------

    // Integrates [t_k, t_k + dt]; false if the model refused (the run then ended FAULT).
    bool integrate(vessel& v, const dynamics::command& c)
    {
        try {
            const auto before = v.model->counters();
            v.s = v.model->step(
                v.s, c, v.have_wave ? v.wave : dynamics::body_force{}, v.dt_s, v.substeps);
            const auto& after = v.model->counters();
            counters.rudder_clamped += after.rudder - before.rudder;
            counters.rpm_clamped += after.rpm - before.rpm;
        } catch (const common::domain_error& e) {
            end_run(v, true, harbour_msg_EVENT_FAULT, e.what());
            return false;
        }
        ++v.k;
        ++counters.steps;
        v.eta_surge_m = v.pending_eta[0];
        v.eta_sway_m = v.pending_eta[1];
        v.eta_yaw_rad = v.pending_eta[2];
        return true;
    }

    // After ShipState(k) went out: the run ends if the commander ended it or time is up.
    bool after_state(vessel& v)
    {
        if (v.end_pending) {
            end_run(v, false, harbour_msg_EVENT_DOCKED, "");
            return true;
        }
        if (t_of(v, v.k) >= v.rc.time_limit_s) {
            end_run(v, true, harbour_msg_EVENT_TIMEOUT,
                fmt::format("time limit {} reached", fmt_s(v.rc.time_limit_s)));
            return true;
        }
        return false;
    }

    void try_advance(vessel& v, steady::time_point now)
    {
        if (v.ph != phase::waiting || !v.have_cmd || (v.waves && !v.have_wave)) {
            return;
        }
        const double waited = fsec(now - v.waiting_since).count();
        counters.wait_s += waited;
        counters.max_wait_s = std::max(counters.max_wait_s, waited);
        if (!integrate(v, v.cmd)) {
            return;
        }
        publish_state_and_wait(v, now);
        after_state(v);
    }

    void step_realtime(vessel& v, steady::time_point now)
    {
        const auto stale_after
            = std::chrono::duration_cast<steady::duration>(fsec(v.rc.step_timeout_s));
        const bool fresh = v.have_cmd && v.commander_alive && now - v.cmd_received <= stale_after;
        dynamics::command c;
        if (fresh) {
            c = v.cmd;
            v.held_rudder_rad = c.rudder_rad;
            v.stale = false;
        } else {
            if (!v.stale) {
                spdlog::warn("{} run {}: no fresh ShipCommand from '{}' ({}): rpm 0, rudder held "
                             "at {:.1f}° from t {:.1f} s",
                    v.id, v.run_id, v.commander,
                    v.commander_alive ? "older than " + fmt_s(v.rc.step_timeout_s)
                                      : std::string("writer lost"),
                    v.held_rudder_rad * 180.0 / std::numbers::pi, t_of(v, v.k));
            }
            v.stale = true;
            c = dynamics::command{v.held_rudder_rad, 0.0};
            ++counters.stale_commands;
        }
        if (!integrate(v, c)) {
            return;
        }
        publish_state(v);
        after_state(v);
    }

    steady::time_point next_rt_step(const vessel& v) const
    {
        return v.rt_start
            + std::chrono::duration_cast<steady::duration>(
                fsec(v.period_s * static_cast<double>(v.k + 1)));
    }

    void on_timers(steady::time_point now)
    {
        for (auto& vp : vessels) {
            vessel& v = *vp;
            if (v.start_pending && now >= v.start_deadline && v.ph != phase::idle) {
                end_run(v, true, harbour_msg_EVENT_ABORTED,
                    fmt::format("superseded by run {}", v.pending_rc.run_id));
            }
            switch (v.ph) {
            case phase::idle:
                break;
            case phase::discovering:
                // Matching normally wakes the loop through the status conditions; re-checking
                // here as well costs nothing and never leaves a START waiting on a missed wake.
                try_begin(v);
                if (v.ph == phase::discovering && !v.discovery_warned
                    && now - v.discovery_since > std::chrono::seconds(1)) {
                    v.discovery_warned = true;
                    spdlog::warn("{} run {}: still waiting for '{}' (a ShipState reader and a "
                                 "ShipCommand writer in one process{}; {} of {} ShipState "
                                 "readers matched)",
                        v.id, v.run_id, v.commander, v.waves ? ", and a wave provider" : "",
                        w_state.matched_reader_participants().size(), opt.min_state_readers);
                }
                if (v.ph == phase::discovering && now >= v.deadline) {
                    end_run(v, true, harbour_msg_EVENT_ABORTED,
                        fmt::format("no {}'{}' with a ShipCommand writer and a ShipState "
                                    "reader discovered within {}",
                            v.waves ? "wave provider or " : "", v.commander,
                            fmt_s(std::max(v.rc.step_timeout_s, min_discovery_timeout_s))));
                }
                break;
            case phase::waiting:
                if (now >= v.deadline) {
                    if (v.end_pending) {
                        // The commander ended the run but never sent its last command.
                        end_run(v, false, harbour_msg_EVENT_DOCKED, "");
                        break;
                    }
                    std::string reason;
                    if (!v.have_cmd) {
                        reason = fmt::format("no {}ShipCommand from '{}' for step {} within {}",
                            v.rejected_this_step > 0 ? "valid " : "", v.commander, v.k,
                            fmt_s(v.rc.step_timeout_s));
                        if (v.rejected_this_step > 0) {
                            reason
                                += fmt::format(" ({} non-finite rejected)", v.rejected_this_step);
                        }
                    }
                    if (v.waves && !v.have_wave) {
                        reason += (reason.empty() ? "" : "; ")
                            + fmt::format(
                                "no WaveForce from the wave provider for step {} within {}", v.k,
                                fmt_s(v.rc.step_timeout_s));
                    }
                    end_run(v, true, harbour_msg_EVENT_ABORTED, reason);
                }
                break;
            case phase::realtime:
                for (int i = 0;
                     i < max_catch_up_steps && v.ph == phase::realtime && now >= next_rt_step(v);
                     ++i) {
                    step_realtime(v, now);
                }
                break;
            }
        }
    }

    std::chrono::nanoseconds next_timeout(steady::time_point now) const
    {
        steady::time_point next = steady::time_point::max();
        for (const auto& vp : vessels) {
            const vessel& v = *vp;
            if (v.start_pending) {
                next = std::min(next, v.start_deadline);
            }
            switch (v.ph) {
            case phase::idle:
                break;
            case phase::discovering:
                next = std::min({next, v.deadline, now + discovery_recheck});
                break;
            case phase::waiting:
                next = std::min(next, v.deadline);
                break;
            case phase::realtime:
                next = std::min(next, next_rt_step(v));
                break;
            }
        }
        if (next == steady::time_point::max()) {
            return dds::forever;
        }
        return std::max(std::chrono::nanoseconds(0),
            std::chrono::duration_cast<std::chrono::nanoseconds>(next - now));
    }

    // Takes the answers that arrived (commands, wave forces) and advances every vessel whose
    // step is complete. Called with `mutex` held, from the loop or from a receive callback.
    void take_answers(bool command, bool wave)
    {
        const auto now = steady::now();
        if (wave) {
            r_wave.take_each(
                [&](const harbour_msg_WaveForce& w, const dds_sample_info_t&) { on_wave(w); });
        }
        if (command) {
            r_command.take_each_with_invalid(
                [&](const harbour_msg_ShipCommand& c, const dds_sample_info_t& info) {
                    if (info.valid_data) {
                        on_command(c, now);
                    }
                    if (info.instance_state != DDS_IST_ALIVE) {
                        on_command_writer_gone(dds::get_string(c.vessel_id));
                    }
                });
        }
        for (auto& v : vessels) {
            try_advance(*v, now);
        }
    }

    // Receive-thread path (dispatch::listener): the same work as the loop, under the mutex; a
    // failure stops the loop, which rethrows it.
    void on_answers_callback(bool command, bool wave)
    {
        std::lock_guard lock(mutex);
        try {
            take_answers(command, wave);
        } catch (const std::exception& e) {
            if (fatal.empty()) {
                fatal = e.what();
            }
            guard.trigger();
        }
    }

    void run()
    {
        spdlog::info("plant '{}' on domain {}, serving {}, {} dispatch", opt.name, opt.domain,
            opt.vessel.empty() ? std::string("every vessel") : "'" + opt.vessel + "'",
            opt.dispatch == dispatch::listener ? "listener" : "waitset");
        std::unique_lock lock(mutex);
        while (!stop_requested.load(std::memory_order_relaxed)
            && !dds::shutdown_signals::requested()) {
            const auto timeout = next_timeout(steady::now());
            lock.unlock();
            const auto woke = ws.wait(timeout);
            lock.lock();
            if (!fatal.empty()) {
                throw std::runtime_error(fatal);
            }
            bool control = false, command = false, wave = false, event = false, matched = false,
                 guarded = false;
            for (dds_attach_t t : woke) {
                control |= t == tok_control;
                command |= t == tok_command;
                wave |= t == tok_wave;
                event |= t == tok_event;
                guarded |= t == tok_guard;
                if (t == tok_command_status) {
                    // Reading a status resets its trigger (else the waitset stays triggered).
                    const auto live = r_command.liveliness_changed();
                    (void)r_command.subscription_matched();
                    if (live.not_alive_count_change > 0) {
                        counters.liveliness_lost += live.not_alive_count_change;
                        spdlog::info("{} ShipCommand writer(s) lost liveliness ({} alive)",
                            live.not_alive_count_change, live.alive_count);
                    }
                    matched = true;
                } else if (t == tok_state_status) {
                    (void)w_state.publication_matched();
                    matched = true;
                } else if (t == tok_wave_status) {
                    (void)r_wave.subscription_matched();
                    matched = true;
                }
            }
            if (guarded && guard.take() && (stop_requested || dds::shutdown_signals::requested())) {
                break;
            }
            // Fixed order: the ends of runs first (a commander's DOCKED and the next START often
            // arrive together), then controls, then the answers.
            if (event) {
                r_event.take_each(
                    [&](const harbour_msg_RunEvent& e, const dds_sample_info_t&) { on_event(e); });
            }
            if (control) {
                r_control.take_each([&](const harbour_msg_RunControl& rc,
                                        const dds_sample_info_t&) { on_control(rc); });
            }
            if (matched) {
                note_contacts();
                for (auto& v : vessels) {
                    if (v->ph == phase::discovering) {
                        try_begin(*v);
                    }
                }
            }
            if (command || wave) {
                take_answers(command, wave);
            }
            on_timers(steady::now());
            if (!out.empty()) {
                out.drain(lock);
            }
        }
        spdlog::info("{}", summary());
    }

    std::string summary() const
    {
        const auto& c = counters;
        return fmt::format(
            "plant summary: runs {} started ({} ended by commander, {} timeout, {} aborted, {} "
            "fault, {} stopped, {} invalid); steps {}; states out {}; commands in {} (ignored {}, "
            "non-finite {}); waves in {} (ignored {}, non-finite {}); clamped rudder {} rpm {}; "
            "stale steps {}; liveliness lost {}; lockstep wait {:.3f} s total, {:.4f} s max; "
            "deferred writes {}",
            c.runs_started, c.runs_ended_by_commander, c.runs_timeout, c.runs_aborted, c.runs_fault,
            c.runs_stopped, c.controls_rejected, c.steps, c.states_out, c.commands_in,
            c.commands_ignored, c.commands_nonfinite, c.waves_in, c.waves_ignored,
            c.waves_nonfinite, c.rudder_clamped, c.rpm_clamped, c.stale_commands, c.liveliness_lost,
            c.wait_s, c.max_wait_s, out.deferred());
    }
};

plant_node::plant_node(plant_options options)
    : impl_(std::make_unique<impl>(std::move(options)))
{
}

plant_node::~plant_node() = default;

void plant_node::run()
{
    impl_->run();
}

void plant_node::stop()
{
    impl_->stop_requested = true;
    impl_->guard.trigger();
}

const dds::guard_condition& plant_node::wake_guard() const
{
    return impl_->guard;
}

const plant_counters& plant_node::counters() const
{
    return impl_->counters;
}

std::string plant_node::summary() const
{
    return impl_->summary();
}

} // namespace harbour::plant
