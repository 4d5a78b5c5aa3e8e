#pragma once
// One co-simulation session of the CLI: the child processes (plant, a commander, the wave
// provider when waves are on, and the logger) on the loopback Cyclone config and a private domain,
// and the CLI's side of the run protocol (services/client: DockingGoal + RunControl out, RunEvent
// in). `harbour campaign` and `harbour predict` drive their runs through it, over one vessel or
// several in parallel. Nothing is waited for with a sleep: children are watched through their
// pidfds, peers through their Presence, runs through their events.

#include "harbour/dynamics/ship.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/protocol/run_client.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/waves/hull.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace harbour::cli {

struct session_options {
    int domain = -1; // DDS domain id; < 0: 110 + pid % 100
    std::string vessel = "boat1"; // the vessel id (the first of several with vessels > 1)
    int vessels = 1; // how many vessels run in parallel
    std::string db; // log database (absolute path)
    std::string log_level = "warn"; // children's log level
    std::string config; // ship file for plant and commander ("" = built-in)
    bool with_waves = false; // start harbour-wave as well
    bool quiet_children = false; // do not re-print the children's output
    // The commander process: "pilot" (harbour-pilot) or "controller" (harbour-controller with
    // `model`, a model file).
    std::string commander = "pilot";
    std::string model;
    // Also start harbour-pilot in shadow (named "pilot-shadow"): it answers every state on the
    // ShipCommandShadow topic, which the plant never obeys and the logger keeps beside the run
    // (shadow_commands), so that each state another commander visited carries the label the
    // demonstrator would have given it. Not with `attach`.
    bool shadow_pilot = false;
    // CPU placement of the children: "auto" pins them when this process may use exactly two
    // CPUs (launch::place_cosim), "off" leaves them to the scheduler.
    std::string pin = "auto";
    // Where the commander's ShipStates come from (docs/navigation.md): "plant" — the plant
    // publishes them; "nmea" — the plant feeds a simulated receiver (NMEA over TCP on loopback),
    // harbour-nav reads it, through gpsd when `gpsd`, and publishes the ShipState the commander
    // answers, while the plant's true state is logged as vessel "<vessel>.truth". Real-time runs
    // only.
    std::string feed = "plant";
    bool gpsd = false;
    std::string harbour_file; // the datum for "nmea" ("": the shipped example harbour)
    // Drive processes that already run on `domain` (a compose deployment, `harbour up`, a boat)
    // instead of starting any: the session waits until a plant, a commander (its name, not
    // `commander`, goes into RunControl), a logger and, with waves, a wave provider have
    // announced themselves, for at most `attach_timeout_s`, and stops nothing at the end. Its
    // participant uses $CYCLONEDDS_URI when set (the deployment's configuration), else the
    // loopback one. `db` must be the file that logger writes (the run ids follow its runs).
    // DDS-Security (harbour security init): every child joins as its role, the client as operator.
    std::string security_dir;
    bool attach = false;
    double attach_timeout_s = 60.0;
};

// The vessel ids of a session: `vessel` alone, or for K > 1 its name without trailing digits
// followed by 1..K ("boat1" → boat1, boat2, …).
std::vector<std::string> vessel_ids(const std::string& vessel, int count);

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

using run_result = protocol::run_result;

class cosim_session {
public:
    // Starts the children and waits until they have announced themselves. Throws
    // std::runtime_error if a child dies first or they are not all there within 15 s,
    // common::input_error for a missing binary or a bad option.
    explicit cosim_session(session_options options);
    // Attached: the name of the commander found on the domain (else the one started).
    ~cosim_session(); // stops whatever is still running
    cosim_session(const cosim_session&) = delete;
    cosim_session& operator=(const cosim_session&) = delete;

    const session_options& options() const;
    const std::string& commander_name() const;
    double discovery_seconds() const;
    // "plant pid 1 cpu 0, pilot pid 2 cpu 0, logger pid 3 cpu 1"
    std::string describe_children() const;

    // Runs the runs over the session's vessels, every one to its end and the logger's verdict;
    // `progress` is called for each in plan order as soon as it and those before it are done.
    // When the session cannot go on (a child died, a signal, a run that never ended), the
    // results say so and stop_reason() becomes non-empty; runs not started have outcome "-".
    std::vector<run_result> run_all(const std::vector<run_spec>& runs,
        const std::function<void(std::size_t, const run_result&)>& progress = {});
    run_result run(const run_spec& spec);
    const std::string& stop_reason() const;

    // Stops commander, wave provider and plant, then the logger (which commits what is left).
    // Returns true if the logger exited cleanly. Idempotent.
    bool stop();

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

// The first run id free in `db` (1 for a missing file). Throws logstore::bad_database for a
// damaged file, before anything is started.
std::uint32_t next_run_id(const std::string& db);

// The signal that interrupted a session (SIGINT/SIGTERM), 0 if none.
int interrupted_signal();

} // namespace harbour::cli
