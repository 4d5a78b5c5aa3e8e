#include "harbour/node/service_main.hpp"

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/common/version.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/security/security.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <unistd.h>

namespace harbour::node {

void add_common_flags(cxxopts::Options& options)
{
    options.add_options()("domain", "DDS domain id, 0..232 (Cyclone config from CYCLONEDDS_URI)",
        cxxopts::value<std::string>()->default_value("0"))("vessel",
        "serve only this vessel id (default: every vessel)",
        cxxopts::value<std::string>()->default_value(""))("config",
        "ship file, TOML (default: the built-in 9.45 m boat of the paper)",
        cxxopts::value<std::string>()->default_value(""))("log-level",
        "trace, debug, info, warn, error, critical or off",
        cxxopts::value<std::string>()->default_value("info"))("h,help", "print this help and exit")(
        "version", "print the version and exit");
    options.add_options("security")("security",
        "DIR: join with DDS-Security as this process's role, from the directory `harbour "
        "security init` made (docs/security.md); default $HARBOUR_SECURITY",
        cxxopts::value<std::string>()->default_value(""))("security-role",
        "ROLE: with --security, join as another role (plant, nav, wave, controller, pilot, "
        "logger, dashboard, trainer, operator)",
        cxxopts::value<std::string>()->default_value(""));
}

common_flags read_common_flags(const cxxopts::ParseResult& result)
{
    common_flags f;
    f.domain = static_cast<int>(
        common::parse_integer(result["domain"].as<std::string>(), "--domain", 0, 232));
    f.vessel = result["vessel"].as<std::string>();
    if (f.vessel.size() > 31) {
        throw common::input_error("--vessel: '" + f.vessel + "' is longer than 31 characters");
    }
    f.config = result["config"].as<std::string>();
    f.log_level = result["log-level"].as<std::string>();
    f.security_dir = result["security"].as<std::string>();
    // A deployment (compose) sets it once for every service instead of a flag per command.
    if (const char* env = std::getenv("HARBOUR_SECURITY");
        f.security_dir.empty() && env != nullptr && *env != '\0') {
        f.security_dir = env;
    }
    f.security_role = result["security-role"].as<std::string>();
    if (!f.security_role.empty() && f.security_dir.empty()) {
        throw common::input_error("--security-role: only with --security DIR");
    }
    static const char* levels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};
    bool known = false;
    for (const char* l : levels) {
        known |= f.log_level == l;
    }
    if (!known) {
        throw common::input_error("--log-level: '" + f.log_level
            + "' is not one of trace, debug, info, warn, error, critical, "
              "off");
    }
    return f;
}

void add_dispatch_flag(cxxopts::Options& options)
{
    options.add_options()("dispatch",
        "listener: handle each answer on Cyclone's receive thread (fastest); waitset: on the "
        "node's own loop thread",
        cxxopts::value<std::string>()->default_value("listener"));
}

std::optional<cxxopts::ParseResult> parse_flags(cxxopts::Options& options, int argc, char** argv)
{
    auto result = options.parse(argc, argv);
    if (result.count("help") != 0) {
        std::printf("%s\n", options.help().c_str());
        return std::nullopt;
    }
    if (result.count("version") != 0) {
        std::printf("%s %s\n", options.program().c_str(), common::version);
        return std::nullopt;
    }
    if (!result.unmatched().empty()) {
        throw common::input_error("unexpected argument '" + result.unmatched().front() + "'");
    }
    return result;
}

void add_name_flag(cxxopts::Options& options, const std::string& help, const std::string& name)
{
    options.add_options()("name", help, cxxopts::value<std::string>()->default_value(name));
}

std::string read_name_flag(const cxxopts::ParseResult& result)
{
    auto name = result["name"].as<std::string>();
    if (name.empty() || name.size() > 31) {
        throw common::input_error("--name: must be 1..31 characters");
    }
    return name;
}

void add_stale_after_flag(cxxopts::Options& options)
{
    options.add_options()("stale-after",
        "a ShipState older than this many seconds by its measurement time is not steered on: "
        "rpm 0, rudder held (any mode; lockstep states have no measurement time). A little more "
        "than the slowest input's period: 0.3 suits a 10 Hz feed, a 1 Hz receiver needs 1.2",
        cxxopts::value<std::string>()->default_value("0.3"));
}

double read_stale_after(const cxxopts::ParseResult& result)
{
    const double s = common::parse_number(result["stale-after"].as<std::string>(), "--stale-after");
    if (!(s > 0.0 && s <= 3600.0)) {
        throw common::input_error("--stale-after: must be in (0, 3600] s");
    }
    return s;
}

bool read_dispatch_listener(const cxxopts::ParseResult& result)
{
    const auto d = result["dispatch"].as<std::string>();
    if (d != "listener" && d != "waitset") {
        throw common::input_error("--dispatch: '" + d + "' is not one of listener, waitset");
    }
    return d == "listener";
}

void setup_logging(const std::string& name, const std::string& level)
{
    auto logger = spdlog::stderr_color_mt(name);
    logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
    logger->set_level(spdlog::level::from_str(level));
    logger->flush_on(spdlog::level::warn);
    spdlog::set_default_logger(logger);
}

dynamics::ship_params load_ship(const std::string& path)
{
    if (path.empty()) {
        return dynamics::ship_params{};
    }
    return config::load_ship_file(path);
}

int guarded_main(const char* prog, const std::function<int()>& body)
{
    try {
        return body();
    } catch (const common::input_error& e) {
        std::fprintf(stderr, "%s: %s\n", prog, e.what());
        return common::exit_usage;
    } catch (const cxxopts::exceptions::exception& e) {
        std::fprintf(stderr, "%s: %s\n", prog, e.what());
        return common::exit_usage;
    } catch (const std::exception& e) {
        spdlog::default_logger_raw()->flush();
        std::fprintf(stderr, "%s: %s\n", prog, e.what());
        return common::exit_failure;
    }
}

std::string dds_config(const std::string& security_dir, std::string_view role)
{
    if (security_dir.empty()) {
        return {};
    }
    // Never Cyclone's defaults (every interface, multicast) for a secured process either.
    std::string base;
    if (const char* env = std::getenv("CYCLONEDDS_URI"); env != nullptr && *env != '\0') {
        base = env;
    } else {
        char exe[4096];
        const auto n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
        const std::string dir = n > 0
            ? std::filesystem::path(std::string(exe, static_cast<std::size_t>(n)))
                  .parent_path()
                  .string()
            : std::string(".");
        base = "file://" + config::find_share_file("dds/cyclonedds-loopback.xml", dir);
    }
    return security::participant_config(base, security_dir, role);
}

std::string dds_config(const common_flags& flags, std::string_view own_role)
{
    return dds_config(flags.security_dir,
        flags.security_role.empty() ? own_role : std::string_view(flags.security_role));
}

} // namespace harbour::node
