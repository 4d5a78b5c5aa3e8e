#pragma once
// Flag handling every `harbour` subcommand shares (cxxopts underneath).

#include <cxxopts.hpp>

#include <optional>
#include <string>

namespace harbour::cli {

// Parses argv. A cxxopts error or an argument no flag takes: common::input_error (exit 2, one
// line). --help: prints the help, then `epilogue` (more text: formats, exit statuses), and
// returns nullopt, after which the subcommand exits 0.
std::optional<cxxopts::ParseResult> parse_or_help(
    cxxopts::Options& opts, int argc, char** argv, const std::string& epilogue = "");

// A flag's string value, refusing repeats (cxxopts would silently keep the last one).
std::string single_flag(const cxxopts::ParseResult& r, const std::string& name);

// A number flag (common::parse_number, refusing repeats), or `fallback` when absent.
double number_flag(const cxxopts::ParseResult& r, const std::string& name, double fallback);

// --pin auto|off: the CPU placement of a co-simulation's children (launch::place_cosim).
void add_pin_flag(cxxopts::Options& opts);
// Reads it back, checked (common::input_error naming --pin).
std::string read_pin_flag(const cxxopts::ParseResult& r);

} // namespace harbour::cli
