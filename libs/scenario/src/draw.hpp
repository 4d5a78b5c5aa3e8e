#pragma once
// What the draws of starts.cpp and berths.cpp share: a platform-independent uniform draw, its
// mapping onto a range, the range check, and the unsigned integers of the CLI specs.

#include "harbour/scenario/starts.hpp"

#include <cstdint>
#include <random>
#include <string>
#include <string_view>

namespace harbour::scenario::detail {

// The unsigned integer spelt by all of `text` (digits only: no sign, no blanks), if any.
bool parse_unsigned(std::string_view text, std::uint64_t& out);

// The top 53 bits of one 64-bit draw as k · 2^−53, k in [0, 2^53): every double in [0, 1) on
// that grid, exactly, with no library distribution (whose algorithm each library chooses).
double unit_interval(std::mt19937_64& g);

// r in [0, 1) onto [min, max], the same bits on every platform (draw.cpp says how).
double in_range(const range& g, double r);

// Throws common::domain_error "BOX: WHAT: expected finite min <= max, got [..]" unless `g` is a
// finite interval.
void check_range(const range& g, const char* box, const char* what);

} // namespace harbour::scenario::detail
