#include "harbour/config/toml_reader.hpp"

#include "harbour/common/error.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

namespace harbour::config {

struct table_view::state {
    std::string file;
    toml::table root;
    // Nodes some view has read; finish() reports every other key.
    std::set<const toml::node*> known;
};

namespace {

int line_of_node(const toml::node& n)
{
    return static_cast<int>(n.source().begin.line);
}

const char* type_name(const toml::node& n)
{
    switch (n.type()) {
    case toml::node_type::table:
        return "a table";
    case toml::node_type::array:
        return "an array";
    case toml::node_type::string:
        return "a string";
    case toml::node_type::integer:
        return "an integer";
    case toml::node_type::floating_point:
        return "a floating-point number";
    case toml::node_type::boolean:
        return "a boolean";
    case toml::node_type::date:
        return "a date";
    case toml::node_type::time:
        return "a time";
    case toml::node_type::date_time:
        return "a date-time";
    default:
        return "nothing";
    }
}

std::string show(double a)
{
    std::ostringstream out;
    out.precision(10);
    out << a;
    return out.str();
}

} // namespace

table_view::table_view(state* doc, const toml::table* table, std::string path)
    : doc_(doc)
    , table_(table)
    , path_(std::move(path))
{
}

int table_view::line() const
{
    const int l = line_of_node(*table_);
    return l > 0 ? l : 1; // the root has no header; its problems are reported at line 1
}

std::string table_view::key_path(std::string_view key) const
{
    if (path_.empty()) {
        return std::string(key);
    }
    if (key.empty()) {
        return path_;
    }
    return path_ + "." + std::string(key);
}

void table_view::fail(std::string_view key, const std::string& problem) const
{
    throw common::config_error(doc_->file, line_of(key), key_path(key), problem);
}

bool table_view::has(std::string_view key) const
{
    return table_->get(key) != nullptr;
}

int table_view::line_of(std::string_view key) const
{
    const toml::node* n = key.empty() ? nullptr : table_->get(key);
    if (n != nullptr && line_of_node(*n) > 0) {
        return line_of_node(*n);
    }
    return line();
}

const toml::node* table_view::find(std::string_view key) const
{
    const toml::node* n = table_->get(key);
    if (n != nullptr) {
        doc_->known.insert(n);
    }
    return n;
}

std::optional<double> table_view::optional_number(std::string_view key, bound b) const
{
    const toml::node* n = find(key);
    if (n == nullptr) {
        return std::nullopt;
    }
    double value = 0.0;
    if (const auto* i = n->as_integer()) {
        value = static_cast<double>(i->get());
    } else if (const auto* f = n->as_floating_point()) {
        value = f->get();
    } else {
        fail(key, std::string("expected a number, got ") + type_name(*n));
    }
    if (!std::isfinite(value)) {
        fail(key, "must be a finite number, got " + show(value));
    }
    if (b == bound::positive && !(value > 0.0)) {
        fail(key, "must be > 0, got " + show(value));
    }
    if (b == bound::non_negative && !(value >= 0.0)) {
        fail(key, "must be >= 0, got " + show(value));
    }
    return value;
}

double table_view::number(std::string_view key, bound b) const
{
    auto v = optional_number(key, b);
    if (!v) {
        fail(key, "missing (a number is required)");
    }
    return *v;
}

std::optional<std::int64_t> table_view::optional_integer(
    std::string_view key, std::int64_t min, std::int64_t max) const
{
    const toml::node* n = find(key);
    if (n == nullptr) {
        return std::nullopt;
    }
    const auto* i = n->as_integer();
    if (i == nullptr) {
        fail(key, std::string("expected an integer, got ") + type_name(*n));
    }
    const std::int64_t value = i->get();
    if (value < min || value > max) {
        fail(key,
            "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got "
                + std::to_string(value));
    }
    return value;
}

std::int64_t table_view::integer(std::string_view key, std::int64_t min, std::int64_t max) const
{
    auto v = optional_integer(key, min, max);
    if (!v) {
        fail(key, "missing (an integer is required)");
    }
    return *v;
}

std::optional<bool> table_view::optional_boolean(std::string_view key) const
{
    const toml::node* n = find(key);
    if (n == nullptr) {
        return std::nullopt;
    }
    const auto* b = n->as_boolean();
    if (b == nullptr) {
        fail(key, std::string("expected a boolean (true or false), got ") + type_name(*n));
    }
    return b->get();
}

bool table_view::boolean(std::string_view key) const
{
    auto v = optional_boolean(key);
    if (!v) {
        fail(key, "missing (true or false is required)");
    }
    return *v;
}

std::optional<std::string> table_view::optional_string(std::string_view key) const
{
    const toml::node* n = find(key);
    if (n == nullptr) {
        return std::nullopt;
    }
    const auto* s = n->as_string();
    if (s == nullptr) {
        fail(key, std::string("expected a string, got ") + type_name(*n));
    }
    return s->get();
}

std::string table_view::string(std::string_view key) const
{
    auto v = optional_string(key);
    if (!v) {
        fail(key, "missing (a string is required)");
    }
    return *v;
}

std::vector<double> table_view::number_array(
    std::string_view key, std::size_t min_size, std::size_t max_size) const
{
    const toml::node* n = find(key);
    if (n == nullptr) {
        fail(key, "missing (an array of numbers is required)");
    }
    const auto* a = n->as_array();
    if (a == nullptr) {
        fail(key, std::string("expected an array of numbers, got ") + type_name(*n));
    }
    if (a->size() < min_size || a->size() > max_size) {
        fail(key,
            "expected " + std::to_string(min_size)
                + (min_size == max_size ? "" : " to " + std::to_string(max_size)) + " numbers, got "
                + std::to_string(a->size()));
    }
    std::vector<double> out;
    out.reserve(a->size());
    for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::node& e = *a->get(i);
        double value = 0.0;
        if (const auto* iv = e.as_integer()) {
            value = static_cast<double>(iv->get());
        } else if (const auto* fv = e.as_floating_point()) {
            value = fv->get();
        } else {
            fail(key,
                "element " + std::to_string(i + 1) + ": expected a number, got " + type_name(e));
        }
        if (!std::isfinite(value)) {
            fail(key, "element " + std::to_string(i + 1) + ": must be a finite number");
        }
        out.push_back(value);
    }
    return out;
}

std::optional<table_view> table_view::optional_table(std::string_view key) const
{
    const toml::node* n = find(key);
    if (n == nullptr) {
        return std::nullopt;
    }
    const auto* t = n->as_table();
    if (t == nullptr) {
        fail(key, std::string("expected a table, got ") + type_name(*n));
    }
    return table_view(doc_, t, key_path(key));
}

table_view table_view::table(std::string_view key) const
{
    auto t = optional_table(key);
    if (!t) {
        fail(key, "missing table [" + key_path(key) + "]");
    }
    return *t;
}

std::vector<table_view> table_view::table_array(std::string_view key) const
{
    std::vector<table_view> out;
    const toml::node* n = find(key);
    if (n == nullptr) {
        return out;
    }
    const auto* a = n->as_array();
    if (a == nullptr) {
        fail(key,
            std::string("expected an array of tables ([[") + key_path(key) + "]]), got "
                + type_name(*n));
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::node* e = a->get(i);
        const auto* t = e->as_table();
        const std::string where = key_path(key) + "[" + std::to_string(i) + "]";
        if (t == nullptr) {
            throw common::config_error(doc_->file, line_of_node(*e), where,
                std::string("expected a table, got ") + type_name(*e));
        }
        doc_->known.insert(e);
        out.push_back(table_view(doc_, t, where));
    }
    return out;
}

toml_document::toml_document(std::unique_ptr<table_view::state> s)
    : state_(std::move(s))
{
}
toml_document::toml_document(toml_document&&) noexcept = default;
toml_document& toml_document::operator=(toml_document&&) noexcept = default;
toml_document::~toml_document() = default;

toml_document toml_document::from_string(std::string_view text, const std::string& name)
{
    auto s = std::make_unique<table_view::state>();
    s->file = name;
    try {
        s->root = toml::parse(text, name);
    } catch (const toml::parse_error& e) {
        throw common::config_error(name, static_cast<int>(e.source().begin.line), "",
            "TOML syntax error: " + std::string(e.description()));
    }
    return toml_document(std::move(s));
}

toml_document toml_document::from_file(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw common::config_error(
            path, 0, "", std::string("cannot open: ") + std::strerror(errno));
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) {
        throw common::config_error(path, 0, "", "read error");
    }
    return from_string(text.str(), path);
}

const std::string& toml_document::file() const
{
    return state_->file;
}

table_view toml_document::root() const
{
    return table_view(state_.get(), &state_->root, "");
}

namespace {

struct unknown_key {
    int line = 0;
    std::string path;
};

void collect_unknown(const toml::table& t, const std::string& prefix,
    const std::set<const toml::node*>& known, std::vector<unknown_key>& out)
{
    for (const auto& [key, node] : t) {
        const std::string path
            = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
        if (known.count(&node) == 0) {
            out.push_back({line_of_node(node), path});
            continue;
        }
        if (const auto* sub = node.as_table()) {
            collect_unknown(*sub, path, known, out);
        } else if (const auto* arr = node.as_array()) {
            for (std::size_t i = 0; i < arr->size(); ++i) {
                const toml::node* e = arr->get(i);
                if (const auto* et = e->as_table(); et != nullptr && known.count(e) != 0) {
                    collect_unknown(*et, path + "[" + std::to_string(i) + "]", known, out);
                }
            }
        }
    }
}

} // namespace

void toml_document::finish() const
{
    std::vector<unknown_key> unknown;
    collect_unknown(state_->root, "", state_->known, unknown);
    if (unknown.empty()) {
        return;
    }
    const auto first = std::min_element(unknown.begin(), unknown.end(),
        [](const auto& a, const auto& b) { return a.line < b.line; });
    throw common::config_error(state_->file, first->line, first->path,
        "unknown key (misspelt, or not part of this file's schema)");
}

} // namespace harbour::config
