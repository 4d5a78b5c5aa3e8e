// `harbour up FILE`: starts the processes of a launch file (deploy/launch/*.toml) in the
// foreground with "[name] " prefixed output; Ctrl-C (or SIGTERM) stops them all. When one of
// them exits by itself the others are stopped too, since the system is incomplete without it.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/signals.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/launch/launch_file.hpp"
#include "harbour/launch/process.hpp"

#include <cxxopts.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace {

std::string command_line(const harbour::launch::process_spec& p)
{
    std::string s;
    for (const auto& [k, v] : p.env) {
        s += k + "=" + v + " ";
    }
    // As a shell would run it: nice and taskset stand for the spec's priority and CPUs.
    if (p.nice != 0) {
        s += "nice -n " + std::to_string(p.nice) + " ";
    }
    if (!p.cpus.empty()) {
        s += "taskset -c ";
        for (std::size_t i = 0; i < p.cpus.size(); ++i) {
            if (i != 0) {
                s += ',';
            }
            s += std::to_string(p.cpus[i]);
        }
        s += ' ';
    }
    s += p.executable;
    for (const auto& a : p.args) {
        s += " " + a;
    }
    return s;
}

// A path as given; a bare name that is no file here ("calm", "dashboard.toml") is one of the
// shipped launch files, launch/<name>[.toml] in the share directory.
std::string resolve_launch_file(const std::string& given)
{
    namespace fs = std::filesystem;
    if (fs::exists(given) || given.find('/') != std::string::npos) {
        return given;
    }
    const std::string name = given.size() > 5 && given.ends_with(".toml") ? given : given + ".toml";
    try {
        return harbour::config::find_share_file("launch/" + name, harbour::cli::executable_dir());
    } catch (const harbour::common::input_error&) {
        return given; // the loader then says the file cannot be opened
    }
}

int run_up(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "Start the processes of a launch file in the foreground; "
        "Ctrl-C stops them all.");
    opts.positional_help("FILE");
    opts.add_options()("file",
        "launch file (deploy/launch/*.toml), or the name of a shipped one (calm, waves, gnss, hil, "
        "dashboard)",
        cxxopts::value<std::string>())("print", "print each process's command line and exit")(
        "grace", "seconds between SIGTERM and SIGKILL when stopping (s)",
        cxxopts::value<double>()->default_value("3"))("h,help", "this help");
    harbour::cli::add_security_flag(opts);
    opts.parse_positional({"file"});
    const auto parsed = harbour::cli::parse_or_help(
        opts, argc, argv, "Launch file format: see deploy/launch/calm.toml.\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& args = *parsed;
    if (!args.count("file")) {
        throw harbour::common::input_error("a launch FILE is required (e.g. deploy/launch/"
                                           "calm.toml)");
    }
    const double grace_s = args["grace"].as<double>();
    if (!(grace_s >= 0.0 && grace_s <= 600.0)) {
        throw harbour::common::input_error("--grace: must be in [0, 600] s");
    }
    const auto grace = std::chrono::milliseconds(static_cast<long>(grace_s * 1000.0));
    auto file = harbour::launch::load_launch_file(
        resolve_launch_file(args["file"].as<std::string>()), harbour::cli::executable_dir());
    // --security: every harbour service joins as its own role (its --security flag).
    if (const auto dir = harbour::cli::read_security_flag(args); !dir.empty()) {
        for (auto& p : file.processes) {
            const auto base = std::filesystem::path(p.executable).filename().string();
            if (base.rfind("harbour-", 0) == 0) {
                p.args.insert(p.args.end(), {"--security", dir});
            }
        }
    }
    if (args.count("print")) {
        for (const auto& p : file.processes) {
            std::cout << "[" << p.name << "] " << command_line(p) << '\n';
        }
        return harbour::common::exit_ok;
    }

    harbour::common::shutdown_signals signals;
    harbour::launch::process_group group;
    for (const auto& p : file.processes) {
        auto& child = group.start(p);
        std::fprintf(stderr, "[up] started %s (pid %d)\n", p.name.c_str(), child.pid());
    }
    int status = harbour::common::exit_ok;
    // Sleeps until a child exits or a signal makes wake_fd() readable, whichever comes first;
    // when both have, the signal decides (stopping on request is a success).
    auto* dead = group.wait_any(std::chrono::nanoseconds::max(), signals.wake_fd());
    if (dead != nullptr && !harbour::common::shutdown_signals::requested()) {
        const auto st = *dead->exit_status();
        std::fprintf(stderr, "[up] %s exited (%s): stopping the others\n", dead->name().c_str(),
            st.describe().c_str());
        status = st.success() ? harbour::common::exit_ok : harbour::common::exit_failure;
    }
    if (harbour::common::shutdown_signals::requested()) {
        std::fprintf(stderr, "[up] signal %d: stopping %zu processes\n",
            harbour::common::shutdown_signals::signal_number(), group.children().size());
    }
    group.stop_all(grace);
    for (auto& c : group.children()) {
        std::fprintf(
            stderr, "[up] %s: %s\n", c->name().c_str(), c->exit_status()->describe().c_str());
    }
    return status;
}

const harbour::cli::registrar reg(
    "up", "run the processes of a launch file (Ctrl-C stops all)", run_up);

} // namespace
