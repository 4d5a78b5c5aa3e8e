#pragma once
// The log schema (docs/logging.md). Owned here: the writer creates it (migrating an older file),
// readers check it and read every version they know.

#include "harbour/logstore/sqlite.hpp"

namespace harbour::logstore {

// Schema version stored in PRAGMA user_version; readers refuse a newer one.
//   1: runs keyed by run_id alone.
//   2: runs, states, commands, wave_forces and events keyed by (vessel_id, run_id); runs.complete
//      and runs.complete_detail.
//   3: runs.source (where the run's states came from) and, per state, what a navigation feed
//      adds: valid bits, latitude, longitude, fix quality, measurement time, accuracy, datum.
inline constexpr int schema_version = 3;

// The version-1 schema, exactly as version-1 writers created it: kept so that tests can build a
// version-1 file and check the migration.
extern const char* const schema_v1_sql;
// The version-2 schema, exactly as version-2 writers created it (for the same reason).
extern const char* const schema_v2_sql;

// Creates every table that is missing (idempotent) and sets user_version; a version-1 file is
// migrated to version 3 (through 2) in one transaction, a version-2 file likewise. Throws
// bad_database when the file is damaged or holds a newer schema.
void ensure_schema(database& db);

// Checks that the file is a harbour log (tables present, version known) and returns its schema
// version (1, 2 or 3). Throws bad_database with a one-line reason otherwise. Reads only.
int check_schema(const database& db);

// True when the file has the optional shadow_commands table (what a commander in shadow would
// have commanded; created by every writer since it exists, whatever the schema version).
bool has_shadow_commands(const database& db);

} // namespace harbour::logstore
