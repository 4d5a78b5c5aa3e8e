#pragma once
// The plant side of one vessel's runs (docs/protocol.md): RunControl in; ShipState and RunEvent
// out; ShipCommand (and WaveForce in waves) as the answers a lockstep step waits for, or the
// latest inputs in real time. Owns the vessel's dynamics model; no DDS, no threads, no clock of
// its own: every call gets `now` and appends what is to be published or logged to `out`.
//
// Lockstep, in short: START → wait until the run's participants are there (peer_table) →
// STARTED + ShipState(0) → for every k: wait for ShipCommand(k) [+ WaveForce(k)], re-sending
// ShipState(k) while no answer comes → integrate → ShipState(k+1) … until a commander's DOCKED or
// FAULT (the run ends after the state that follows its last command), the time limit (TIMEOUT),
// a silent answerer (ABORTED naming it), a lost recorder (ABORTED naming it), STOP or RESET
// (STOPPED). While a recorder (a logger the run waits for) is not alive, the step timeout is
// held: its samples pile up in the writers' histories and reach it when it runs again; if it is
// gone instead, what it missed is lost and the run ends ABORTED.

#include "harbour/dynamics/model.hpp"
#include "harbour/protocol/freshness.hpp"
#include "harbour/protocol/peers.hpp"
#include "harbour/protocol/types.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>

namespace harbour::protocol {

struct plant_settings {
    std::string name = "plant"; // origin of the plant's RunEvents
    std::vector<role> wait_for; // roles every lockstep run waits for (e.g. the logger)
    std::uint32_t min_state_readers = 1; // announced ShipState readers before ShipState(0)
    double min_discovery_timeout_s = 5.0; // before ShipState(0): max(this, step timeout) (s)
    // A START that arrives during an active run waits this long (wall, s) for the run's terminal
    // event before it supersedes the run: the launcher sends the next START as soon as it sees
    // a commander's DOCKED, and the plant may see the START first (two writers, no common order).
    double supersede_grace_s = 0.1;
    // An unanswered ShipState(k) is sent again after this (wall, s), then after twice as long, up
    // to resend_max_s: a reader that matched a moment too late gets it after all.
    double resend_after_s = 0.25;
    double resend_max_s = 1.0;
    // Real time: at most this many overdue steps are integrated in one go.
    int max_catch_up_steps = 50;
    // Real time: the UTC wall clock (ns since the Unix epoch) a step's state is stamped with as
    // its measurement time; unset: not stamped (measured_ns 0, never judged stale).
    std::function<std::int64_t()> utc_now_ns;
    // The plant's states do not reach the commander directly (a simulated receiver and the
    // navigation feed stand between them, on the wall clock): lockstep runs are refused (FAULT).
    bool realtime_only = false;
};

// What a user of the plant cares about; shared by every vessel of a plant.
struct plant_counters {
    std::uint64_t runs_started = 0;
    std::uint64_t runs_timeout = 0;
    std::uint64_t runs_aborted = 0;
    std::uint64_t runs_fault = 0;
    std::uint64_t runs_stopped = 0;
    std::uint64_t runs_ended_by_commander = 0; // DOCKED or FAULT from the commander
    std::uint64_t controls_rejected = 0; // invalid RunControl (a FAULT event is sent)
    std::uint64_t states_out = 0;
    std::uint64_t states_resent = 0; // unanswered states sent again
    std::uint64_t steps = 0; // integrated steps
    std::uint64_t commands_in = 0;
    std::uint64_t commands_ignored = 0; // other run, other step, idle vessel, duplicate
    std::uint64_t commands_nonfinite = 0; // rejected, never integrated
    std::uint64_t waves_in = 0;
    std::uint64_t waves_ignored = 0;
    std::uint64_t waves_nonfinite = 0;
    std::uint64_t rudder_clamped = 0;
    std::uint64_t rpm_clamped = 0;
    std::uint64_t stale_commands = 0; // real time: steps taken with rpm 0 (stale or lost)
    std::uint64_t holds = 0; // times a lockstep run was held for a recorder not alive
    double wait_s = 0.0; // lockstep: wall time waiting for answers (s)
    double max_wait_s = 0.0; // lockstep: longest single wait (s)
    double held_s = 0.0; // lockstep: wall time held for recorders (s)
};

class plant_vessel {
public:
    enum class phase {
        idle,
        discovering, // lockstep: START accepted, waiting until the participants are there
        waiting, // lockstep: ShipState(k) out, waiting for its answers
        realtime, // real time: stepping on the wall clock
    };

    // Throws common::input_error for an unphysical ship. `peers` and `counters` must outlive it.
    plant_vessel(std::string vessel, dynamics::ship_params ship, const plant_settings& settings,
        const peer_table& peers, plant_counters& counters);

    const std::string& vessel() const { return vessel_; }
    phase current_phase() const { return ph_; }
    std::uint32_t run_id() const { return run_id_; }
    std::int64_t step() const { return k_; }
    // The low-frequency (maneuvering) state at the current step.
    const dynamics::state& state() const { return s_; }

    void on_control(const run_control& rc, wall_time now, actions& out);
    void on_command(const command_sample& c, wall_time now, actions& out);
    void on_wave(const wave_sample& w, wall_time now, actions& out);
    // A RunEvent from anyone (the plant's own are recognised by origin and ignored).
    void on_event(const run_event& e, wall_time now, actions& out);
    // Real time: the vessel's ShipCommand writer is no longer alive (liveliness lost).
    void on_commander_lost(wall_time now, actions& out);
    // The peer table changed (presence, liveliness, matches).
    void on_peers(wall_time now, actions& out);
    // Timers: discovery and step timeouts, re-sends, real-time steps, a held START.
    void on_tick(wall_time now, actions& out);
    // When on_tick next has something to do (nullopt: nothing until an input arrives).
    std::optional<wall_time> next_deadline() const;
    // The ShipState writer could not take a sample (a reader is not acknowledging) or can again.
    void on_output_blocked(bool blocked) { output_blocked_ = blocked; }

private:
    double t_of(std::int64_t k) const;
    dynamics::state published_pose() const;
    state_sample make_state() const;
    void publish_state(actions& out);
    void publish_event(std::uint32_t run_id, event_kind kind, std::string reason, actions& out);
    void end_run(bool publish, event_kind kind, std::string reason, wall_time now, actions& out);
    void start_run(const run_control& rc, wall_time now, actions& out);
    void try_begin(wall_time now, actions& out);
    void publish_state_and_wait(wall_time now, actions& out);
    bool integrate(const dynamics::command& c, wall_time now, actions& out);
    bool after_state(wall_time now, actions& out);
    void try_advance(wall_time now, actions& out);
    void step_realtime(wall_time now, actions& out);
    wall_time next_rt_step() const;
    void watch_participants(wall_time now, actions& out);
    std::string silent_reason() const;

    std::string vessel_;
    dynamics::plant_model model_;
    const plant_settings& settings_;
    const peer_table& peers_;
    plant_counters& counters_;

    phase ph_ = phase::idle;
    run_control rc_{};
    std::uint32_t run_id_ = 0;
    std::int64_t k_ = 0;
    dynamics::state s_{}; // maneuvering state at step k
    double dt_s_ = 0.1;
    common::sim_duration dt_{};
    bool waves_ = false;
    std::string commander_; // for messages

    // Answers for step k (lockstep) or the latest ones (real time).
    bool have_cmd_ = false;
    dynamics::command cmd_{};
    bool have_wave_ = false;
    dynamics::body_force wave_{};
    double eta_[3] = {0, 0, 0}; // superposed on the published pose: surge m, sway m, yaw rad
    double pending_eta_[3] = {0, 0, 0}; // from WaveForce(k): superposed from ShipState(k+1) on
    std::uint64_t rejected_this_step_ = 0;
    wall_time deadline_{};
    wall_time waiting_since_{};
    wall_time resend_at_{};
    double resend_interval_s_ = 0.05;

    // The participants the run relies on (chosen when it began) and whether it is held.
    readiness participants_{};
    bool held_ = false;
    wall_time held_since_{};
    std::string held_for_;
    bool output_blocked_ = false;

    // A terminal RunEvent from the commander: end after the state that follows command(end_step).
    bool end_pending_ = false;
    std::int64_t end_step_ = -1;

    // Real time.
    wall_time rt_start_{};
    double period_s_ = 0.1; // wall seconds per step = dt / warp
    freshness_guard command_fresh_{seconds(2.0)};
    double held_rudder_rad_ = 0.0;

    std::set<std::uint32_t> finished_; // run ids that ended (START replays are ignored)

    wall_time discovery_since_{};
    bool discovery_warned_ = false;
    std::string last_missing_;

    // A START that arrived while a run was active, held for supersede_grace_s.
    bool start_pending_ = false;
    run_control pending_rc_{};
    wall_time start_deadline_{};
};

// The longest wall-clock wait a RunControl may ask for (s): its step timeout, and in real time
// the wall time of one step (dt / warp). A day is far beyond any run; the bound keeps every
// deadline the plant computes from it representable on the wall clock (ns).
inline constexpr double max_wall_wait_s = 86400.0;

// Why a RunControl cannot be run, or empty when it can (finite initial state, 0 < dt ≤ 10 s,
// 1 ≤ substeps ≤ 10000, 0 < time limit ≤ common::sim_duration::max_seconds, 0 < step timeout ≤
// max_wall_wait_s, in real time warp > 0 and dt / warp ≤ max_wall_wait_s).
std::string invalid_control(const run_control& rc);

} // namespace harbour::protocol
