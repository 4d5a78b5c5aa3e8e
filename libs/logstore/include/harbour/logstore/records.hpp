#pragma once
// The rows of a harbour log database (docs/logging.md). Plain values in SI units and radians,
// exactly as they travel on the wire; degrees appear only in the CLI's output.

#include <compare>
#include <cstdint>
#include <optional>
#include <string>

namespace harbour::logstore {

// Terminal outcomes of a run, as stored in runs.outcome and events.kind.
inline constexpr const char* outcome_docked = "DOCKED";
inline constexpr const char* outcome_timeout = "TIMEOUT";
inline constexpr const char* outcome_aborted = "ABORTED";
inline constexpr const char* outcome_fault = "FAULT";
inline constexpr const char* outcome_stopped = "STOPPED";
inline constexpr const char* event_started = "STARTED";

// True for DOCKED, TIMEOUT, ABORTED, FAULT and STOPPED (every kind but STARTED).
bool is_terminal(const std::string& kind);

// Where a run's states came from (runs.source): the ShipState source of its states, or "mixed"
// when they disagree.
inline constexpr const char* source_simulation = "simulation";
inline constexpr const char* source_gnss = "gnss";
inline constexpr const char* source_replay = "replay";
inline constexpr const char* source_mixed = "mixed";

// runs.mode of a live run (below); the others are "lockstep" and "realtime" from RunControl.
inline constexpr const char* mode_live = "live";

// Live runs: ShipStates with run_id 0 (a feed outside any run) are logged as one run per logger
// session and vessel, whose id is at least live_run_id_base. Wire run ids are 32-bit unsigned, so
// no run a RunControl names can ever have such an id.
inline constexpr std::int64_t live_run_id_base = std::int64_t{1} << 32;
inline bool is_live_run_id(std::int64_t run_id)
{
    return run_id >= live_run_id_base;
}

// The true state of a vessel whose ShipStates come from a navigation feed is logged as vessel
// "<vessel>.truth", with the feed's run id (docs/logging.md, "Truth beside the feed").
inline constexpr const char* truth_suffix = ".truth";
std::string truth_vessel(const std::string& vessel_id);
// True for "<vessel>.truth"; `main` (when given) receives "<vessel>".
bool is_truth_vessel(const std::string& vessel_id, std::string* main = nullptr);

// What identifies a run in a log: several vessels may use the same run ids.
struct run_key {
    std::string vessel_id;
    std::int64_t run_id = 0;
    auto operator<=>(const run_key&) const = default;
};

// "boat1/7": how the CLI names a run when the vessel matters.
std::string to_string(const run_key& key);

// One row of `runs`: what the run was asked to do (from RunControl and DockingGoal) and how it
// ended (from its first terminal RunEvent). The outcome fields are empty while it runs.
struct run_info {
    std::int64_t run_id = 0;
    std::string vessel_id;
    std::string condition; // "calm" | "waves"
    double x0 = 0, y0 = 0; // initial earth position, north/east (m)
    double psi0 = 0; // initial heading (rad)
    double u0 = 0, v0 = 0; // initial body velocity, surge/sway (m/s)
    double r0 = 0; // initial yaw rate (rad/s)
    std::optional<double> goal_x, goal_y; // berth, north/east (m); empty until a DockingGoal
    std::optional<double> goal_psi; // berth heading (rad)
    std::optional<double> tolerance; // fraction of each goal component (0.05 = 5 %)
    std::string commander; // name of the commander expected to answer
    std::string mode; // "lockstep" | "realtime"
    std::int64_t seed = 0; // seed of the run's random draws (bit pattern of u64)
    double dt = 0.1; // co-simulation step (s)
    std::int64_t substeps = 10; // RK4 substeps per step
    double warp = 1.0; // real time: sim seconds per wall second
    double time_limit_s = 0; // TIMEOUT at this sim time (s)
    std::string wave_json; // wave parameters as JSON ("" in calm water)

    std::optional<std::string> outcome; // DOCKED | TIMEOUT | ABORTED | FAULT | STOPPED
    std::optional<double> time_s; // sim time of the terminal event (s)
    std::optional<std::int64_t> steps; // last state step logged (states 0..steps)
    std::optional<std::string> reason; // of the terminal event
    std::optional<std::string> origin; // process that raised the terminal event
    std::int64_t gaps = 0; // missing steps found in states/commands/wave_forces
    // Whether every sample the run must have is logged (writer::finish_run); empty while not
    // decided (a run going on, a logger that never decided, a version-1 log).
    std::optional<bool> complete;
    std::optional<std::string> complete_detail; // what is missing when complete is false
    // Where its states came from: "simulation" | "gnss" | "replay" | "mixed"; empty while it has
    // no state, or for a run logged before schema version 3.
    std::optional<std::string> source;

    run_key key() const { return {vessel_id, run_id}; }
};

// ShipState k of a run (earth pose, body velocity).
struct state_row {
    std::int64_t run_id = 0;
    std::int64_t step = 0;
    double t = 0; // sim time t_k (s)
    double x = 0, y = 0; // north, east (m)
    double psi = 0; // heading (rad)
    double u = 0, v = 0; // surge, sway (m/s)
    double r = 0; // yaw rate (rad/s)
};

// What a ShipState carries beyond its pose and velocity (schema version 3): where it came from
// and what a navigation feed says about it. lat/lon/fix_quality and the datum are empty unless
// `valid` has the geo bit.
struct state_nav {
    std::string source; // "simulation" | "gnss" | "replay" (runs.source; not stored per state)
    std::int64_t valid = 0; // STATE_VALID_* bits: 1 pose, 2 velocity, 4 geo
    std::optional<double> lat_deg, lon_deg; // WGS-84 (deg)
    std::optional<std::int64_t> fix_quality; // NMEA GGA fix quality (-)
    std::int64_t measured_ns = 0; // UTC measurement time (ns since the Unix epoch); 0 none
    double h_accuracy_m = 0; // 1-sigma horizontal position accuracy (m); 0 exact, < 0 unknown
    std::optional<double> datum_lat_deg, datum_lon_deg; // WGS-84 origin of x, y (deg)
};

// The geo bit of state_nav::valid (the IDL's STATE_VALID_GEO).
inline constexpr std::int64_t state_valid_geo = 4;

// ShipCommand answering state k.
struct command_row {
    std::int64_t run_id = 0;
    std::int64_t step = 0;
    double t = 0; // sim time of the state answered (s)
    double rudder = 0; // thrust-vector angle δ (rad), positive turns the bow to port
    double rpm = 0; // per motor (rev/min)
    std::string source; // "PILOT" | "ANN" | "MANUAL"
};

// WaveForce for step k (body frame).
struct wave_row {
    std::int64_t run_id = 0;
    std::int64_t step = 0;
    double t = 0; // (s)
    double x_n = 0, y_n = 0; // mean surge, sway force (N)
    double n_nm = 0; // mean yaw moment (N·m)
    double eta_surge_m = 0, eta_sway_m = 0; // first-order displacement, body x0/y0 (m)
    double eta_yaw_rad = 0; // first-order yaw (rad)
};

// A RunEvent with the state it happened at.
struct event_row {
    std::int64_t run_id = 0;
    std::string kind; // STARTED | DOCKED | TIMEOUT | ABORTED | FAULT | STOPPED
    std::int64_t step = 0;
    double t = 0; // (s)
    double x = 0, y = 0, psi = 0, u = 0, v = 0, r = 0; // as in state_row
    std::string origin; // "plant", "pilot", ...
    std::string reason;
};

// A hole in one stream of a run: steps first..first+count−1 never arrived.
struct gap_report {
    std::int64_t run_id = 0;
    std::string stream; // "states" | "commands" | "wave_forces"
    std::int64_t first_missing = 0;
    std::int64_t count = 0;
    std::string vessel_id; // the run's vessel
};

// One exported step: state k with the command and wave force that answered it. `command` and
// `wave` are empty when no such sample was logged (the last state of a run has no command).
struct step_row {
    state_row state;
    std::optional<state_nav> nav; // empty for a state logged before schema version 3
    std::optional<command_row> command;
    std::optional<wave_row> wave;
};

// One training sample (states ⋈ commands on vessel_id, run_id, step).
struct dataset_row {
    std::string vessel_id;
    std::int64_t run_id = 0;
    std::int64_t step = 0;
    double t = 0;
    double x = 0, y = 0, psi = 0, u = 0, v = 0, r = 0; // state k, as in state_row
    double rudder = 0, rpm = 0; // command k (rad, rev/min)
};

} // namespace harbour::logstore
