// `harbour evaluate`: how often a trained network docks, over many held-out scenarios. Draws N
// start states (and with --berths one berth per run) from the scenario's boxes with a seed no
// default training campaign used, flies them with harbour-controller as the commander (plant,
// controller, logger and in waves the wave provider as processes, lockstep, K vessels in
// parallel), and prints docked n/N, the quantiles of docking time and final error, and every
// failure with its initial state and berth (one JSON object with --json). Exit 0 when the
// evaluation ran, whatever the success rate; 2 bad input; 1 when it could not measure the model
// (a child died, runs never flew or were ABORTED by a silent process).

#include "cli_flags.hpp"
#include "command.hpp"
#include "cosim_session.hpp"
#include "evaluation.hpp"
#include "harbour/ann/features.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/scenario/scenario.hpp"

#include <cxxopts.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace cli = harbour::cli;
constexpr double deg = std::numbers::pi / 180.0;

struct evaluate_options {
    std::string model; // absolute
    std::string feature_set; // of the model
    std::string trained_condition; // the model's provenance ("" when it does not say)
    harbour::scenario::condition condition = harbour::scenario::condition::calm;
    harbour::scenario::scenario sc;
    std::size_t count = 0;
    std::uint64_t start_seed = 0;
    std::optional<std::uint64_t> berth_seed;
    int vessels = 4;
    std::string db; // absolute; empty: a temporary log, removed afterwards
    bool json = false;
    int domain = -1;
    std::string config;
    std::string log_level = "warn";
    bool quiet = false;
    std::string pin = "auto";
    double time_limit_s = 0.0;
    double step_timeout_s = 0.0;
    double run_timeout_s = 120.0;
};

const char* const epilogue
    = "Seeds: --starts random:N without SEED draws with the held-out seed, the scenario's [run] "
      "seed + 1000000 (1000001 for the shipped scenarios), never the seed a campaign's "
      "--starts random:N uses by default (the scenario's own). --berths random without SEED "
      "draws with the starts' seed, on a generator stream of its own. The runs' RunControl "
      "seed is the starts' seed too.\n"
      "Berths: without --berths every run goes to the scenario's [berth] within its [tolerance] "
      "fraction of each component (paper: 5 % calm, 10 % waves); with it, berth i is drawn from "
      "[berths] (default x 55..95 m, y 15..55 m, psi -15..45 deg) and docked within an absolute "
      "box, [berths] tolerance_calm / tolerance_waves, by default the box of the scenario's "
      "berth (paper: 3.75 m, 1.75 m, 0.75 deg calm; 7.5 m, 3.5 m, 1.5 deg waves).\n"
      "Output: docked n/N, quantiles (min, p10, p50, p90, max) of the time to DOCKED (docked "
      "runs) and of the final position error sqrt(dx^2 + dy^2) and |dpsi| (every run flown), "
      "and each failure's initial state, berth and outcome. --json: one JSON object, "
      "{docked, total, flown, outcomes, time_s, position_error_m, heading_error_deg, failures "
      "[{run_id, vessel, initial {x, y, psi_deg, u}, berth {x, y, psi_deg}, tolerance, outcome, "
      "reason, time_s, final, error}], runs [every run, the same], model, condition, starts, "
      "berths, ...}.\n"
      "Exit status: 0 the evaluation ran (whatever the success rate), 2 bad input, 1 it could "
      "not measure the model (a child died, runs never flew or were ABORTED), with the reason "
      "on stderr.\n";

evaluate_options parse_options(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "Fly a trained network from N held-out random starts (and berths) and report how often "
        "and how well it docks: plant, controller, logger (and wave provider in waves) as "
        "processes in lockstep, K vessels in parallel.");
    opts.add_options()("model", "model file (JSON, from harbour train)",
        cxxopts::value<std::string>())("condition", "calm or waves",
        cxxopts::value<std::string>()->default_value("calm"))("starts",
        "random:N[:SEED]: N start states from the scenario's [starts] box (default x, y in "
        "[-10, 10] m, psi in [-90, 90] deg, u = 0); SEED default: the held-out seed (below)",
        cxxopts::value<std::string>())("berths",
        "random[:SEED]: berth i of the runs drawn from the scenario's [berths] box, absolute "
        "tolerances (below); SEED default: the starts' seed",
        cxxopts::value<std::string>())("vessels",
        "fly the runs over this many vessels in parallel in one domain (1..64)",
        cxxopts::value<std::string>()->default_value("4"))("db",
        "log database to append the runs to (default: a temporary one, removed)",
        cxxopts::value<std::string>())("json", "print one JSON object instead of the tables")(
        "scenario",
        "scenario file: boxes, berth, tolerances, run settings, waves (default: the paper's "
        "Table 3)",
        cxxopts::value<std::string>())("domain", "DDS domain id 0..232 (default: 110 + pid % 100)",
        cxxopts::value<std::string>())("config", "ship file (TOML) for plant and controller",
        cxxopts::value<std::string>()->default_value(""))("time-limit",
        "sim time after which a run ends TIMEOUT (s; default: the scenario's)",
        cxxopts::value<std::string>())("step-timeout",
        "wall time the plant waits for an answer before ABORTED (s; default: the scenario's)",
        cxxopts::value<std::string>())("run-timeout",
        "wall time allowed per run before the evaluation gives up on it (s)",
        cxxopts::value<std::string>()->default_value("120"))("log-level",
        "children's log level (trace .. off)",
        cxxopts::value<std::string>()->default_value("warn"))(
        "quiet", "do not re-print the children's output")("h,help", "this help");
    cli::add_pin_flag(opts);
    const auto parsed = cli::parse_or_help(opts, argc, argv, epilogue);
    if (!parsed) {
        std::exit(harbour::common::exit_ok);
    }
    const auto& args = *parsed;
    evaluate_options o;
    if (!args.count("model")) {
        throw harbour::common::input_error("--model FILE is required");
    }
    o.model = fs::absolute(cli::single_flag(args, "model")).string();
    const auto cond = cli::single_flag(args, "condition");
    if (cond != "calm" && cond != "waves") {
        throw harbour::common::input_error("--condition: '" + cond + "' is not one of calm, waves");
    }
    o.condition
        = cond == "calm" ? harbour::scenario::condition::calm : harbour::scenario::condition::waves;
    if (!args.count("starts")) {
        throw harbour::common::input_error("--starts random:N[:SEED] is required");
    }
    const auto starts = harbour::scenario::parse_start_spec(cli::single_flag(args, "starts"));
    const std::string scenario_path = args.count("scenario")
        ? cli::single_flag(args, "scenario")
        : harbour::config::find_share_file(
            harbour::scenario::default_scenario_relative, cli::executable_dir());
    o.sc = harbour::scenario::load_scenario(scenario_path);
    o.count = starts.count;
    o.start_seed = starts.seed_given ? starts.seed : cli::held_out_seed(o.sc);
    if (args.count("berths")) {
        const auto b = harbour::scenario::parse_berth_spec(cli::single_flag(args, "berths"));
        o.berth_seed = b.seed_given ? b.seed : o.start_seed;
        // A berth on an axis without tolerances of its own: say so before anything starts.
        (void)cli::drawn_goal(o.sc, o.condition, harbour::scenario::berth{});
    }
    o.vessels = static_cast<int>(
        harbour::common::parse_integer(cli::single_flag(args, "vessels"), "--vessels", 1, 64));
    if (args.count("db")) {
        const auto db = cli::single_flag(args, "db");
        if (db.empty()) {
            throw harbour::common::input_error("--db: give a file name");
        }
        o.db = fs::absolute(db).string();
    }
    o.json = args.count("json") != 0;
    if (args.count("domain")) {
        o.domain = static_cast<int>(
            harbour::common::parse_integer(cli::single_flag(args, "domain"), "--domain", 0, 232));
    }
    o.config = cli::single_flag(args, "config");
    if (!o.config.empty()) {
        o.config = fs::absolute(o.config).string();
        (void)harbour::config::load_ship_file(o.config); // a bad ship file: say so now
    }
    o.time_limit_s = cli::number_flag(args, "time-limit", o.sc.time_limit_s);
    if (!(o.time_limit_s > 0.0 && o.time_limit_s <= 1e5)) {
        throw harbour::common::input_error("--time-limit: must be in (0, 1e5] s");
    }
    o.step_timeout_s = cli::number_flag(args, "step-timeout", o.sc.step_timeout_s);
    if (!(o.step_timeout_s > 0.0 && o.step_timeout_s <= 3600.0)) {
        throw harbour::common::input_error("--step-timeout: must be in (0, 3600] s");
    }
    o.run_timeout_s = cli::number_flag(args, "run-timeout", 120.0);
    if (!(o.run_timeout_s > 0.0 && o.run_timeout_s <= 1e6)) {
        throw harbour::common::input_error("--run-timeout: must be in (0, 1e6] s");
    }
    o.log_level = cli::single_flag(args, "log-level");
    o.quiet = args.count("quiet") != 0 || o.json;
    o.pin = cli::read_pin_flag(args);
    // A bad model is bad input: load and check it before any process starts (the controller
    // checks it again itself).
    const auto m = harbour::ann::load_model(o.model);
    (void)harbour::ann::feature_set_from_string(m.feature_set); // one the controller knows
    o.feature_set = m.feature_set;
    const auto data = m.provenance.value("data", nlohmann::json::object());
    if (data.is_object() && data.contains("condition") && data["condition"].is_string()) {
        o.trained_condition = data["condition"].get<std::string>();
    }
    return o;
}

std::string pose_text(double x, double y, double psi_rad)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "(%+6.1f m, %+6.1f m, %+6.1f°)", x, y, psi_rad / deg);
    return buf;
}

void print_progress(const cli::drawn_run& d, const cli::run_result& r, bool berths)
{
    std::string line = "run " + std::to_string(r.run_id) + " " + r.vessel + " from "
        + pose_text(d.initial.x, d.initial.y, d.initial.psi);
    if (berths) {
        line += " to " + pose_text(d.goal.x_m, d.goal.y_m, d.goal.psi_rad);
    }
    char buf[160];
    if (r.outcome == "-") {
        return;
    }
    if (std::isnan(r.t_s)) {
        std::snprintf(buf, sizeof buf, ": %s (%s)", r.outcome.c_str(), r.reason.c_str());
    } else {
        std::snprintf(buf, sizeof buf,
            ": %-7s t = %6.1f s  error x %+7.2f m  y %+7.2f m  ψ %+7.2f°", r.outcome.c_str(), r.t_s,
            r.err.x_m, r.err.y_m, r.err.psi_rad / deg);
    }
    std::printf("%s%s\n", line.c_str(), buf);
    std::fflush(stdout);
}

void print_quantiles(const char* what, const cli::quantiles& q)
{
    if (q.count == 0) {
        std::printf("  %-23s %5zu %8s %8s %8s %8s %8s\n", what, q.count, "-", "-", "-", "-", "-");
        return;
    }
    std::printf("  %-23s %5zu %8.2f %8.2f %8.2f %8.2f %8.2f\n", what, q.count, q.min, q.p10, q.p50,
        q.p90, q.max);
}

void print_summary(const evaluate_options& o, const cli::evaluation_summary& s,
    const std::vector<cli::drawn_run>& runs, const std::vector<cli::run_result>& results)
{
    std::string outcomes;
    for (const auto& [name, n] : s.outcomes) {
        outcomes += (outcomes.empty() ? "" : ", ") + name + " " + std::to_string(n);
    }
    std::printf("\ndocked %zu/%zu (%.1f %%); outcomes: %s\n", s.docked, s.total,
        s.total == 0 ? 0.0 : 100.0 * static_cast<double>(s.docked) / static_cast<double>(s.total),
        outcomes.c_str());
    std::printf("\n  %-23s %5s %8s %8s %8s %8s %8s\n", "", "n", "min", "p10", "p50", "p90", "max");
    print_quantiles("time to dock (s)", s.time_s);
    print_quantiles("final position err (m)", s.position_error_m);
    print_quantiles("final heading err (deg)", s.heading_error_deg);
    if (s.failures.empty()) {
        return;
    }
    std::printf("\nfailures (%zu): initial state x, y, ψ, u%s\n", s.failures.size(),
        o.berth_seed ? "; berth x, y, ψ" : "");
    std::printf("%6s %-7s %8s %8s %8s %6s", "run", "vessel", "x0_m", "y0_m", "psi0_deg", "u0");
    if (o.berth_seed) {
        std::printf(" %8s %8s %8s", "berth_x", "berth_y", "berth_psi");
    }
    std::printf("  %-8s %7s %8s %8s %8s\n", "outcome", "t_s", "err_x_m", "err_y_m", "err_psi");
    for (const auto i : s.failures) {
        const auto& d = runs[i];
        const auto& r = results[i];
        std::printf("%6u %-7s %8.2f %8.2f %8.2f %6.2f", r.run_id, r.vessel.c_str(), d.initial.x,
            d.initial.y, d.initial.psi / deg, d.initial.u);
        if (o.berth_seed) {
            std::printf(" %8.2f %8.2f %8.2f", d.goal.x_m, d.goal.y_m, d.goal.psi_rad / deg);
        }
        if (std::isnan(r.t_s)) {
            std::printf("  %-8s %7s %8s %8s %8s %s\n", r.outcome.c_str(), "-", "-", "-", "-",
                r.reason.c_str());
        } else {
            std::printf("  %-8s %7.1f %+8.2f %+8.2f %+8.2f\n", r.outcome.c_str(), r.t_s, r.err.x_m,
                r.err.y_m, r.err.psi_rad / deg);
        }
    }
}

nlohmann::json box_json(const harbour::scenario::range& x, const harbour::scenario::range& y,
    const harbour::scenario::range& psi_rad)
{
    return {{"x", {x.min, x.max}}, {"y", {y.min, y.max}},
        {"psi_deg", {psi_rad.min / deg, psi_rad.max / deg}}};
}

int run_evaluate(int argc, char** argv)
{
    const evaluate_options o = parse_options(argc, argv);
    const bool random_berths = o.berth_seed.has_value();
    if (random_berths && o.feature_set != "berth") {
        std::fprintf(stderr,
            "harbour evaluate: note: the model's inputs (%s) do not include the berth: it "
            "learned the berth of its training runs, and random berths test it elsewhere\n",
            o.feature_set.c_str());
    }
    const std::string cond(harbour::scenario::name_of(o.condition));
    if (!o.trained_condition.empty() && o.trained_condition != "all"
        && o.trained_condition != cond) {
        std::fprintf(stderr,
            "harbour evaluate: note: the model was trained on %s runs, evaluated "
            "in %s\n",
            o.trained_condition.c_str(), cond.c_str());
    }
    const auto runs
        = cli::draw_runs(o.sc, cli::draw_request{o.condition, o.count, o.start_seed, o.berth_seed});

    const cli::scratch_log scratch(o.db, "evaluate");
    const std::string& db = scratch.path();

    cli::batch_settings bs;
    bs.run_seed = o.start_seed;
    bs.time_limit_s = o.time_limit_s;
    bs.step_timeout_s = o.step_timeout_s;
    bs.run_timeout_s = o.run_timeout_s;
    const auto specs = cli::make_specs(o.sc, runs, cli::next_run_id(db), bs);

    cli::session_options so;
    so.domain = o.domain;
    so.vessels = o.vessels;
    so.db = db;
    so.log_level = o.log_level;
    so.config = o.config;
    so.quiet_children = o.quiet;
    so.pin = o.pin;
    so.commander = "controller";
    so.model = o.model;
    int domain = o.domain;
    const auto batch = cli::fly_batch(
        so, specs,
        [&](const cli::cosim_session& session) {
            domain = session.options().domain;
            if (o.json) {
                return;
            }
            std::printf("evaluate: model %s (%s inputs), %s, %zu runs from random:%zu:%llu",
                o.model.c_str(), o.feature_set.c_str(), cond.c_str(), o.count, o.count,
                static_cast<unsigned long long>(o.start_seed));
            if (random_berths) {
                std::printf(
                    " to berths random:%llu", static_cast<unsigned long long>(*o.berth_seed));
            }
            std::printf(", %d vessel%s, domain %d; %s\n", o.vessels, o.vessels == 1 ? "" : "s",
                domain, session.describe_children().c_str());
            std::fflush(stdout);
        },
        [&](std::size_t i, const cli::run_result& r) {
            if (!o.json) {
                print_progress(runs[i], r, random_berths);
            }
        });
    const auto summary = cli::summarise(batch.results);

    // What keeps the numbers from measuring the model: the session could not go on, runs never
    // flew, or runs were ABORTED (a process did not answer within the step timeout: the
    // machine's doing, not the network's).
    std::string failure = batch.stop_reason;
    const auto count_of = [&](const char* outcome) {
        const auto it = summary.outcomes.find(outcome);
        return it == summary.outcomes.end() ? std::size_t{0} : it->second;
    };
    if (failure.empty() && summary.flown < summary.total) {
        failure = std::to_string(summary.total - summary.flown) + " of "
            + std::to_string(summary.total) + " runs never flew";
    }
    if (failure.empty() && count_of("ABORTED") > 0) {
        failure = std::to_string(count_of("ABORTED"))
            + " runs ABORTED (a process did not answer within the step timeout): they measure "
              "the machine, not the model";
    }
    if (failure.empty() && !batch.logger_ok) {
        failure = "the logger did not exit cleanly";
    }

    if (o.json) {
        auto j = cli::summary_json(summary, runs, batch.results);
        j["model"] = o.model;
        j["feature_set"] = o.feature_set;
        j["condition"] = cond;
        j["scenario"] = o.sc.file;
        j["starts"] = {{"count", o.count}, {"seed", o.start_seed},
            {"box", box_json(o.sc.starts.x_m, o.sc.starts.y_m, o.sc.starts.psi_rad)},
            {"u", {o.sc.starts.u_mps.min, o.sc.starts.u_mps.max}}};
        if (random_berths) {
            j["berths"] = {{"seed", *o.berth_seed},
                {"box", box_json(o.sc.berths.x_m, o.sc.berths.y_m, o.sc.berths.psi_rad)}};
        } else {
            j["berths"] = nullptr;
        }
        // Every run of the batch has the same box (the scenario's, or the drawn berths' one).
        const auto tol = harbour::guidance::bounds_of(
            runs.empty() ? cli::scenario_goal(o.sc, o.condition) : runs.front().goal);
        j["tolerance"] = {{"x_m", tol.x_m}, {"y_m", tol.y_m}, {"psi_deg", tol.psi_rad / deg}};
        j["vessels"] = o.vessels;
        j["domain"] = domain;
        j["time_limit_s"] = o.time_limit_s;
        j["db"] = o.db.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.db);
        j["discovery_s"] = batch.discovery_s;
        j["runs_wall_s"] = batch.runs_wall_s;
        j["error"] = failure.empty() ? nlohmann::json(nullptr) : nlohmann::json(failure);
        std::cout << j.dump() << '\n';
    } else {
        print_summary(o, summary, runs, batch.results);
        std::printf("\nseeds: starts %llu%s; discovery %.2f s, runs %.2f s wall; log %s\n",
            static_cast<unsigned long long>(o.start_seed),
            random_berths
                ? (", berths " + std::to_string(static_cast<unsigned long long>(*o.berth_seed)))
                      .c_str()
                : "",
            batch.discovery_s, batch.runs_wall_s,
            o.db.empty() ? "(temporary, removed)" : o.db.c_str());
    }
    std::fflush(stdout);
    if (!failure.empty()) {
        std::fprintf(stderr, "harbour evaluate: %s\n", failure.c_str());
        return harbour::common::exit_failure;
    }
    return harbour::common::exit_ok;
}

const cli::registrar reg("evaluate",
    "fly a trained network from many held-out random starts (and berths) and report how often "
    "it docks",
    run_evaluate);

} // namespace
