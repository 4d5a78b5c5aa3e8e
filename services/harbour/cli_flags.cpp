#include "cli_flags.hpp"

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/launch/placement.hpp"
#include "harbour/security/security.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace harbour::cli {

std::optional<cxxopts::ParseResult> parse_or_help(
    cxxopts::Options& opts, int argc, char** argv, const std::string& epilogue)
{
    std::optional<cxxopts::ParseResult> r;
    try {
        r = opts.parse(argc, argv);
    } catch (const cxxopts::exceptions::exception& e) {
        throw common::input_error(std::string(e.what()) + " (see --help)");
    }
    if (r->count("help") != 0) {
        std::cout << opts.help() << epilogue;
        return std::nullopt;
    }
    if (!r->unmatched().empty()) {
        throw common::input_error(
            "unexpected argument '" + r->unmatched().front() + "' (see --help)");
    }
    return r;
}

std::string single_flag(const cxxopts::ParseResult& r, const std::string& name)
{
    if (r.count(name) > 1) {
        throw common::input_error(
            "--" + name + " given " + std::to_string(r.count(name)) + " times; give it once");
    }
    return r[name].as<std::string>();
}

double number_flag(const cxxopts::ParseResult& r, const std::string& name, double fallback)
{
    return r.count(name) != 0 ? common::parse_number(single_flag(r, name), "--" + name) : fallback;
}

void add_pin_flag(cxxopts::Options& opts)
{
    opts.add_options()("pin",
        "CPU placement of the children: auto (pin the plant with the process it waits on when "
        "exactly 2 CPUs are ours) or off",
        cxxopts::value<std::string>()->default_value("auto"));
}

std::string read_pin_flag(const cxxopts::ParseResult& r)
{
    auto pin = single_flag(r, "pin");
    (void)launch::place_cosim(pin, false, {}); // checks the value before anything starts
    return pin;
}

void file_closer::operator()(std::FILE* f) const
{
    if (f != nullptr && f != stdout) {
        std::fclose(f);
    }
}

output_file open_output(const std::string& path, const std::string& flag)
{
    if (path == "-") {
        return output_file(stdout);
    }
    output_file f(std::fopen(path.c_str(), "w"));
    if (!f) {
        throw common::input_error(
            "--" + flag + ": cannot open '" + path + "' for writing: " + std::strerror(errno));
    }
    return f;
}

void finish_output(std::FILE* out, const std::string& path)
{
    if (std::fflush(out) != 0 || std::ferror(out) != 0) {
        throw std::runtime_error("writing '" + path + "' failed: " + std::strerror(errno));
    }
}

void add_security_flag(cxxopts::Options& opts)
{
    opts.add_options("security")("security",
        "DIR: every process joins with DDS-Security as its role, from the directory `harbour "
        "security init` made (docs/security.md); default $HARBOUR_SECURITY",
        cxxopts::value<std::string>());
}

std::string read_security_flag(const cxxopts::ParseResult& r)
{
    std::string given;
    if (r.count("security")) {
        given = single_flag(r, "security");
    } else if (const char* env = std::getenv("HARBOUR_SECURITY"); env != nullptr && *env != '\0') {
        given = env; // a deployment's setting, as the services read it
    } else {
        return {};
    }
    const std::string dir = std::filesystem::absolute(given).string();
    security::cyclone_fragment(dir, "operator"); // throws naming what is wrong
    return dir;
}

scratch_log::scratch_log(std::string given, const std::string& command)
    : path_(std::move(given))
{
    if (path_.empty()) {
        tmp_dir_ = std::filesystem::temp_directory_path()
            / ("harbour-" + command + "-" + std::to_string(::getpid()));
        std::filesystem::create_directories(tmp_dir_);
        path_ = (tmp_dir_ / (command + ".db")).string();
    }
}

scratch_log::~scratch_log()
{
    std::error_code ec;
    if (!tmp_dir_.empty()) {
        std::filesystem::remove_all(tmp_dir_, ec);
    }
}

} // namespace harbour::cli
