// `harbour runs --db FILE [--json]`: the runs of a log database, as a table or as JSON.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/logstore/reader.hpp"

#include <cxxopts.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>

namespace {

constexpr double deg_per_rad = 180.0 / std::numbers::pi;

nlohmann::ordered_json optional_number(const std::optional<double>& v)
{
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json run_to_json(const harbour::logstore::run_info& r)
{
    nlohmann::ordered_json j;
    j["run_id"] = r.run_id;
    j["vessel_id"] = r.vessel_id;
    j["condition"] = r.condition;
    j["initial"] = {{"x", r.x0}, {"y", r.y0}, {"psi_deg", r.psi0 * deg_per_rad}, {"u", r.u0},
        {"v", r.v0}, {"r_deg_s", r.r0 * deg_per_rad}};
    if (r.goal_x && r.goal_y && r.goal_psi) {
        j["goal"] = {{"x", *r.goal_x}, {"y", *r.goal_y}, {"psi_deg", *r.goal_psi * deg_per_rad},
            {"tolerance", optional_number(r.tolerance)}};
    } else {
        j["goal"] = nullptr;
    }
    j["commander"] = r.commander;
    j["mode"] = r.mode;
    j["seed"] = r.seed;
    j["dt"] = r.dt;
    j["substeps"] = r.substeps;
    j["outcome"] = r.outcome ? nlohmann::ordered_json(*r.outcome) : nlohmann::ordered_json(nullptr);
    j["time_s"] = optional_number(r.time_s);
    j["steps"] = r.steps ? nlohmann::ordered_json(*r.steps) : nlohmann::ordered_json(nullptr);
    j["reason"] = r.reason ? nlohmann::ordered_json(*r.reason) : nlohmann::ordered_json(nullptr);
    j["origin"] = r.origin ? nlohmann::ordered_json(*r.origin) : nlohmann::ordered_json(nullptr);
    j["gaps"] = r.gaps;
    // Decided by the logger once the run ended (docs/logging.md); null while not decided.
    j["complete"]
        = r.complete ? nlohmann::ordered_json(*r.complete) : nlohmann::ordered_json(nullptr);
    j["complete_detail"] = r.complete_detail ? nlohmann::ordered_json(*r.complete_detail)
                                             : nlohmann::ordered_json(nullptr);
    // Where the run's states came from; null before any state, or in a log older than v3.
    j["source"] = r.source ? nlohmann::ordered_json(*r.source) : nlohmann::ordered_json(nullptr);
    return j;
}

std::string fixed_or_dash(const std::optional<double>& v)
{
    if (!v) {
        return "-";
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", *v);
    return buf;
}

void print_table(const std::vector<harbour::logstore::run_info>& runs)
{
    // source last: scripts that read the older columns by position keep working.
    std::printf("%6s  %-8s %-6s %8s %8s %9s  %-10s %-8s %8s %7s %5s %8s  %s\n", "run", "vessel",
        "cond", "x0_m", "y0_m", "psi0_deg", "commander", "outcome", "time_s", "steps", "gaps",
        "complete", "source");
    for (const auto& r : runs) {
        const std::string steps = r.steps ? std::to_string(*r.steps) : "-";
        const char* complete = !r.complete ? "-" : *r.complete ? "yes" : "no";
        // A live run has no condition or commander of its own: its mode says what it is.
        const std::string cond = r.condition.empty() ? r.mode.empty() ? "-" : r.mode : r.condition;
        const std::string commander = r.commander.empty() ? "-" : r.commander;
        std::printf("%6lld  %-8s %-6s %8.2f %8.2f %9.2f  %-10s %-8s %8s %7s %5lld %8s  %s\n",
            static_cast<long long>(r.run_id), r.vessel_id.c_str(), cond.c_str(), r.x0, r.y0,
            r.psi0 * deg_per_rad, commander.c_str(), r.outcome.value_or("-").c_str(),
            fixed_or_dash(r.time_s).c_str(), steps.c_str(), static_cast<long long>(r.gaps),
            complete, r.source.value_or("-").c_str());
    }
}

int run_runs(int argc, char** argv)
{
    cxxopts::Options opts(argv[0], "List the runs of a harbour log database.");
    opts.add_options()("db", "log database (SQLite file written by harbour-logger)",
        cxxopts::value<std::string>())("json", "print a JSON array of runs instead of a table")(
        "h,help", "this help");
    const auto parsed = harbour::cli::parse_or_help(opts, argc, argv,
        "JSON fields: run_id, vessel_id, condition, initial "
        "{x, y (m), psi_deg, u, v (m/s), r_deg_s}, goal, commander, "
        "mode, seed, dt (s), substeps, outcome (DOCKED | TIMEOUT | "
        "ABORTED | FAULT | STOPPED | null while running), time_s, "
        "steps, reason, origin, gaps, complete (true: every sample the run "
        "must have is logged, false: something is missing, null: not decided), "
        "complete_detail (what is missing), source (simulation | gnss | "
        "replay | mixed | null). Live runs (mode live) have run ids from "
        "4294967296 on; a vessel's true state beside a navigation feed is "
        "vessel <vessel>.truth (docs/logging.md).\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& args = *parsed;
    if (!args.count("db")) {
        throw harbour::common::input_error("--db FILE is required");
    }
    const harbour::logstore::reader log(args["db"].as<std::string>());
    const auto runs = log.runs();
    if (args.count("json")) {
        nlohmann::ordered_json out = nlohmann::ordered_json::array();
        for (const auto& r : runs) {
            out.push_back(run_to_json(r));
        }
        std::cout << out.dump(2) << '\n';
    } else {
        print_table(runs);
    }
    return harbour::common::exit_ok;
}

const harbour::cli::registrar reg(
    "runs", "list the runs of a log database (table or --json)", run_runs);

} // namespace
