#include "harbour/logstore/sqlite.hpp"

#include <sqlite3.h>

#include <filesystem>
#include <utility>

namespace harbour::logstore {

namespace {

bool is_damage(int rc)
{
    const int primary = rc & 0xff;
    return primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB;
}

} // namespace

database::database(std::string path, open_mode mode)
    : path_(std::move(path))
{
    int flags = SQLITE_OPEN_NOMUTEX;
    if (mode == open_mode::read_only) {
        // sqlite3_open_v2 would report a missing file only as "unable to open"; say it plainly.
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path_, ec)) {
            throw bad_database(path_ + ": no such log database");
        }
        flags |= SQLITE_OPEN_READONLY;
    } else {
        flags |= SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
    }
    const int rc = sqlite3_open_v2(path_.c_str(), &db_, flags, nullptr);
    if (rc != SQLITE_OK) {
        std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
        sqlite3_close(db_);
        db_ = nullptr;
        throw bad_database(path_ + ": cannot open log database: " + msg);
    }
    sqlite3_extended_result_codes(db_, 1);
    // A reader may meet the logger in the middle of a commit; wait for it rather than fail.
    sqlite3_busy_timeout(db_, 5000);
}

database::~database()
{
    if (db_) {
        sqlite3_close(db_);
    }
}

database::database(database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr))
    , path_(std::move(other.path_))
{
}

database& database::operator=(database&& other) noexcept
{
    if (this != &other) {
        if (db_) {
            sqlite3_close(db_);
        }
        db_ = std::exchange(other.db_, nullptr);
        path_ = std::move(other.path_);
    }
    return *this;
}

void database::exec(std::string_view sql)
{
    char* err = nullptr;
    const std::string text(sql);
    const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err);
    if (rc != SQLITE_OK) {
        std::string msg = err ? err : sqlite3_errstr(rc);
        sqlite3_free(err);
        if (is_damage(rc)) {
            throw bad_database(path_ + ": damaged log database: " + msg);
        }
        throw sqlite_error(path_ + ": " + text.substr(0, 40) + ": " + msg, rc);
    }
}

int database::changes() const
{
    return sqlite3_changes(db_);
}

void database::fail(int rc, std::string_view what) const
{
    const std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    if (is_damage(rc)) {
        throw bad_database(path_ + ": damaged log database: " + msg);
    }
    throw sqlite_error(path_ + ": " + std::string(what) + ": " + msg, rc);
}

statement::statement(const database& db, std::string_view sql)
    : db_(&db)
{
    const int rc = sqlite3_prepare_v3(db.handle(), sql.data(), static_cast<int>(sql.size()),
        SQLITE_PREPARE_PERSISTENT, &stmt_, nullptr);
    if (rc != SQLITE_OK) {
        db.fail(rc, "prepare '" + std::string(sql.substr(0, 60)) + "'");
    }
}

statement::~statement()
{
    if (stmt_) {
        sqlite3_finalize(stmt_);
    }
}

statement::statement(statement&& other) noexcept
    : db_(other.db_)
    , stmt_(std::exchange(other.stmt_, nullptr))
{
}

statement& statement::bind(int index, std::int64_t value)
{
    const int rc = sqlite3_bind_int64(stmt_, index, value);
    if (rc != SQLITE_OK) {
        db_->fail(rc, "bind");
    }
    return *this;
}

statement& statement::bind(int index, double value)
{
    const int rc = sqlite3_bind_double(stmt_, index, value);
    if (rc != SQLITE_OK) {
        db_->fail(rc, "bind");
    }
    return *this;
}

statement& statement::bind(int index, std::string_view value)
{
    const int rc = sqlite3_bind_text(
        stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
    if (rc != SQLITE_OK) {
        db_->fail(rc, "bind");
    }
    return *this;
}

statement& statement::bind(int index, std::nullptr_t)
{
    const int rc = sqlite3_bind_null(stmt_, index);
    if (rc != SQLITE_OK) {
        db_->fail(rc, "bind");
    }
    return *this;
}

bool statement::step()
{
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) {
        return true;
    }
    if (rc == SQLITE_DONE) {
        return false;
    }
    // Reset so the statement stays usable after the caller handles the exception.
    sqlite3_reset(stmt_);
    db_->fail(rc, "step '" + std::string(sqlite3_sql(stmt_)).substr(0, 60) + "'");
}

void statement::run()
{
    while (step()) { }
    reset();
}

void statement::reset()
{
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
}

bool statement::is_null(int column) const
{
    return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

std::int64_t statement::column_int(int column) const
{
    return sqlite3_column_int64(stmt_, column);
}

double statement::column_double(int column) const
{
    return sqlite3_column_double(stmt_, column);
}

std::string statement::column_text(int column) const
{
    const auto* text = sqlite3_column_text(stmt_, column);
    if (!text) {
        return {};
    }
    return std::string(reinterpret_cast<const char*>(text),
        static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)));
}

std::optional<std::int64_t> statement::column_opt_int(int column) const
{
    if (is_null(column)) {
        return std::nullopt;
    }
    return column_int(column);
}

std::optional<double> statement::column_opt_double(int column) const
{
    if (is_null(column)) {
        return std::nullopt;
    }
    return column_double(column);
}

std::optional<std::string> statement::column_opt_text(int column) const
{
    if (is_null(column)) {
        return std::nullopt;
    }
    return column_text(column);
}

} // namespace harbour::logstore
