#include "harbour/logstore/schema.hpp"

#include <array>
#include <string>

namespace harbour::logstore {

// Version 1: the base run-log schema plus four columns (warp, time_limit_s, origin of the
// terminal event, and the step count). Runs are keyed by run_id alone.
const char* const schema_v1_sql = R"sql(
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

// Version 2: every version-1 column keeps its name, type and meaning; runs are keyed by
// (vessel_id, run_id), samples by (vessel_id, run_id, step), and runs gain the completeness
// verdict. The run_id index serves the CLI's lookups by run id alone and max_run_id().
const char* const schema_v2_sql = R"sql(
CREATE TABLE IF NOT EXISTS runs (
    run_id INTEGER NOT NULL,
    vessel_id TEXT NOT NULL DEFAULT '',
    condition TEXT,
    x0 REAL, y0 REAL, psi0 REAL, u0 REAL, v0 REAL, r0 REAL,
    goal_x REAL, goal_y REAL, goal_psi REAL, tolerance REAL,
    commander TEXT, mode TEXT, seed INTEGER, dt REAL, substeps INTEGER, wave_json TEXT,
    outcome TEXT NULL, time_s REAL NULL, steps INTEGER NULL, reason TEXT NULL,
    gaps INTEGER DEFAULT 0,
    warp REAL, time_limit_s REAL, origin TEXT NULL,
    complete INTEGER NULL, complete_detail TEXT NULL,
    PRIMARY KEY (vessel_id, run_id)
);
CREATE INDEX IF NOT EXISTS runs_by_run_id ON runs (run_id);
CREATE TABLE IF NOT EXISTS states (
    vessel_id TEXT NOT NULL, run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    x REAL, y REAL, psi REAL, u REAL, v REAL, r REAL,
    PRIMARY KEY (vessel_id, run_id, step)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS commands (
    vessel_id TEXT NOT NULL, run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    rudder REAL, rpm REAL, source TEXT,
    PRIMARY KEY (vessel_id, run_id, step)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS wave_forces (
    vessel_id TEXT NOT NULL, run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    x_n REAL, y_n REAL, n_nm REAL, eta_surge_m REAL, eta_sway_m REAL, eta_yaw_rad REAL,
    PRIMARY KEY (vessel_id, run_id, step)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS events (
    vessel_id TEXT NOT NULL, run_id INTEGER NOT NULL, kind TEXT NOT NULL, step INTEGER, t REAL,
    x REAL, y REAL, psi REAL, u REAL, v REAL, r REAL,
    origin TEXT, reason TEXT
);
CREATE INDEX IF NOT EXISTS events_by_run ON events (vessel_id, run_id);
)sql";

namespace {

// Version 3: version 2 plus where a run's states came from (runs.source) and what a navigation
// feed says about each state beyond its pose and velocity (states.valid … datum_lon_deg, NULL
// for a state logged before version 3). Every version-2 column keeps its name, type, meaning and
// position; the new columns come last, so a version-2 file altered in place and a file created
// at version 3 have the same tables.
constexpr const char* create_v3_sql = R"sql(
CREATE TABLE IF NOT EXISTS runs (
    run_id INTEGER NOT NULL,
    vessel_id TEXT NOT NULL DEFAULT '',
    condition TEXT,
    x0 REAL, y0 REAL, psi0 REAL, u0 REAL, v0 REAL, r0 REAL,
    goal_x REAL, goal_y REAL, goal_psi REAL, tolerance REAL,
    commander TEXT, mode TEXT, seed INTEGER, dt REAL, substeps INTEGER, wave_json TEXT,
    outcome TEXT NULL, time_s REAL NULL, steps INTEGER NULL, reason TEXT NULL,
    gaps INTEGER DEFAULT 0,
    warp REAL, time_limit_s REAL, origin TEXT NULL,
    complete INTEGER NULL, complete_detail TEXT NULL,
    source TEXT NULL,
    PRIMARY KEY (vessel_id, run_id)
);
CREATE INDEX IF NOT EXISTS runs_by_run_id ON runs (run_id);
CREATE TABLE IF NOT EXISTS states (
    vessel_id TEXT NOT NULL, run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    x REAL, y REAL, psi REAL, u REAL, v REAL, r REAL,
    valid INTEGER NULL, lat_deg REAL NULL, lon_deg REAL NULL, fix_quality INTEGER NULL,
    measured_ns INTEGER NULL, h_accuracy_m REAL NULL, datum_lat_deg REAL NULL,
    datum_lon_deg REAL NULL,
    PRIMARY KEY (vessel_id, run_id, step)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS commands (
    vessel_id TEXT NOT NULL, run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    rudder REAL, rpm REAL, source TEXT,
    PRIMARY KEY (vessel_id, run_id, step)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS wave_forces (
    vessel_id TEXT NOT NULL, run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    x_n REAL, y_n REAL, n_nm REAL, eta_surge_m REAL, eta_sway_m REAL, eta_yaw_rad REAL,
    PRIMARY KEY (vessel_id, run_id, step)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS events (
    vessel_id TEXT NOT NULL, run_id INTEGER NOT NULL, kind TEXT NOT NULL, step INTEGER, t REAL,
    x REAL, y REAL, psi REAL, u REAL, v REAL, r REAL,
    origin TEXT, reason TEXT
);
CREATE INDEX IF NOT EXISTS events_by_run ON events (vessel_id, run_id);
)sql";

// What a commander in shadow would have commanded at each state (the ShipCommandShadow topic): an
// optional table beside the version-3 ones. Every writer creates it when missing, whatever the
// file's version, and readers that do not know it never look at it, so it needs no version of
// its own. Keyed by source as well: a shadow pilot and a shadow network may label the same step.
constexpr const char* create_shadow_sql = R"sql(
CREATE TABLE IF NOT EXISTS shadow_commands (
    vessel_id TEXT NOT NULL, run_id INTEGER NOT NULL, step INTEGER NOT NULL, t REAL,
    rudder REAL, rpm REAL, source TEXT NOT NULL,
    PRIMARY KEY (vessel_id, run_id, step, source)
) WITHOUT ROWID;
)sql";

// Version 2 → 3, in the caller's transaction: columns added in place (no copy; ADD COLUMN of a
// nullable column without a default only rewrites the schema). Migrated runs keep source NULL:
// a version-2 writer never recorded it, and guessing "simulation" could be wrong.
constexpr const char* migrate_v2_sql = R"sql(
ALTER TABLE runs ADD COLUMN source TEXT NULL;
ALTER TABLE states ADD COLUMN valid INTEGER NULL;
ALTER TABLE states ADD COLUMN lat_deg REAL NULL;
ALTER TABLE states ADD COLUMN lon_deg REAL NULL;
ALTER TABLE states ADD COLUMN fix_quality INTEGER NULL;
ALTER TABLE states ADD COLUMN measured_ns INTEGER NULL;
ALTER TABLE states ADD COLUMN h_accuracy_m REAL NULL;
ALTER TABLE states ADD COLUMN datum_lat_deg REAL NULL;
ALTER TABLE states ADD COLUMN datum_lon_deg REAL NULL;
)sql";

// Version 1 → 2, run inside the caller's transaction. The old tables are renamed out of the way
// (their index with them, dropped first because its name is reused), the new ones created, the
// rows copied (a sample takes the vessel of its run's row; '' when a hand-made file has none),
// the old tables dropped. Events are copied in rowid order: that order is their arrival order,
// which decides the outcome (the first terminal event).
constexpr const char* migrate_v1_sql = R"sql(
DROP INDEX IF EXISTS events_by_run;
ALTER TABLE runs RENAME TO runs_v1;
ALTER TABLE states RENAME TO states_v1;
ALTER TABLE commands RENAME TO commands_v1;
ALTER TABLE wave_forces RENAME TO wave_forces_v1;
ALTER TABLE events RENAME TO events_v1;
)sql";

constexpr const char* copy_v1_sql = R"sql(
INSERT INTO runs (run_id, vessel_id, condition, x0, y0, psi0, u0, v0, r0,
    goal_x, goal_y, goal_psi, tolerance, commander, mode, seed, dt, substeps, wave_json,
    outcome, time_s, steps, reason, gaps, warp, time_limit_s, origin)
SELECT run_id, COALESCE(vessel_id, ''), condition, x0, y0, psi0, u0, v0, r0,
    goal_x, goal_y, goal_psi, tolerance, commander, mode, seed, dt, substeps, wave_json,
    outcome, time_s, steps, reason, gaps, warp, time_limit_s, origin
FROM runs_v1;
INSERT INTO states (vessel_id, run_id, step, t, x, y, psi, u, v, r)
SELECT COALESCE(r.vessel_id, ''), s.run_id, s.step, s.t, s.x, s.y, s.psi, s.u, s.v, s.r
FROM states_v1 s LEFT JOIN runs_v1 r ON r.run_id = s.run_id;
INSERT INTO commands (vessel_id, run_id, step, t, rudder, rpm, source)
SELECT COALESCE(r.vessel_id, ''), c.run_id, c.step, c.t, c.rudder, c.rpm, c.source
FROM commands_v1 c LEFT JOIN runs_v1 r ON r.run_id = c.run_id;
INSERT INTO wave_forces (vessel_id, run_id, step, t, x_n, y_n, n_nm, eta_surge_m, eta_sway_m,
    eta_yaw_rad)
SELECT COALESCE(r.vessel_id, ''), w.run_id, w.step, w.t, w.x_n, w.y_n, w.n_nm, w.eta_surge_m,
    w.eta_sway_m, w.eta_yaw_rad
FROM wave_forces_v1 w LEFT JOIN runs_v1 r ON r.run_id = w.run_id;
INSERT INTO events (vessel_id, run_id, kind, step, t, x, y, psi, u, v, r, origin, reason)
SELECT COALESCE(r.vessel_id, ''), e.run_id, e.kind, e.step, e.t, e.x, e.y, e.psi, e.u, e.v, e.r,
    e.origin, e.reason
FROM events_v1 e LEFT JOIN runs_v1 r ON r.run_id = e.run_id ORDER BY e.rowid;
DROP TABLE runs_v1;
DROP TABLE states_v1;
DROP TABLE commands_v1;
DROP TABLE wave_forces_v1;
DROP TABLE events_v1;
)sql";

constexpr std::array<const char*, 5> required_tables
    = {"runs", "states", "commands", "wave_forces", "events"};

int user_version(const database& db)
{
    statement q(db, "PRAGMA user_version");
    return q.step() ? static_cast<int>(q.column_int(0)) : 0;
}

bool has_table(const database& db, const char* table)
{
    statement q(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
    q.bind(1, std::string_view(table));
    return q.step();
}

void refuse_newer(const database& db, int version)
{
    if (version > schema_version) {
        throw bad_database(db.path() + ": log schema version " + std::to_string(version)
            + " is newer than this harbour (" + std::to_string(schema_version) + ")");
    }
}

} // namespace

void ensure_schema(database& db)
{
    refuse_newer(db, user_version(db));
    db.exec("BEGIN IMMEDIATE");
    try {
        // Read again inside the write lock: another writer may have migrated meanwhile.
        const int version = user_version(db);
        refuse_newer(db, version);
        if (version < schema_version && has_table(db, "runs")) {
            // Version 1 (user_version 0 with the tables is a version-1 file too: version 1 set
            // user_version in the transaction that created them, so that cannot happen, but a
            // hand-made file may), then 2 → 3.
            try {
                if (version < 2) {
                    db.exec(migrate_v1_sql);
                    db.exec(schema_v2_sql);
                    db.exec(copy_v1_sql);
                }
                db.exec(migrate_v2_sql);
            } catch (const sqlite_error& e) {
                // A file whose tables do not have the older version's columns is not a harbour
                // log.
                throw bad_database(std::string("cannot migrate the log to schema version ")
                    + std::to_string(schema_version) + ": " + e.what());
            }
        } else {
            db.exec(create_v3_sql);
        }
        db.exec(create_shadow_sql);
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

bool has_shadow_commands(const database& db)
{
    return has_table(db, "shadow_commands");
}

int check_schema(const database& db)
{
    // The first read of a file is where SQLite notices it is not a database at all.
    for (const char* table : required_tables) {
        if (!has_table(db, table)) {
            throw bad_database(
                db.path() + ": not a harbour log database (no table '" + table + "')");
        }
    }
    const int version = user_version(db);
    refuse_newer(db, version);
    return version < 2 ? 1 : version;
}

} // namespace harbour::logstore
