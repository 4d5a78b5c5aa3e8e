#pragma once
// One co-simulation session of the CLI: the child processes (logger, plant, a commander, and the
// wave provider when waves are on) on the loopback Cyclone config and a private domain, and the
// CLI's side of the run protocol (DockingGoal + RunControl out, RunEvent in). `harbour campaign`,
// `harbour predict` and `harbour demo` all drive their runs through it, one run at a time.
// A dead child never hangs it: every wait has a wall-clock deadline and checks the children.

#include "harbour/dynamics/ship.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/waves/hull.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace harbour::cli {

struct session_options {
    int domain = -1; // DDS domain id; < 0: 110 + pid % 100
    std::string vessel = "boat1";
    std::string db; // log database (absolute path)
    std::string log_level = "warn"; // children's log level
    std::string config; // ship file for plant and commander ("" = built-in)
    bool with_waves = false; // start harbour-wave as well
    bool quiet_children = false; // do not re-print the children's output
    // The commander process: "pilot" (harbour-pilot) or "controller" (harbour-controller with
    // `model`, a model file).
    std::string commander = "pilot";
    std::string model;
    // CPU placement of the children: "auto" pins them when this process may use exactly two
    // CPUs (launch::place_cosim), "off" leaves them to the scheduler.
    std::string pin = "auto";
};

// One run: where it starts, where it is going, under which settings.
struct run_spec {
    std::uint32_t run_id = 0;
    scenario::condition condition = scenario::condition::calm;
    dynamics::state initial{};
    guidance::docking_goal goal{};
    waves::wave_params waves{}; // used in waves
    std::uint64_t seed = 1;
    double dt_s = 0.1;
    int substeps = 10;
    bool realtime = false;
    double warp = 1.0;
    double time_limit_s = 600.0;
    double step_timeout_s = 2.0;
    double run_timeout_s = 120.0; // wall time before the session gives up on the run
};

struct run_result {
    std::uint32_t run_id = 0;
    std::string outcome = "-"; // DOCKED, TIMEOUT, ABORTED, FAULT, STOPPED; "-" never ran
    std::string origin; // who ended it ("plant", "pilot", "controller", "campaign")
    std::string reason;
    std::int64_t step = -1; // step of the terminal event
    double t_s = 0.0 / 0.0; // sim time of the terminal event (s); NaN: none
    dynamics::state final_state{};
    guidance::docking_error err{};
    double wall_s = 0.0;
    bool ended_by_event = false;
};

class cosim_session {
public:
    // Starts the children and waits until they are all discovered. Throws std::runtime_error if
    // a child dies first or discovery takes over 15 s; common::input_error for a missing binary.
    explicit cosim_session(session_options options);
    ~cosim_session(); // stops whatever is still running
    cosim_session(const cosim_session&) = delete;
    cosim_session& operator=(const cosim_session&) = delete;

    const session_options& options() const;
    double discovery_seconds() const;
    // "logger pid 1, plant pid 2, pilot pid 3"
    std::string describe_children() const;

    // Runs one run to its end and waits until the logger has committed its last state. When the
    // session cannot go on (a child died, a signal, a run that never ended), the run's result
    // says so and stop_reason() becomes non-empty; later runs are refused with outcome "-".
    run_result run(const run_spec& spec);
    const std::string& stop_reason() const;

    // Stops commander, wave provider, plant, then the logger (which commits what is left).
    // Returns true if the logger exited cleanly. Idempotent.
    bool stop();

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

// The first run id free in `db` (1 for a missing file). Throws logstore::bad_database for a
// damaged file, before anything is started.
std::uint32_t next_run_id(const std::string& db);

// Whether an interrupt (SIGINT/SIGTERM) arrived while a session was running.
int interrupted_signal();

} // namespace harbour::cli
