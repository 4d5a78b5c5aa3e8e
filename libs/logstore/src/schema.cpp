#include "harbour/logstore/schema.hpp"

#include <array>
#include <string>

namespace harbour::logstore {

namespace {

// The brief's schema plus four columns (warp, time_limit_s, origin of the terminal event, and
// the step count); every column of the brief keeps its name, type and meaning.
constexpr const char* create_sql = R"sql(
CREATE TABLE IF NOT EXISTS runs (
    run_id INTEGER PRIMARY KEY,
    vessel_id TEXT,
    condition TEXT,
    x0 REAL, y0 REAL, psi0 REAL, u0 REAL, v0 REAL, r0 REAL,
    goal_x REAL, goal_y REAL, goal_psi REAL, tolerance REAL,
    commander TEXT, mode TEXT, seed INTEGER, dt REAL, substeps INTEGER, wave_json TEXT,
    outcome TEXT NULL, time_s REAL NULL, steps INTEGER NULL, reason TEXT NULL,
    gaps INTEGER DEFAULT 0,
    warp REAL, time_limit_s REAL, origin TEXT NULL
);
CREATE TABLE IF NOT EXISTS states (
    run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    x REAL, y REAL, psi REAL, u REAL, v REAL, r REAL,
    PRIMARY KEY (run_id, step)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS commands (
    run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    rudder REAL, rpm REAL, source TEXT,
    PRIMARY KEY (run_id, step)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS wave_forces (
    run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    x_n REAL, y_n REAL, n_nm REAL, eta_surge_m REAL, eta_sway_m REAL, eta_yaw_rad REAL,
    PRIMARY KEY (run_id, step)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS events (
    run_id INTEGER NOT NULL, kind TEXT NOT NULL, step INTEGER, t REAL,
    x REAL, y REAL, psi REAL, u REAL, v REAL, r REAL,
    origin TEXT, reason TEXT
);
CREATE INDEX IF NOT EXISTS events_by_run ON events (run_id);
)sql";

constexpr std::array<const char*, 5> required_tables
    = {"runs", "states", "commands", "wave_forces", "events"};

int user_version(const database& db)
{
    statement q(db, "PRAGMA user_version");
    return q.step() ? static_cast<int>(q.column_int(0)) : 0;
}

} // namespace

void ensure_schema(database& db)
{
    const int version = user_version(db);
    if (version > schema_version) {
        throw bad_database(db.path() + ": log schema version " + std::to_string(version)
            + " is newer than this harbour (" + std::to_string(schema_version) + ")");
    }
    db.exec("BEGIN IMMEDIATE");
    try {
        db.exec(create_sql);
        db.exec("PRAGMA user_version = " + std::to_string(schema_version));
        db.exec("COMMIT");
    } catch (...) {
        try {
            db.exec("ROLLBACK");
        } catch (...) {
            // The original error says more than a failed rollback would.
        }
        throw;
    }
}

void check_schema(const database& db)
{
    // The first read of a file is where SQLite notices it is not a database at all.
    statement q(db, "SELECT name FROM sqlite_master WHERE type = 'table' AND name = ?");
    for (const char* table : required_tables) {
        q.bind(1, std::string_view(table));
        const bool found = q.step();
        q.reset();
        if (!found) {
            throw bad_database(
                db.path() + ": not a harbour log database (no table '" + table + "')");
        }
    }
    const int version = user_version(db);
    if (version > schema_version) {
        throw bad_database(db.path() + ": log schema version " + std::to_string(version)
            + " is newer than this harbour (" + std::to_string(schema_version) + ")");
    }
}

} // namespace harbour::logstore
