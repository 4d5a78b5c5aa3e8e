#pragma once
// The log schema (docs/logging.md). Owned here: the writer creates it, readers check it.

#include "harbour/logstore/sqlite.hpp"

namespace harbour::logstore {

// Schema version stored in PRAGMA user_version; readers refuse a newer one.
inline constexpr int schema_version = 1;

// Creates every table that is missing (idempotent) and sets user_version. Throws bad_database
// when the file is damaged or holds a newer schema.
void ensure_schema(database& db);

// Checks that the file is a harbour log (tables present, version known). Throws bad_database
// with a one-line reason otherwise. Reads only.
void check_schema(const database& db);

} // namespace harbour::logstore
