#pragma once
// The log writer: what the logger service calls for every sample it receives. WAL journal,
// batched transactions (a commit every `batch_samples` samples or `batch_interval`, whichever
// comes first, at every terminal event and in the destructor), and gap detection.
//
// Loses nothing it was handed: a sample is in the database once the next commit returns, and
// every sample is committed within batch_interval of the next call to add_*() or poll() (and at
// flush() / destruction). A process killed with SIGKILL loses at most its open batch.
//
// Not thread-safe; one writer per database file (SQLite serialises a second one anyway).

#include "harbour/logstore/records.hpp"
#include "harbour/logstore/sqlite.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace harbour::logstore {

struct writer_options {
    std::size_t batch_samples = 4096; // commit after this many rows
    std::chrono::milliseconds batch_interval{100}; // or after this much wall time
};

// What the writer has done, for the one-line summary at exit.
struct writer_counters {
    std::int64_t states = 0, commands = 0, waves = 0, events = 0, runs = 0;
    std::int64_t duplicates = 0; // samples whose (run_id, step) was already logged (ignored)
    std::int64_t missing_steps = 0; // steps found missing (sum of every gap_report::count)
    std::int64_t commits = 0;
};

class writer {
public:
    // Opens (creating if needed) the database at `path`, in WAL mode, and ensures the schema.
    // Throws bad_database when the file is damaged or not a harbour log.
    explicit writer(const std::string& path, writer_options options = {});
    // Commits whatever is pending; never throws (a failure is reported on stderr).
    ~writer();
    writer(const writer&) = delete;
    writer& operator=(const writer&) = delete;

    // Records what a RunControl START asked for. Inserts the run or updates its parameters;
    // never touches the outcome of a run already logged (a restarted logger sees the
    // TRANSIENT_LOCAL START again).
    void begin_run(const run_info& run);
    // Records the berth of a DockingGoal for a run (creates the run row when it is new).
    void set_goal(std::int64_t run_id, const std::string& vessel_id, double x, double y, double psi,
        double tolerance);

    void add_state(const state_row& s, const std::string& vessel_id = {});
    void add_command(const command_row& c, const std::string& vessel_id = {});
    void add_wave(const wave_row& w, const std::string& vessel_id = {});
    // Stores the event (an event of the same run, kind and step already logged is a duplicate:
    // a restarted logger receives the TRANSIENT_LOCAL history again); the first terminal one
    // (DOCKED, TIMEOUT, ABORTED, FAULT; STOPPED only while nothing else came) sets the run's
    // outcome, time_s, reason. Commits at once.
    void add_event(const event_row& e, const std::string& vessel_id = {});

    // Commits when the batch interval has passed since the batch began. Call it from the
    // service's loop when idle, so that a quiet system still commits on time.
    void poll();
    // Commits now (and refreshes runs.steps / runs.gaps of every run touched).
    void flush();

    // Gaps found since the last call (live, as samples arrive): for the service to warn about.
    std::vector<gap_report> take_gaps();

    const writer_counters& counters() const { return counters_; }
    const std::string& path() const { return db_.path(); }

private:
    void ensure_run(std::int64_t run_id, const std::string& vessel_id);
    void begin_batch();
    void after_add();
    void commit();
    void refresh_run(std::int64_t run_id);
    void track(std::int64_t run_id, int stream, std::int64_t step);
    // The shared part of add_state/add_command/add_wave, with `insert` already bound: batch,
    // run row, gap tracking (before the insert), insert, duplicate or `added` count.
    void insert_sample(statement& insert, std::int64_t run_id, const std::string& vessel_id,
        int stream, std::int64_t step, std::int64_t& added);

    database db_;
    writer_options options_;
    // Statements after db_: destroyed first.
    statement insert_run_;
    statement update_run_;
    statement update_goal_;
    statement insert_state_;
    statement insert_command_;
    statement insert_wave_;
    statement insert_event_;
    statement set_outcome_;
    statement count_stream_[3];
    statement set_steps_gaps_;
    statement find_event_;

    bool in_batch_ = false;
    std::size_t pending_ = 0;
    std::chrono::steady_clock::time_point batch_start_{};
    std::set<std::int64_t> runs_known_; // run rows known to exist
    std::set<std::int64_t> dirty_runs_; // runs with samples in the open batch
    // Next expected step per (run, stream): live gap detection.
    std::map<std::pair<std::int64_t, int>, std::int64_t> next_step_;
    std::vector<gap_report> new_gaps_;
    writer_counters counters_;
};

} // namespace harbour::logstore
