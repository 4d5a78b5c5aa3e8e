#pragma once
// A strict reader for harbour's TOML files (ship files, scenario files, ...), built on toml++.
//
// It turns every problem into one common::config_error "FILE:LINE: KEY: PROBLEM", with the line
// toml++ recorded for the key (or for its table when the key is missing), and it refuses keys
// that nobody read: read everything you expect through table_view, then call
// toml_document::finish(), which throws on the first unknown key (in file order).
//
// Keys in messages are dotted paths from the root ("hull.x0", "scenario[2].initial").
//
// Usage:
//   auto doc = config::toml_document::from_file(path);   // syntax errors → config_error
//   auto ship = doc.root().table("ship");
//   double l = ship.number("length_m", config::bound::positive);
//   doc.finish();                                        // unknown keys → config_error

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
class node;
} // namespace v3
} // namespace toml

namespace harbour::config {

// Range checks applied on read; every number read is also required to be finite.
enum class bound {
    any,
    positive, // > 0
    non_negative, // >= 0
};

class toml_document;

// A view of one table of a toml_document. Cheap to copy; valid while its document lives.
// Every read marks the key as known. Throws common::config_error on a missing key, a wrong type
// (integers are accepted where a number is asked for) or a value out of its bound.
class table_view {
public:
    // Dotted path of this table from the root ("" for the root) and the line it starts on.
    const std::string& path() const { return path_; }
    int line() const;

    bool has(std::string_view key) const;
    // Line of a key's value, or of this table if the key is absent.
    int line_of(std::string_view key) const;

    double number(std::string_view key, bound b = bound::any) const;
    std::optional<double> optional_number(std::string_view key, bound b = bound::any) const;
    std::int64_t integer(std::string_view key, std::int64_t min, std::int64_t max) const;
    std::optional<std::int64_t> optional_integer(
        std::string_view key, std::int64_t min, std::int64_t max) const;
    bool boolean(std::string_view key) const;
    std::optional<bool> optional_boolean(std::string_view key) const;
    std::string string(std::string_view key) const;
    std::optional<std::string> optional_string(std::string_view key) const;
    // An array of finite numbers whose length is in [min_size, max_size].
    std::vector<double> number_array(
        std::string_view key, std::size_t min_size, std::size_t max_size) const;

    table_view table(std::string_view key) const;
    std::optional<table_view> optional_table(std::string_view key) const;
    // An array of tables ([[key]] in TOML); empty if absent.
    std::vector<table_view> table_array(std::string_view key) const;

    // Throws config_error for this key (or this table if key is empty) with the given problem.
    [[noreturn]] void fail(std::string_view key, const std::string& problem) const;

private:
    friend class toml_document;
    struct state;
    table_view(state* doc, const toml::table* table, std::string path);
    const toml::node* find(std::string_view key) const; // marks the key as known
    std::string key_path(std::string_view key) const;

    state* doc_;
    const toml::table* table_;
    std::string path_;
};

// A parsed TOML file. Movable; views obtained from it stay valid across moves.
class toml_document {
public:
    // Throws common::config_error on an unreadable file or a TOML syntax error (with its line).
    static toml_document from_file(const std::string& path);
    // Parses text held in memory; `name` stands for the file in messages.
    static toml_document from_string(std::string_view text, const std::string& name);

    toml_document(toml_document&&) noexcept;
    toml_document& operator=(toml_document&&) noexcept;
    ~toml_document();

    const std::string& file() const;
    table_view root() const;
    // Throws common::config_error naming the first key (in file order) that no view read.
    void finish() const;

private:
    explicit toml_document(std::unique_ptr<table_view::state> s);
    std::unique_ptr<table_view::state> state_;
};

} // namespace harbour::config
