#pragma once
// The side of the run protocol that drives runs: the CLI's campaigns and predictions, the tests
// and the benchmarks all use it. Given a plan of runs and K vessels it keeps every vessel busy:
// DockingGoal + RunControl START for the next planned run as soon as a vessel's run has ended
// (its terminal RunEvent), and a run is over once the logger has confirmed it (RunEvent LOGGED)
// when a logger takes part. Nothing is waited for with a sleep: every wait ends with an event, a
// process's exit (on_process_exit) or a deadline (next_deadline), and names what it waited for.
//
// Run ids are those of the plan, whatever vessel a run lands on, so a run's log does not depend
// on K. No DDS, no threads, no clock of its own.

#include "harbour/protocol/types.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace harbour::protocol {

// One planned run. `control.vessel` is filled in when the run is given a vessel.
struct planned_run {
    run_control control; // action START; run_id set
    guidance::docking_goal goal{};
    double run_timeout_s = 120.0; // wall time from START to the terminal event
};

struct run_result {
    std::uint32_t run_id = 0;
    std::string vessel;
    std::string outcome = "-"; // DOCKED, TIMEOUT, ABORTED, FAULT, STOPPED; "-" never ran
    std::string origin; // who ended it ("plant", "pilot", "controller", "campaign")
    std::string reason;
    std::int64_t step = -1; // of the terminal event
    double t_s = 0.0 / 0.0; // sim time of the terminal event (s); NaN: none
    dynamics::state final_state{};
    guidance::docking_error err{};
    bool ended_by_event = false;
    // The logger's verdict (RunEvent LOGGED): empty when none came (no logger, or it gave none).
    std::optional<bool> logged_complete;
    std::string logged_detail;
    double wall_s = 0.0; // START to terminal event (s)
};

struct client_settings {
    std::string origin = "campaign"; // origin of the results the client decides itself
    std::vector<std::string> vessels = {"boat1"}; // the K vessels runs are spread over
    // A logger takes part: a run is over only once it says so (LOGGED), or it has left, or
    // logged_patience_s passed after the terminal event.
    bool expect_logged = true;
    double logged_patience_s = 30.0;
    // After a process other than the plant has exited, the runs going on get this long (wall,
    // s) beyond their step timeout to end with the plant's own verdict (a silent commander is
    // the plant's to name) before the client gives up on them.
    double exit_grace_s = 3.0;
};

class run_client {
public:
    run_client(client_settings settings, std::vector<planned_run> plan);

    // Starts the first run on every vessel.
    void start(wall_time now, actions& out);
    void on_event(const run_event& e, wall_time now, actions& out);
    // A process of the session exited (how: "exit 1", "killed by SIGKILL"). No new run starts
    // after it; the plant's exit ends every run at once.
    void on_process_exit(const std::string& name, const std::string& how, bool is_plant,
        bool is_logger, wall_time now, actions& out);
    // Stop now (a signal): the runs going on are STOPped and given up with `reason`.
    void stop(const std::string& reason, wall_time now, actions& out);
    void on_tick(wall_time now, actions& out);
    std::optional<wall_time> next_deadline() const;

    // Every run finished or given up.
    bool done() const;
    // Why the client stopped before the plan's end (empty if it did not).
    const std::string& stop_reason() const { return stop_reason_; }
    // Results by plan index ("-" for runs not run yet).
    const std::vector<run_result>& results() const { return results_; }
    // Plan indices that finished since the last call, in plan order, each only once its
    // predecessors have (so progress lines come out in plan order whatever K is).
    std::vector<std::size_t> take_finished();

private:
    struct slot {
        std::string vessel;
        std::optional<std::size_t> running; // plan index of its run in progress
        wall_time started{};
    };
    enum class stage { planned, running, awaiting_log, finished };

    void launch(slot& s, wall_time now, actions& out);
    void finish(std::size_t index);
    void give_up(std::size_t index, const std::string& reason, wall_time now, actions& out);
    slot* slot_of(const std::string& vessel);
    std::optional<std::size_t> index_of(const std::string& vessel, std::uint32_t run_id) const;

    client_settings settings_;
    std::vector<planned_run> plan_;
    std::vector<run_result> results_;
    std::vector<stage> stage_;
    std::vector<wall_time> log_deadline_;
    std::vector<slot> slots_;
    std::size_t next_ = 0; // next plan index to launch
    std::size_t reported_ = 0; // take_finished() has returned indices below this
    bool accepting_ = true; // new runs may start
    std::optional<wall_time> exit_deadline_; // a process exited: runs must end by then
    std::string exit_reason_;
    bool logger_gone_ = false;
    std::string stop_reason_;
};

} // namespace harbour::protocol
