#include "harbour/common/parse.hpp"

#include "harbour/common/error.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

namespace harbour::common {

namespace {

std::string quoted(std::string_view text)
{
    return "'" + std::string(text) + "'";
}

std::string with(std::string_view what, const std::string& problem)
{
    std::string msg(what);
    msg.append(": ").append(problem);
    return msg;
}

} // namespace

std::string_view trim(std::string_view text)
{
    const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
    while (!text.empty() && blank(text.front())) {
        text.remove_prefix(1);
    }
    while (!text.empty() && blank(text.back())) {
        text.remove_suffix(1);
    }
    return text;
}

std::vector<std::string_view> split(std::string_view text, char sep)
{
    std::vector<std::string_view> out;
    std::size_t start = 0;
    for (;;) {
        const std::size_t at = text.find(sep, start);
        if (at == std::string_view::npos) {
            out.push_back(text.substr(start));
            return out;
        }
        out.push_back(text.substr(start, at - start));
        start = at + 1;
    }
}

double parse_number(std::string_view text, std::string_view what)
{
    std::string_view t = trim(text);
    if (t.empty()) {
        throw input_error(with(what, "expected a number, got nothing"));
    }
    // from_chars refuses a leading '+', which users do type ("+20").
    std::string_view digits = t;
    if (digits.front() == '+') {
        digits.remove_prefix(1);
    }
    double value = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec == std::errc::result_out_of_range) {
        throw input_error(with(what, "number out of range: " + quoted(t)));
    }
    if (ec != std::errc() || end != digits.data() + digits.size()) {
        throw input_error(with(what, "expected a number, got " + quoted(t)));
    }
    if (!std::isfinite(value)) {
        throw input_error(with(what, "must be a finite number, got " + quoted(t)));
    }
    return value;
}

long long parse_integer(std::string_view text, std::string_view what, long long min, long long max)
{
    std::string_view t = trim(text);
    std::string_view digits = t;
    if (!digits.empty() && digits.front() == '+') {
        digits.remove_prefix(1);
    }
    long long value = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (t.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
        throw input_error(with(what, "expected an integer, got " + quoted(t)));
    }
    if (value < min || value > max) {
        throw input_error(with(what,
            "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got "
                + quoted(t)));
    }
    return value;
}

std::vector<double> parse_number_list(std::string_view text, std::string_view what,
    const std::vector<std::size_t>& allowed_counts, std::string_view shape)
{
    const auto fields = split(trim(text), ',');
    bool count_ok = false;
    for (std::size_t n : allowed_counts) {
        count_ok = count_ok || n == fields.size();
    }
    if (!count_ok) {
        std::string counts;
        for (std::size_t i = 0; i < allowed_counts.size(); ++i) {
            counts += (i == 0 ? "" : (i + 1 == allowed_counts.size() ? " or " : ", "))
                + std::to_string(allowed_counts[i]);
        }
        throw input_error(with(what,
            "expected " + counts + " comma-separated numbers " + std::string(shape) + ", got "
                + std::to_string(fields.size()) + " in " + quoted(trim(text))));
    }
    std::vector<double> out;
    out.reserve(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
        std::string where(what);
        where.append(" field ").append(std::to_string(i + 1));
        out.push_back(parse_number(fields[i], where));
    }
    return out;
}

} // namespace harbour::common
