#pragma once
// Parsing numbers a user typed (flags, CSV cells) with errors that name where they came from.
// Every function throws common::input_error with a one-line message that starts with `what`
// (a flag such as "--initial", or "commands.csv:4: rpm"), so the CLI can print it as is.
// Non-finite values (nan, inf) are refused: a NaN must never reach a model.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::common {

// One finite decimal number, surrounding blanks allowed ("  1.5e3 "). Throws input_error.
double parse_number(std::string_view text, std::string_view what);

// One integer in [min, max]. Throws input_error.
long long parse_integer(std::string_view text, std::string_view what, long long min, long long max);

// A comma-separated list of finite numbers ("0,0,90" or "10, -5, 45, 1.0, 0, 0") whose count
// is one of `allowed_counts` (e.g. {3, 6}). `shape` describes the fields for the message, e.g.
// "X,Y,PSI_DEG[,U,V,R_DEG_S]". Throws input_error naming `what`, the field number and the text.
std::vector<double> parse_number_list(std::string_view text, std::string_view what,
    const std::vector<std::size_t>& allowed_counts, std::string_view shape);

// Splits on `sep` without dropping empty fields ("a,,b" → {"a", "", "b"}).
std::vector<std::string_view> split(std::string_view text, char sep);

// Removes leading and trailing blanks (space, tab, CR, LF).
std::string_view trim(std::string_view text);

} // namespace harbour::common
