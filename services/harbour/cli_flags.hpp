#pragma once
// Flag handling every `harbour` subcommand shares (cxxopts underneath).

#include <cxxopts.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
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

// --security DIR: DDS-Security from the directory `harbour security init` made. Read back as an
// absolute path ("" when absent), checked: the directory holds the operator's identity and its
// permissions are valid (common::input_error otherwise), before any process starts.
void add_security_flag(cxxopts::Options& opts);
std::string read_security_flag(const cxxopts::ParseResult& r);

// Where a subcommand writes its table: "-" is standard output (never closed), else the file,
// created or truncated. Throws common::input_error "--FLAG: cannot open 'PATH' for writing:
// REASON" before anything is written.
struct file_closer {
    void operator()(std::FILE* f) const;
};
using output_file = std::unique_ptr<std::FILE, file_closer>;
output_file open_output(const std::string& path, const std::string& flag);
// Flushes `out` and throws std::runtime_error naming `path` if any write to it failed.
void finish_output(std::FILE* out, const std::string& path);

// The log a command writes its runs to: `given`, or (empty) a file in a temporary directory of its
// own, removed with this object.
class scratch_log {
public:
    scratch_log(std::string given, const std::string& command);
    ~scratch_log();
    scratch_log(const scratch_log&) = delete;
    scratch_log& operator=(const scratch_log&) = delete;
    const std::string& path() const { return path_; }

private:
    std::string path_;
    std::filesystem::path tmp_dir_;
};

} // namespace harbour::cli
