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
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace harbour::logstore {

struct writer_options {
    std::size_t batch_samples = 4096; // commit after this many rows
    std::chrono::milliseconds batch_interval{100}; // or after this much wall time
};

// What the writer has done, for the one-line summary at exit.
struct writer_counters {
    std::int64_t states = 0, commands = 0, waves = 0, events = 0, runs = 0;
    std::int64_t shadow_commands = 0; // rows added to shadow_commands
    std::int64_t duplicates = 0; // samples whose (vessel, run, step) was already logged (ignored)
    std::int64_t missing_steps = 0; // steps found missing (sum of every gap_report::count)
    std::int64_t commits = 0;
};

// The writer's verdict on a run's log (writer::finish_run).
struct run_verdict {
    bool complete = false;
    std::string detail; // empty when complete; else what is missing, human-readable
    std::int64_t last_state_step = -1; // the last state step the run must have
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

    // Records what a RunControl START asked for; run.vessel_id and run.run_id are the key. Inserts
    // the run or updates its parameters; never touches the outcome of a run already logged (a
    // restarted logger sees the TRANSIENT_LOCAL START again).
    void begin_run(const run_info& run);
    // Records the berth of a DockingGoal for a run (creates the run row when it is new).
    void set_goal(std::int64_t run_id, const std::string& vessel_id, double x, double y, double psi,
        double tolerance);

    // Samples of the run (vessel_id, sample.run_id). Gaps and duplicates are per vessel, run and
    // stream: two vessels may use the same run ids. `vessel_id` defaults to "" for old callers,
    // which is then the vessel of the key like any other.
    // `nav` (may be null: stored as NULL) is what the ShipState adds; its source sets
    // runs.source.
    void add_state(
        const state_row& s, const std::string& vessel_id = {}, const state_nav* nav = nullptr);
    void add_command(const command_row& c, const std::string& vessel_id = {});
    void add_wave(const wave_row& w, const std::string& vessel_id = {});
    // What a commander in shadow would have commanded at state c.step (shadow_commands; a
    // duplicate of the same vessel, run, step and source is ignored). Not part of the run's
    // verdict: the plant never obeyed it.
    void add_shadow_command(const command_row& c, const std::string& vessel_id = {});
    // Stores the event (an event of the same vessel, run, kind and step already logged is a
    // duplicate: a restarted logger receives the TRANSIENT_LOCAL history again); the first
    // terminal one (DOCKED, TIMEOUT, ABORTED, FAULT; STOPPED only while nothing else came) sets
    // the run's outcome, time_s, reason. Commits at once (under hold_commits(): when it ends).
    void add_event(const event_row& e, const std::string& vessel_id = {});

    // The verdict on (vessel, run) once its terminal event (the one that is the outcome) has been
    // added. A lockstep run (any mode but "realtime" and "live"):
    //  - expected last state step L: the terminal event's step k if its origin is "plant", else
    //    k + 1 (a commander that ends a run at state k answers it, and the plant publishes state
    //    k+1 last);
    //  - complete when states 0..L are all logged, commands 0..L-1 are all logged, and for a run
    //    whose condition is "waves" wave_forces 0..L-1 are all logged (extra samples beyond are
    //    fine).
    // A real-time, live or truth run: complete when states 0..L are all logged, L the last state
    // logged, or k when that is larger and k counts the same states (real time: unless the
    // plant ended a run whose states come from a navigation feed; truth: when the plant ended
    // it; live: never). Commands and wave forces are not required. When k does not count the
    // states, only a forced call decides (nothing else tells which state is the last). A truth
    // run ("<v>.truth")
    // takes the terminal event of run (v, run_id) and, when decided, that run's parameters and
    // outcome.
    // Returns nullopt while the terminal event has not come, or while something is missing and
    // `force` is false (more may still arrive). With force = true it always decides (incomplete,
    // with detail, if anything is missing). When it decides, it stores runs.complete /
    // runs.complete_detail and commits at once (under hold_commits(): when it ends). Deciding twice
    // is harmless: a later call may turn 0 into 1 if the missing samples arrived meanwhile, never 1
    // into 0 (a run found complete stays complete, and the call returns that verdict). Cheap to
    // call after every sample of an ended run: the steps logged are tracked in memory (read from
    // the file once per run and stream, so a new writer on an existing file decides runs logged by
    // an earlier one).
    std::optional<run_verdict> finish_run(
        const std::string& vessel_id, std::int64_t run_id, bool force);
    // Runs with a terminal event whose verdict is not stored yet, as (vessel, run_id), ordered by
    // run_id then vessel: for the logger's bookkeeping (a restarted logger finds the runs an
    // earlier one left undecided). A truth run is listed once its feed's run has an outcome.
    std::vector<std::pair<std::string, std::int64_t>> undecided_runs() const;
    // True when the log has a row for the run.
    bool has_run(const run_key& key);

    // Live runs (docs/logging.md, "Live runs"): ShipStates that belong to no run (run_id 0).
    // begin_live_session picks the run id of this writer's live runs, live_run_id_base + the
    // session's start (Unix time, s), or one more than the largest live id in the file when that
    // is not above it, so no two sessions share a live run. Returns it.
    std::int64_t begin_live_session(std::int64_t unix_seconds);
    std::optional<std::int64_t> live_run_id() const { return live_run_id_; }
    // Logs a state in the session's live run of the vessel (its row, mode "live", is created on
    // first use): run_id and step are replaced, the step by the arrival number 0, 1, 2, … Returns
    // that step. Throws std::logic_error before begin_live_session.
    std::int64_t add_live_state(
        state_row s, const std::string& vessel_id, const state_nav* nav = nullptr);
    // Live runs without an outcome (this session's, or an earlier one's that was killed).
    std::vector<run_key> open_live_runs() const;
    // Ends a live run: a RunEvent STOPPED at its last state, from `origin`, with `reason`
    // (add_event: sets the outcome, commits). finish_run then decides it.
    void end_live_run(const run_key& key, const std::string& origin, const std::string& reason);

    // While the returned guard lives, the commits that add_event (terminal events) and
    // finish_run (verdicts) make at once wait until it ends, and are then one commit: for a
    // caller that hands over a burst of samples together (several vessels ending their runs in
    // one take), so that a burst costs one commit instead of one per run. Commits by batch size
    // and interval go on meanwhile. A verdict returned under a hold is on disk once the guard
    // has ended: publish it after that. Guards nest; the outermost one commits.
    class commit_hold {
    public:
        ~commit_hold();
        commit_hold(commit_hold&& o) noexcept
            : w_(o.w_)
        {
            o.w_ = nullptr;
        }
        commit_hold(const commit_hold&) = delete;
        commit_hold& operator=(const commit_hold&) = delete;
        commit_hold& operator=(commit_hold&&) = delete;

    private:
        friend class writer;
        explicit commit_hold(writer& w)
            : w_(&w)
        {
        }
        writer* w_;
    };
    [[nodiscard]] commit_hold hold_commits();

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
    struct run_track; // what the writer knows of one run (writer.cpp)

    // The run's tracking entry (created empty, filled lazily from the file).
    run_track& track_of(const run_key& key);
    // track_of, plus the run's row (inserted when new).
    run_track& ensure_run(const run_key& key);
    void begin_batch();
    void after_add();
    void commit();
    // A commit that a terminal event or a verdict asks for: now, or at the end of a hold.
    void commit_now();
    void release_hold();
    void refresh_run(const run_key& key);
    // The live gap check, before the insert; loads the stream's steps from the file first.
    void track(const run_key& key, run_track& t, int stream, std::int64_t step);
    void load_stream(const run_key& key, run_track& t, int stream);
    void load_terminal(const run_key& key, run_track& t);
    void load_row(const run_key& key, run_track& t);
    void store_verdict(const run_key& key, run_track& t, const run_verdict& v);
    // Records where the run's states come from (runs.source; "mixed" when they disagree).
    void note_source(const run_key& key, const std::string& source);
    // The shared part of add_state/add_command/add_wave, with `insert` already bound: batch,
    // run row, gap tracking (before the insert), insert, duplicate or `added` count.
    void insert_sample(
        statement& insert, const run_key& key, int stream, std::int64_t step, std::int64_t& added);

    database db_;
    writer_options options_;
    // Statements after db_: destroyed first.
    statement insert_run_;
    statement update_run_;
    statement update_goal_;
    statement insert_state_;
    statement insert_command_;
    statement insert_shadow_;
    statement insert_wave_;
    statement insert_event_;
    statement set_outcome_;
    statement count_stream_[3];
    statement islands_[3];
    statement set_steps_gaps_;
    statement find_event_;
    statement find_terminal_;
    statement find_row_;
    statement set_complete_;
    statement set_source_;
    statement copy_main_;
    statement has_run_;
    statement last_state_;

    bool in_batch_ = false;
    // The commit that failed with SQLite rolling the batch back (a full disk): every later
    // commit or batch rethrows it, so the reason a logger exits with is the first one.
    std::optional<sqlite_error> failed_;
    int holds_ = 0; // hold_commits() guards alive
    bool commit_due_ = false; // a commit_now() waits for the last guard
    std::size_t pending_ = 0;
    std::chrono::steady_clock::time_point batch_start_{};
    std::map<run_key, std::unique_ptr<run_track>> runs_;
    std::set<run_key> dirty_runs_; // runs with samples in the open batch
    std::vector<gap_report> new_gaps_;
    writer_counters counters_;
    std::optional<std::int64_t> live_run_id_;
};

} // namespace harbour::logstore
