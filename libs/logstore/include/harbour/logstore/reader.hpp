#pragma once
// Read access to a harbour log database for the CLI (runs, export, campaign) and the trainer.
// Opens the file read-only: a reader never changes a log, and may read while the logger writes
// (WAL). Every method throws bad_database when the file turns out to be damaged (truncated,
// corrupt), sqlite_error on other SQLite failures.
//
// Reads schema versions 1 (runs keyed by run_id; every run's `complete` is empty), 2 (runs
// keyed by vessel and run_id) and 3 (runs.source and the navigation fields of states; empty when
// reading an older file). A run is named by (vessel_id, run_id); the forms that take a run id
// alone find its vessel, and throw ambiguous_run when several vessels have a run of that id.

#include "harbour/common/error.hpp"
#include "harbour/logstore/records.hpp"
#include "harbour/logstore/sqlite.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace harbour::logstore {

// A run named by its id alone exists for several vessels. A user error (the CLI's --run without
// --vessel), so an input_error: one line, exit status 2. Not a bad_database: the file is fine.
class ambiguous_run : public common::input_error {
public:
    // "run 3 exists for vessels boat1, boat2: give --vessel"
    ambiguous_run(std::int64_t run_id, std::vector<std::string> vessels);
    std::int64_t run_id() const { return run_id_; }
    const std::vector<std::string>& vessels() const { return vessels_; }

private:
    std::int64_t run_id_;
    std::vector<std::string> vessels_;
};

class reader {
public:
    // Throws bad_database when the file is missing, not SQLite, or not a harbour log.
    explicit reader(const std::string& path);

    // Every run, by run_id then vessel_id.
    std::vector<run_info> runs() const;
    std::optional<run_info> run(const std::string& vessel_id, std::int64_t run_id) const;
    std::optional<run_info> run(std::int64_t run_id) const;
    // Largest run_id logged (over every vessel), 0 for an empty log. Live runs (ids from
    // live_run_id_base on) do not count: new runs are numbered after the others.
    std::int64_t max_run_id() const;
    // The vessels that have a run of this id, sorted (empty: no such run).
    std::vector<std::string> vessels_of(std::int64_t run_id) const;

    // The run's states in step order, each with the command and wave force of the same step
    // (left joins: a state without a command keeps an empty `command`).
    std::vector<step_row> steps(const std::string& vessel_id, std::int64_t run_id) const;
    std::vector<step_row> steps(std::int64_t run_id) const;
    // The largest state step committed for a run (empty when none): a cheap way to see how far
    // the logger has got while it writes.
    std::optional<std::int64_t> last_state_step(
        const std::string& vessel_id, std::int64_t run_id) const;
    std::optional<std::int64_t> last_state_step(std::int64_t run_id) const;
    // True when the run logged at least one WaveForce.
    bool has_waves(const std::string& vessel_id, std::int64_t run_id) const;
    bool has_waves(std::int64_t run_id) const;
    // True when a state of the run has a geographic fix (lat_deg, lon_deg: schema version 3 on).
    bool has_geo(const std::string& vessel_id, std::int64_t run_id) const;
    std::vector<event_row> events(const std::string& vessel_id, std::int64_t run_id) const;
    std::vector<event_row> events(std::int64_t run_id) const;

    // Training samples: states ⋈ commands on (vessel_id, run_id, step), ordered by run_id,
    // vessel_id and step. With `run_ids` empty, every run; otherwise the runs of those ids, of
    // every vessel (each row names its vessel). `condition` empty means any condition;
    // `only_docked` keeps runs whose outcome is DOCKED; `only_complete` leaves out runs whose log
    // is known to be incomplete (runs.complete = 0; a run not decided is kept).
    // With `label_source` ("PILOT", …) a state's target is the command of that source where
    // one answered it, else that source's shadow label (shadow_commands); states with neither
    // are left out.
    std::vector<dataset_row> dataset(const std::vector<std::int64_t>& run_ids = {},
        const std::string& condition = {}, bool only_docked = false, bool only_complete = false,
        const std::string& label_source = {}) const;

    // Steps missing from each stream of a run (holes in 0..max), recomputed from the data.
    std::vector<gap_report> gaps(const std::string& vessel_id, std::int64_t run_id) const;
    std::vector<gap_report> gaps(std::int64_t run_id) const;

    // PRAGMA integrity_check: "ok", or SQLite's description of the damage.
    std::string integrity_check() const;

    // The file's schema version (1, 2 or 3).
    int schema_version() const { return version_; }
    const std::string& path() const { return db_.path(); }

private:
    // The vessel of a run named by id alone: empty when there is no such run, ambiguous_run when
    // there are several.
    std::optional<std::string> vessel_of(std::int64_t run_id) const;
    // "<alias>.vessel_id = ?1 AND <alias>.run_id = ?2" for a sample table, in either version.
    std::string key_filter(const std::string& alias) const;

    database db_;
    int version_ = 2;
};

} // namespace harbour::logstore
