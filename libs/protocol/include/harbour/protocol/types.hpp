#pragma once
// The run protocol's own types (docs/architecture.md, docs/protocol.md): what the topics of
// idl/harbour.idl carry, as plain C++ values. Services convert the generated C structs to these
// at their DDS edge and back; nothing in libs/protocol knows DDS.
//
// Units are those of the wire: SI and radians; frames as dynamics::state (earth x north, y east,
// ψ from north towards east; body x0 forward, y0 starboard, origin at midship).
//
// Time. Two clocks never mix: sim time (common::sim_time, seconds in the samples' `t_s`) is the
// run's own, and wall time (wall_time, a steady clock) is what timeouts and real-time steps are
// measured on. Every protocol object is handed `now` by its caller — the injected clock — so a
// unit test drives hours of protocol in microseconds.

#include "harbour/dynamics/ship.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/waves/wave_model.hpp"

#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace harbour::protocol {

using wall_clock = std::chrono::steady_clock;
using wall_time = wall_clock::time_point;
using wall_duration = wall_clock::duration;

// Seconds as a wall_duration (rounded to the clock's tick).
inline wall_duration seconds(double s)
{
    return std::chrono::duration_cast<wall_duration>(std::chrono::duration<double>(s));
}
inline double to_seconds(wall_duration d)
{
    return std::chrono::duration<double>(d).count();
}

enum class run_action { start, stop, reset };
enum class sea_condition { calm, waves };
enum class step_mode { lockstep, realtime };
enum class event_kind { started, docked, timeout, aborted, fault, stopped, logged };
enum class state_source { simulation, gnss, replay };
enum class command_source { pilot, ann, manual };

// What a process does in the system; announced with its presence.
enum class role { plant, commander, wave, logger, client, monitor, nav, trainer };

std::string_view name_of(event_kind k); // "DOCKED", ...
std::string_view name_of(role r); // "commander", ...
// "plant", "commander", "wave", "logger", "client", "monitor", "nav", "trainer"; false if unknown.
bool role_from_name(std::string_view name, role& out);

// True for DOCKED, TIMEOUT, ABORTED, FAULT, STOPPED (a run's end); STARTED and LOGGED are not.
inline bool is_terminal(event_kind k)
{
    return k != event_kind::started && k != event_kind::logged;
}

// Bits of state_sample::valid (the IDL's STATE_VALID_*).
inline constexpr std::uint32_t valid_pose = 1; // x, y, psi
inline constexpr std::uint32_t valid_velocity = 2; // u, v, r
inline constexpr std::uint32_t valid_geo = 4; // lat_deg, lon_deg, fix_quality

// RunControl: START a run of a vessel (with everything the run is), or STOP / RESET it.
struct run_control {
    std::string vessel;
    std::uint32_t run_id = 0; // unique per vessel; chosen by whoever drives the runs
    run_action action = run_action::start;
    dynamics::state initial{};
    sea_condition condition = sea_condition::calm;
    waves::wave_params waves{}; // used in waves (its seed is the run's seed)
    std::uint64_t seed = 1; // of every random draw in the run
    double dt_s = 0.1; // co-simulation step (s)
    int substeps = 10; // RK4 substeps per step
    step_mode mode = step_mode::lockstep;
    double warp = 1.0; // real time: sim seconds per wall second
    double time_limit_s = 600.0; // sim time at which the run ends TIMEOUT (s)
    double step_timeout_s = 2.0; // wall time an answer may take before the run is ABORTED (s)
    std::string commander; // name of the commander expected to answer; empty: any
};

// DockingGoal: the berth of a run (run_id 0: of any run of the vessel).
struct goal_sample {
    std::string vessel;
    std::uint32_t run_id = 0;
    guidance::docking_goal goal{};
};

// ShipState k of a run.
struct state_sample {
    std::string vessel;
    std::uint32_t run_id = 0;
    std::int64_t step = 0;
    double t_s = 0.0; // sim time t_k (s)
    dynamics::state s{};
    state_source source = state_source::simulation;
    std::uint32_t valid = valid_pose | valid_velocity;
    double lat_deg = 0.0, lon_deg = 0.0; // WGS-84, when valid_geo
    std::uint8_t fix_quality = 0; // NMEA GGA fix quality, when valid_geo
    // When it was measured, UTC wall clock (ns since the Unix epoch); 0: no wall time (a
    // lockstep step, which cannot go stale: the plant waits for its answer).
    std::int64_t measured_ns = 0;
    double h_accuracy_m = 0.0; // 1-σ horizontal position accuracy (m); 0 exact, < 0 unknown
    double datum_lat_deg = 0.0, datum_lon_deg = 0.0; // WGS-84 origin of x, y, when valid_geo
};

// ShipCommand answering state k.
struct command_sample {
    std::string vessel;
    std::uint32_t run_id = 0;
    std::int64_t step = 0; // of the state answered
    double t_s = 0.0; // sim time of that state (s)
    dynamics::command c{};
    command_source source = command_source::pilot;
};

// WaveForce answering state k: the mean force held over [t_k, t_k+1] and the first-order
// displacement superposed on the published pose from state k+1 on.
struct wave_sample {
    std::string vessel;
    std::uint32_t run_id = 0;
    std::int64_t step = 0;
    double t_s = 0.0; // (s)
    dynamics::body_force mean{}; // body frame (N, N·m)
    double eta_surge_m = 0.0, eta_sway_m = 0.0; // body x0, y0 (m)
    double eta_yaw_rad = 0.0; // (rad)
};

// RunEvent: something that happened to a run, with the state it happened at.
struct run_event {
    std::string vessel;
    std::uint32_t run_id = 0;
    event_kind kind = event_kind::started;
    std::int64_t step = 0;
    double t_s = 0.0; // (s)
    dynamics::state s{};
    std::string origin; // the process that raised it
    std::string reason; // human-readable; for LOGGED "complete" or what is missing
};

// A line a protocol object wants logged (the adapter decides where it goes).
enum class log_level { debug, info, warn, error };
struct log_line {
    log_level level = log_level::info;
    std::string text;
};

// What a protocol object asks its adapter to do, in order: publish a sample, or log a line.
using action = std::variant<state_sample, command_sample, wave_sample, run_event, run_control,
    goal_sample, log_line>;

// The actions of one call, appended in order. Reused between calls (clear() keeps capacity), so
// the hot path does not allocate once warm.
class actions {
public:
    template <class T> void push(T&& a) { list_.emplace_back(std::forward<T>(a)); }
    void log(log_level level, std::string text)
    {
        list_.emplace_back(log_line{level, std::move(text)});
    }
    const std::vector<action>& list() const { return list_; }
    bool empty() const { return list_.empty(); }
    std::size_t size() const { return list_.size(); }
    void clear() { list_.clear(); }

    // The actions of type T, in order (tests).
    template <class T> std::vector<T> all() const
    {
        std::vector<T> out;
        for (const auto& a : list_) {
            if (const T* p = std::get_if<T>(&a)) {
                out.push_back(*p);
            }
        }
        return out;
    }

private:
    std::vector<action> list_;
};

// Whether every number of a state is finite.
bool finite(const dynamics::state& s);

} // namespace harbour::protocol
