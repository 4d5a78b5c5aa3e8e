#pragma once
// Thin RAII wrappers over the sqlite3 C API: a connection and a prepared statement. Every failing
// call becomes an exception naming the call and the file, so no caller ever checks a return code.
// Not thread-safe: one connection per thread (the logger and the CLI are single-threaded).

#include "harbour/common/error.hpp"

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace harbour::logstore {

// A SQLite call failed at run time (disk full, database locked past the busy timeout, ...).
class sqlite_error : public std::runtime_error {
public:
    sqlite_error(const std::string& what, int code)
        : std::runtime_error(what)
        , code_(code)
    {
    }
    int code() const { return code_; } // the SQLite result code (SQLITE_FULL, ...)

private:
    int code_;
};

// The file is not a usable harbour log: not SQLite at all, truncated, corrupt, or missing the
// schema. A user error (bad --db), so the CLI prints one line and exits 2.
class bad_database : public common::input_error {
public:
    using common::input_error::input_error;
};

enum class open_mode {
    read_only, // the file must exist; nothing is ever written (readers, CLI)
    read_write_create, // created when missing (the logger's writer)
};

// One connection. Move-only; the destructor closes it (finalising nothing: statements must be
// destroyed first, which member order in the owners guarantees).
class database {
public:
    // Throws bad_database when the file is missing (read_only) or cannot be opened.
    database(std::string path, open_mode mode);
    ~database();
    database(database&& other) noexcept;
    database& operator=(database&& other) noexcept;
    database(const database&) = delete;
    database& operator=(const database&) = delete;

    sqlite3* handle() const { return db_; }
    const std::string& path() const { return path_; }

    // Runs one or more statements without results (DDL, PRAGMAs, BEGIN/COMMIT).
    void exec(std::string_view sql);
    // Number of rows the last INSERT/UPDATE/DELETE changed.
    int changes() const;

    // Turns a failing result code into sqlite_error, or bad_database for SQLITE_CORRUPT /
    // SQLITE_NOTADB (a damaged file is the user's input, not a bug). `what` names the call.
    [[noreturn]] void fail(int rc, std::string_view what) const;

private:
    sqlite3* db_ = nullptr;
    std::string path_;
};

// One prepared statement. Bind parameters are 1-based, columns 0-based (as in SQLite).
class statement {
public:
    statement(const database& db, std::string_view sql);
    ~statement();
    statement(statement&& other) noexcept;
    statement& operator=(statement&&) = delete;
    statement(const statement&) = delete;
    statement& operator=(const statement&) = delete;

    statement& bind(int index, std::int64_t value);
    statement& bind(int index, double value);
    statement& bind(int index, std::string_view value);
    statement& bind(int index, std::nullptr_t);
    template <class T> statement& bind(int index, const std::optional<T>& value)
    {
        return value ? bind(index, *value) : bind(index, nullptr);
    }

    // Advances: true when a row is available, false when the statement is done.
    bool step();
    // Runs a statement that returns no rows; then resets it for the next use.
    void run();
    // Makes the statement reusable and clears its bindings.
    void reset();

    bool is_null(int column) const;
    std::int64_t column_int(int column) const;
    double column_double(int column) const;
    std::string column_text(int column) const;
    std::optional<std::int64_t> column_opt_int(int column) const;
    std::optional<double> column_opt_double(int column) const;
    std::optional<std::string> column_opt_text(int column) const;

private:
    const database* db_;
    sqlite3_stmt* stmt_ = nullptr;
};

} // namespace harbour::logstore
