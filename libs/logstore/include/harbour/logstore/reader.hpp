#pragma once
// Read access to a harbour log database for the CLI (runs, export, campaign) and the trainer.
// Opens the file read-only: a reader never changes a log, and may read while the logger writes
// (WAL). Every method throws bad_database when the file turns out to be damaged (truncated,
// corrupt), sqlite_error on other SQLite failures.

#include "harbour/logstore/records.hpp"
#include "harbour/logstore/sqlite.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace harbour::logstore {

class reader {
public:
    // Throws bad_database when the file is missing, not SQLite, or not a harbour log.
    explicit reader(const std::string& path);

    // Every run, by run_id.
    std::vector<run_info> runs() const;
    std::optional<run_info> run(std::int64_t run_id) const;
    // Largest run_id logged, 0 for an empty log.
    std::int64_t max_run_id() const;

    // The run's states in step order, each with the command and wave force of the same step
    // (left joins: a state without a command keeps an empty `command`).
    std::vector<step_row> steps(std::int64_t run_id) const;
    // The largest state step committed for a run (empty when none): a cheap way to see how far
    // the logger has got while it writes.
    std::optional<std::int64_t> last_state_step(std::int64_t run_id) const;
    // True when the run logged at least one WaveForce.
    bool has_waves(std::int64_t run_id) const;
    std::vector<event_row> events(std::int64_t run_id) const;

    // Training samples: states ⋈ commands on (run_id, step), ordered by run and step. With
    // `run_ids` empty, every run; `condition` empty means any condition; `only_docked` keeps
    // runs whose outcome is DOCKED.
    std::vector<dataset_row> dataset(const std::vector<std::int64_t>& run_ids = {},
        const std::string& condition = {}, bool only_docked = false) const;

    // Steps missing from each stream of a run (holes in 0..max), recomputed from the data.
    std::vector<gap_report> gaps(std::int64_t run_id) const;

    // PRAGMA integrity_check: "ok", or SQLite's description of the damage.
    std::string integrity_check() const;

    const std::string& path() const { return db_.path(); }

private:
    database db_;
};

} // namespace harbour::logstore
