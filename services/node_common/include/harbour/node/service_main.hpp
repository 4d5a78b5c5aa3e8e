#pragma once
// The small main every harbour service has (docs/architecture.md, "How to add a process"): parse
// flags into a config struct, set up spdlog, build the node, run it, map failures to exit statuses:
//   bad flag or file (common::input_error, cxxopts errors) → one line "<prog>: <message>", exit 2
//   any other exception                                   → "<prog>: <message>", exit 1
//   SIGINT/SIGTERM                                        → the node returns, exit 0

#include "harbour/dynamics/ship.hpp"

#include <cxxopts.hpp>

#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace harbour::node {

struct common_flags {
    int domain = 0; // DDS domain id [0, 232]
    std::string vessel; // only this vessel id; empty: every vessel
    std::string config; // ship file (TOML); empty: the built-in paper boat
    std::string log_level; // trace, debug, info, warn, error, critical, off
    std::string security_dir; // --security DIR (harbour security init); empty: no DDS-Security
    std::string security_role; // --security-role ROLE; empty: the process's own role
};

// The Cyclone configuration a service's participant uses: "" (CYCLONEDDS_URI as it is) without
// --security; with it, CYCLONEDDS_URI (or the shipped loopback file when unset) followed by the
// DDS-Security fragment of --security-role, else `own_role`. Throws common::input_error (missing
// files, expired permissions, unknown role).
std::string dds_config(const common_flags& flags, std::string_view own_role);
// The same for a process that is no service (the CLI's client, the trainer).
std::string dds_config(const std::string& security_dir, std::string_view role);

// Adds --domain, --vessel, --config, --log-level and --help.
void add_common_flags(cxxopts::Options& options);

// Reads them back, checked. Throws common::input_error naming the flag.
common_flags read_common_flags(const cxxopts::ParseResult& result);

// Parses argv. With --help: prints the help and returns nullopt (the caller exits 0). An
// argument that no flag takes: common::input_error. cxxopts' own errors propagate (exit 2 via
// guarded_main).
std::optional<cxxopts::ParseResult> parse_flags(cxxopts::Options& options, int argc, char** argv);

// Adds --name NAME (the node's name: the origin of its RunEvents, and for a commander the name
// RunControl.commander is matched against), with `help` and a default.
void add_name_flag(cxxopts::Options& options, const std::string& help, const std::string& name);
// Reads it back: 1..31 characters (IDL string<31>), else common::input_error.
std::string read_name_flag(const cxxopts::ParseResult& result);

// Adds --dispatch listener|waitset (where a node handles its hot-path samples: on Cyclone's
// receive thread, or on its own loop thread after a waitset wake).
void add_dispatch_flag(cxxopts::Options& options);
// Adds --stale-after S (a commander: a ShipState older than S seconds by its measurement time is
// no state: rpm 0, rudder held) and reads it, checked to (0, 3600].
void add_stale_after_flag(cxxopts::Options& options);
double read_stale_after(const cxxopts::ParseResult& result);
// True for "listener" (the default). Throws common::input_error for anything else.
bool read_dispatch_listener(const cxxopts::ParseResult& result);

// The process's default spdlog logger: stderr, "[time] [name] [level] message", `level`.
// Warnings and errors are flushed at once (a killed process still shows them).
void setup_logging(const std::string& name, const std::string& level);

// Ship parameters from a ship file, or the defaults (the paper's boat) for an empty path.
// Throws common::config_error / input_error.
dynamics::ship_params load_ship(const std::string& path);

// Runs body() and maps its exceptions to exit statuses as described above.
int guarded_main(const char* prog, const std::function<int()>& body);

} // namespace harbour::node
