// `harbour dashboard`: a quick look in the browser. Starts the plant, the wave provider, the
// logger, the ANN controller and the pilot in shadow (they answer every state on the shadow topic
// without commanding) and the dashboard, all in real time on a private DDS domain over loopback,
// and prints the page's URL once the dashboard listens. Runs are started from the page. Ctrl-C
// (or SIGTERM) stops them all; when one of them exits by itself the others are stopped too.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/common/signals.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/launch/process.hpp"

#include <cxxopts.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

using harbour::launch::process_spec;

int run_dashboard(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "Start a plant, wave provider, logger, the ANN controller and the pilot in shadow and "
        "the dashboard, in real time on a private DDS domain, and print the page's URL. "
        "Ctrl-C stops them all.");
    opts.add_options()("db", "SQLite log the runs go to (and the page's runs table reads)",
        cxxopts::value<std::string>()->default_value("harbour-dashboard.db"))("http",
        "ADDR:PORT the page is served on (loopback unless another address is given; port 0: "
        "any free one)",
        cxxopts::value<std::string>()->default_value("127.0.0.1:8080"))("model",
        "ANN model file for the controller in shadow (`harbour train --out`); without one it "
        "waits for a ModelUpdate",
        cxxopts::value<std::string>())(
        "config", "ship file (default: the reference boat)", cxxopts::value<std::string>())(
        "vessel", "vessel id", cxxopts::value<std::string>()->default_value("boat1"))(
        "domain", "DDS domain id 0..232 (default: 110 + pid % 100)", cxxopts::value<std::string>())(
        "no-pilot", "leave the pilot out (no pilot prediction, no Pilot take-over)")("log-level",
        "the children's log level: debug, info, warn, error",
        cxxopts::value<std::string>()->default_value("info"))("grace",
        "seconds between SIGTERM and SIGKILL when stopping (s, default 3)",
        cxxopts::value<std::string>())("h,help", "this help");
    harbour::cli::add_security_flag(opts);
    const auto parsed = harbour::cli::parse_or_help(opts, argc, argv,
        "Open the printed URL in a browser; start a run from the page (docs/dashboard.md).\n"
        "Exit status: 0 after Ctrl-C, 1 when a process failed, 2 for bad flags.\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& args = *parsed;
    const std::string bin = harbour::cli::executable_dir();
    const int domain = args.count("domain") ? static_cast<int>(harbour::common::parse_integer(
                           harbour::cli::single_flag(args, "domain"), "--domain", 0, 232))
                                            : 110 + static_cast<int>(::getpid() % 100);
    const std::string db = harbour::cli::single_flag(args, "db");
    if (db.empty()) {
        throw harbour::common::input_error("--db: a file name is required");
    }
    const std::string http = harbour::cli::single_flag(args, "http");
    const std::string level = harbour::cli::single_flag(args, "log-level");
    const double grace_s = harbour::cli::number_flag(args, "grace", 3.0);
    if (!(grace_s >= 0.0 && grace_s <= 600.0)) {
        throw harbour::common::input_error("--grace: must be in [0, 600] s");
    }
    std::string model;
    if (args.count("model")) {
        model = harbour::cli::single_flag(args, "model");
        if (!std::filesystem::is_regular_file(model)) {
            throw harbour::common::input_error("--model: no file '" + model + "'");
        }
        model = std::filesystem::absolute(model).string();
    }
    std::string ship;
    if (args.count("config")) {
        ship = harbour::cli::single_flag(args, "config");
        harbour::config::load_ship_file(ship); // a bad ship file is refused before any start
        ship = std::filesystem::absolute(ship).string();
    }
    const std::string vessel = harbour::cli::single_flag(args, "vessel");
    // --security: every child joins as its own role (the dashboard as dashboard, which may
    // command: docs/security.md).
    const std::string security = harbour::cli::read_security_flag(args);
    const std::string uri
        = "file://" + harbour::config::find_share_file("dds/cyclonedds-loopback.xml", bin);

    auto common = [&](std::vector<std::string> extra) {
        std::vector<std::string> a
            = {"--domain", std::to_string(domain), "--log-level", level, "--vessel", vessel};
        if (!ship.empty()) {
            a.insert(a.end(), {"--config", ship});
        }
        if (!security.empty()) {
            a.insert(a.end(), {"--security", security});
        }
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    };
    auto spec = [&](std::string name, const std::string& exe, std::vector<std::string> a) {
        process_spec p;
        p.name = std::move(name);
        p.executable = bin + "/" + exe;
        p.args = std::move(a);
        p.env = {{"CYCLONEDDS_URI", uri}};
        return p;
    };
    std::vector<process_spec> specs;
    specs.push_back(spec("logger", "harbour-logger", common({"--db", db})));
    specs.push_back(spec("plant", "harbour-plant", common({})));
    specs.push_back(spec("wave", "harbour-wave", common({})));
    std::vector<std::string> ctl = {"--shadow"};
    if (!model.empty()) {
        ctl.insert(ctl.end(), {"--model", model});
    }
    specs.push_back(spec("controller", "harbour-controller", common(ctl)));
    if (!args.count("no-pilot")) {
        specs.push_back(spec("pilot", "harbour-pilot", common({"--shadow"})));
    }
    specs.push_back(spec("dashboard", "harbour-dashboard", common({"--http", http, "--db", db})));

    harbour::common::shutdown_signals signals;
    // The children's lines go to stderr; stdout gets the URL line alone, for scripts. The URL is
    // taken from the dashboard's start-up line, which knows the port it really listens on.
    std::mutex out_mutex;
    bool url_printed = false;
    auto sink = [&](const std::string& name, bool, const std::string& line) {
        std::lock_guard lock(out_mutex);
        const std::string text = "[" + name + "] " + line + "\n";
        std::fwrite(text.data(), 1, text.size(), stderr);
        const auto at = line.find("http://");
        if (name == "dashboard" && !url_printed && at != std::string::npos) {
            const auto end = line.find(' ', at);
            std::printf("harbour dashboard: open %s (domain %d, log %s); Ctrl-C stops\n",
                line.substr(at, end == std::string::npos ? std::string::npos : end - at).c_str(),
                domain, db.c_str());
            std::fflush(stdout);
            url_printed = true;
        }
    };
    harbour::launch::process_group group;
    for (const auto& p : specs) {
        auto& child = group.start(p, sink);
        std::fprintf(stderr, "[dashboard-cli] started %s (pid %d)\n", p.name.c_str(), child.pid());
    }
    int status = harbour::common::exit_ok;
    auto* dead = group.wait_any(std::chrono::nanoseconds::max(), signals.wake_fd());
    if (dead != nullptr && !harbour::common::shutdown_signals::requested()) {
        const auto st = *dead->exit_status();
        std::fprintf(stderr, "[dashboard-cli] %s exited (%s): stopping the others\n",
            dead->name().c_str(), st.describe().c_str());
        status = harbour::common::exit_failure;
    }
    group.stop_all(std::chrono::milliseconds(static_cast<long>(grace_s * 1000.0)));
    for (auto& c : group.children()) {
        std::fprintf(stderr, "[dashboard-cli] %s: %s\n", c->name().c_str(),
            c->exit_status()->describe().c_str());
    }
    return status;
}

const harbour::cli::registrar reg("dashboard",
    "a quick look in the browser: plant, logger, shadows and the dashboard in real time",
    run_dashboard);

} // namespace
