// `harbour campaign`: the paper's control simulations (Table 3) as a campaign of real, separate
// processes. Starts harbour-logger, harbour-plant and harbour-pilot as children on the loopback
// Cyclone config and a private domain, runs one run per heading from (0, 0) following the run
// protocol (DockingGoal + RunControl START, then wait for the run's terminal RunEvent), prints a
// progress line per run and a final table, stops its children, and exits 0 only if every run
// docked with a complete log. A dead child never hangs it: every wait has a wall-clock deadline
// and checks that the children are alive.

#include "cli_flags.hpp"
#include "command.hpp"
#include "cosim_session.hpp"
#include "evaluation.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/dynamics/ship.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/logstore/reader.hpp"
#include "harbour/scenario/scenario.hpp"

#include <cxxopts.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using steady = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr double deg = std::numbers::pi / 180.0;

struct campaign_options {
    std::vector<double> headings_deg; // --headings; empty: the scenario's (per condition)
    // The scenario (--scenario, default the paper's Table 3): conditions, berth, tolerances,
    // start, waves. --conditions and --headings override its lists.
    harbour::scenario::scenario sc;
    std::vector<harbour::scenario::condition> conditions;
    harbour::waves::hull_box hull; // the ship file's box, for the wave parameters in RunControl
    std::string db;
    bool realtime = false;
    double warp = 1.0;
    bool attach = false;
    std::string security_dir; // --security: DDS-Security for every process
    double attach_timeout_s = 60.0;
    int domain = -1;
    std::string vessel = "boat1";
    double time_limit_s = 400.0;
    double step_timeout_s = 2.0;
    double run_timeout_s = 0.0; // wall; 0: derived from the mode
    std::string log_level = "warn";
    std::string config; // ship file passed to plant and pilot
    std::uint64_t seed = 1;
    bool quiet_children = false;
    std::string pin = "auto";
    int vessels = 1; // --vessels: runs spread over this many vessels in parallel
    // --starts random:N[:SEED]: N starts drawn from the scenario's box instead of headings.
    std::optional<harbour::scenario::start_spec> starts;
    // --berths random[:SEED]: run i of each condition goes to berth i drawn from the scenario's
    // [berths] box (absolute tolerances) instead of its [berth]; the seed, resolved.
    std::optional<std::uint64_t> berth_seed;
};

// "-90:90:15" (first:last:step, last included when hit) or "10,-20,35.5" (degrees).
std::vector<double> parse_headings(const std::string& text)
{
    std::vector<double> out;
    if (text.find(':') != std::string::npos) {
        const auto parts = harbour::common::split(text, ':');
        if (parts.size() != 3) {
            throw harbour::common::input_error("--headings: expected FIRST:LAST:STEP (deg) or a "
                                               "comma list, got '"
                + text + "'");
        }
        const double first = harbour::common::parse_number(parts[0], "--headings FIRST");
        const double last = harbour::common::parse_number(parts[1], "--headings LAST");
        const double step = harbour::common::parse_number(parts[2], "--headings STEP");
        if (!(step > 0.0)) {
            throw harbour::common::input_error("--headings: STEP must be > 0 deg");
        }
        if (last < first) {
            throw harbour::common::input_error("--headings: LAST must be ≥ FIRST");
        }
        // Integer stepping, so -90:90:15 gives exactly 13 headings with no drift.
        const auto n = static_cast<long>(std::floor((last - first) / step + 1e-9));
        if (n > 10000) {
            throw harbour::common::input_error("--headings: more than 10000 runs");
        }
        for (long i = 0; i <= n; ++i) {
            out.push_back(first + static_cast<double>(i) * step);
        }
    } else {
        for (auto part : harbour::common::split(text, ',')) {
            out.push_back(harbour::common::parse_number(part, "--headings"));
        }
    }
    for (double h : out) {
        if (std::abs(h) > 360.0) {
            throw harbour::common::input_error(
                "--headings: " + std::to_string(h) + " deg is outside [-360, 360]");
        }
    }
    return out;
}

struct run_row {
    harbour::cli::run_result run;
    harbour::scenario::condition condition = harbour::scenario::condition::calm;
    double heading_deg = 0;
    harbour::dynamics::state initial{};
    harbour::guidance::docking_goal goal{};
    std::optional<std::int64_t> steps; // from the log, after the logger flushed
    std::int64_t gaps = 0;
    bool logged = false;
    std::optional<bool> complete; // the logger's verdict, from the log
};

campaign_options parse_options(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "Run a docking campaign through separate plant, pilot and "
        "logger processes (lockstep by default).");
    opts.add_options()("conditions",
        "sea conditions in run order: calm, waves or calm,waves (default: the scenario's)",
        cxxopts::value<std::string>())("scenario",
        "scenario file (TOML): conditions, start, headings, berth, tolerances, waves "
        "(default: scenarios/paper-table3.toml, the paper's Table 3)",
        cxxopts::value<std::string>())("headings",
        "initial headings (deg): FIRST:LAST:STEP or a comma list (default: the scenario's)",
        cxxopts::value<std::string>())("db",
        "log database (SQLite); runs are appended after its largest run_id",
        cxxopts::value<std::string>())("mode", "lockstep or realtime",
        cxxopts::value<std::string>()->default_value("lockstep"))("warp",
        "realtime: sim seconds per wall second (-)",
        cxxopts::value<std::string>()->default_value("1"))(
        "domain", "DDS domain id 0..232 (default: 110 + pid % 100)", cxxopts::value<std::string>())(
        "vessel", "vessel id", cxxopts::value<std::string>()->default_value("boat1"))("time-limit",
        "sim time after which a run ends TIMEOUT (s; default: the scenario's)",
        cxxopts::value<std::string>())("step-timeout",
        "lockstep: wall time the plant waits for an answer (s; default: the scenario's)",
        cxxopts::value<std::string>())("run-timeout",
        "wall time allowed per run before the campaign gives up (s; default: "
        "120 lockstep, time-limit/warp + 10 realtime)",
        cxxopts::value<std::string>())("config", "ship file (TOML) for plant and pilot",
        cxxopts::value<std::string>()->default_value(""))("seed",
        "seed of the runs (-; default: the scenario's)",
        cxxopts::value<std::string>())("log-level", "children's log level (trace .. off)",
        cxxopts::value<std::string>()->default_value("warn"))(
        "quiet", "do not re-print the children's output")("attach",
        "drive the plant, commander, logger (and wave provider) already running on --domain — "
        "a compose deployment, `harbour up`, a boat — instead of starting them; --db must be "
        "that logger's file")("attach-timeout",
        "with --attach: how long to wait for them to announce themselves (s)",
        cxxopts::value<std::string>()->default_value("60"))("vessels",
        "spread the runs over this many vessels running in parallel in one domain (1..64); a "
        "run's log is the same whatever the number",
        cxxopts::value<std::string>()->default_value("1"))("starts",
        "random:N[:SEED]: N start states drawn from the scenario's [starts] box (default x, y "
        "in [-10, 10] m, psi in [-90, 90] deg, u = 0) instead of its headings; SEED defaults to "
        "the scenario's seed",
        cxxopts::value<std::string>())("berths",
        "random[:SEED]: run i of each condition goes to berth i drawn from the scenario's "
        "[berths] box (default x in [55, 95] m, y in [15, 55] m, psi in [-15, 45] deg) within "
        "absolute tolerances (default: the scenario berth's, 3.75 m, 1.75 m, 0.75 deg calm) "
        "instead of its berth; SEED defaults to the scenario's seed",
        cxxopts::value<std::string>())("h,help", "this help");
    harbour::cli::add_pin_flag(opts);
    harbour::cli::add_security_flag(opts);
    const auto parsed = harbour::cli::parse_or_help(opts, argc, argv,
        "Starts harbour-logger, harbour-plant, harbour-pilot (and harbour-wave for "
        "waves; siblings of this harbour) on deploy/dds/cyclonedds-loopback.xml "
        "($HARBOUR_SHARE_DIR overrides). Tolerances per condition come from the "
        "scenario (paper: 5 % calm, 10 % waves). Exit 0 only if every run docked and "
        "its log is complete.\n");
    if (!parsed) {
        std::exit(harbour::common::exit_ok);
    }
    const auto& args = *parsed;
    campaign_options o;
    const std::string scenario_path = args.count("scenario")
        ? args["scenario"].as<std::string>()
        : harbour::config::find_share_file(
            harbour::scenario::default_scenario_relative, harbour::cli::executable_dir());
    o.sc = harbour::scenario::load_scenario(scenario_path);
    o.conditions = o.sc.conditions;
    if (args.count("conditions")) {
        const auto text = args["conditions"].as<std::string>();
        o.conditions.clear();
        for (const auto part : harbour::common::split(text, ',')) {
            const auto name = harbour::common::trim(part);
            if (name != "calm" && name != "waves") {
                throw harbour::common::input_error("--conditions: '" + std::string(name)
                    + "' is not one of calm, waves (e.g. calm,waves)");
            }
            const auto c = name == "calm" ? harbour::scenario::condition::calm
                                          : harbour::scenario::condition::waves;
            if (std::find(o.conditions.begin(), o.conditions.end(), c) != o.conditions.end()) {
                throw harbour::common::input_error(
                    "--conditions: '" + std::string(name) + "' given twice");
            }
            o.conditions.push_back(c);
        }
    }
    o.vessels = static_cast<int>(
        harbour::common::parse_integer(args["vessels"].as<std::string>(), "--vessels", 1, 64));
    if (args.count("starts")) {
        if (args.count("headings")) {
            throw harbour::common::input_error("--starts and --headings: give one of them");
        }
        o.starts = harbour::scenario::parse_start_spec(args["starts"].as<std::string>());
    } else if (args.count("headings")) {
        o.headings_deg = parse_headings(args["headings"].as<std::string>());
    } else {
        for (const auto c : o.conditions) {
            if (o.sc.headings(c).empty()) {
                throw harbour::common::input_error(scenario_path + ": no start headings for "
                    + std::string(harbour::scenario::name_of(c)) + " runs (or give --headings)");
            }
        }
    }
    if (args.count("berths")) {
        const auto b = harbour::scenario::parse_berth_spec(args["berths"].as<std::string>());
        o.berth_seed = b.seed_given ? b.seed : std::optional<std::uint64_t>();
    }
    if (!args.count("db") || args["db"].as<std::string>().empty()) {
        throw harbour::common::input_error("--db FILE is required");
    }
    o.db = fs::absolute(args["db"].as<std::string>()).string();
    const auto mode = args["mode"].as<std::string>();
    if (mode != "lockstep" && mode != "realtime") {
        throw harbour::common::input_error(
            "--mode: '" + mode + "' is not one of lockstep, realtime");
    }
    o.realtime = mode == "realtime";
    o.warp = harbour::common::parse_number(args["warp"].as<std::string>(), "--warp");
    if (!(o.warp > 0.0 && o.warp <= 1e6)) {
        throw harbour::common::input_error("--warp: must be in (0, 1e6]");
    }
    if (args.count("domain")) {
        o.domain = static_cast<int>(
            harbour::common::parse_integer(args["domain"].as<std::string>(), "--domain", 0, 232));
    } else {
        o.domain = 110 + static_cast<int>(::getpid() % 100);
    }
    o.attach = args.count("attach") > 0;
    o.security_dir = harbour::cli::read_security_flag(args);
    if (o.attach) {
        o.attach_timeout_s = harbour::common::parse_number(
            args["attach-timeout"].as<std::string>(), "--attach-timeout");
        if (!(o.attach_timeout_s > 0.0 && o.attach_timeout_s <= 3600.0)) {
            throw harbour::common::input_error("--attach-timeout: must be in (0, 3600] s");
        }
        if (!args.count("domain")) {
            throw harbour::common::input_error("--attach: give the --domain the processes run on");
        }
    }
    o.vessel = args["vessel"].as<std::string>();
    if (o.vessel.empty() || o.vessel.size() > 31) {
        throw harbour::common::input_error("--vessel: must be 1..31 characters");
    }
    o.time_limit_s = args.count("time-limit")
        ? harbour::common::parse_number(args["time-limit"].as<std::string>(), "--time-limit")
        : o.sc.time_limit_s;
    if (!(o.time_limit_s > 0.0 && o.time_limit_s <= 1e6)) {
        throw harbour::common::input_error("--time-limit: must be in (0, 1e6] s");
    }
    o.step_timeout_s = args.count("step-timeout")
        ? harbour::common::parse_number(args["step-timeout"].as<std::string>(), "--step-timeout")
        : o.sc.step_timeout_s;
    if (!(o.step_timeout_s > 0.0 && o.step_timeout_s <= 3600.0)) {
        throw harbour::common::input_error("--step-timeout: must be in (0, 3600] s");
    }
    if (args.count("run-timeout")) {
        o.run_timeout_s
            = harbour::common::parse_number(args["run-timeout"].as<std::string>(), "--run-timeout");
        if (!(o.run_timeout_s > 0.0)) {
            throw harbour::common::input_error("--run-timeout: must be > 0 s");
        }
    } else {
        o.run_timeout_s = o.realtime ? o.time_limit_s / o.warp + 10.0 : 120.0;
    }
    o.config = args["config"].as<std::string>();
    if (!o.config.empty()) {
        o.config = fs::absolute(o.config).string();
    }
    o.seed = args.count("seed")
        ? static_cast<std::uint64_t>(harbour::common::parse_integer(
            args["seed"].as<std::string>(), "--seed", 0, std::numeric_limits<long long>::max()))
        : o.sc.seed;
    if (args.count("berths")) {
        o.berth_seed = o.berth_seed.value_or(o.seed); // as the starts: --seed, else the scenario's
        // A berth on an axis without tolerances of its own: say so before anything starts.
        for (const auto c : o.conditions) {
            (void)harbour::cli::drawn_goal(o.sc, c, harbour::scenario::berth{});
        }
    }
    // The wave parameters travel with λ in metres, which needs the ship's length.
    const auto ship = o.config.empty() ? harbour::dynamics::ship_params{}
                                       : harbour::config::load_ship_file(o.config);
    o.hull = harbour::scenario::hull_from_ship(ship);
    if (std::find(o.conditions.begin(), o.conditions.end(), harbour::scenario::condition::waves)
        != o.conditions.end()) {
        (void)harbour::waves::make_wave_model(o.sc.waves, o.hull); // bad waves: say so now
    }
    o.log_level = args["log-level"].as<std::string>();
    o.quiet_children = args.count("quiet") != 0;
    o.pin = harbour::cli::read_pin_flag(args);
    return o;
}

void print_table(const std::vector<run_row>& rows, bool with_vessel, bool with_berth)
{
    std::printf("\n%6s %-5s %9s  %-8s %9s %9s %9s %10s %7s %5s", "run", "cond", "heading",
        "outcome", "sim_t_s", "err_x_m", "err_y_m", "err_psi_deg", "steps", "gaps");
    if (with_vessel) {
        std::printf(" %-8s %-7s", "complete", "vessel");
    }
    std::printf(with_berth ? " %8s %8s %9s\n" : "\n", "berth_x", "berth_y", "berth_psi");
    for (const auto& row : rows) {
        const auto& r = row.run;
        const std::string steps = row.steps ? std::to_string(*row.steps) : "-";
        const std::string gaps = row.logged ? std::to_string(row.gaps) : "-";
        const char* cond = harbour::scenario::name_of(row.condition).data();
        if (r.outcome == "-" || std::isnan(r.t_s)) {
            std::printf("%6u %-5s %9.1f  %-8s %9s %9s %9s %10s %7s %5s", r.run_id, cond,
                row.heading_deg, r.outcome.c_str(), "-", "-", "-", "-", steps.c_str(),
                gaps.c_str());
        } else {
            std::printf("%6u %-5s %9.1f  %-8s %9.1f %+9.3f %+9.3f %+10.3f %7s %5s", r.run_id, cond,
                row.heading_deg, r.outcome.c_str(), r.t_s, r.err.x_m, r.err.y_m,
                r.err.psi_rad / deg, steps.c_str(), gaps.c_str());
        }
        if (with_vessel) {
            std::printf(" %-8s %-7s",
                !row.complete       ? "-"
                    : *row.complete ? "yes"
                                    : "no",
                r.vessel.c_str());
        }
        if (with_berth) {
            std::printf(" %8.2f %8.2f %9.2f", row.goal.x_m, row.goal.y_m, row.goal.psi_rad / deg);
        }
        std::printf("\n");
    }
}

void print_progress(const run_row& row, bool random_start, bool random_berth)
{
    const auto& r = row.run;
    if (r.outcome == "-") {
        return;
    }
    const char* cond = harbour::scenario::name_of(row.condition).data();
    std::string from;
    if (random_start) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "from (%+6.1f m, %+6.1f m, %+6.1f°, %.2f m/s)",
            row.initial.x, row.initial.y, row.initial.psi / deg, row.initial.u);
        from = buf;
    } else {
        char buf[48];
        std::snprintf(buf, sizeof buf, "heading %+7.1f°", row.heading_deg);
        from = buf;
    }
    if (random_berth) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " to (%.1f m, %.1f m, %+.1f°)", row.goal.x_m, row.goal.y_m,
            row.goal.psi_rad / deg);
        from += buf;
    }
    if (std::isnan(r.t_s)) {
        std::printf("run %u  %-5s %s: %s (%s)\n", r.run_id, cond, from.c_str(), r.outcome.c_str(),
            r.reason.c_str());
    } else {
        std::printf("run %u  %-5s %s: %-7s t = %6.1f s  error x %+6.2f m  y %+6.2f m  ψ %+6.2f°  "
                    "(%.2f s wall)%s%s%s\n",
            r.run_id, cond, from.c_str(), r.outcome.c_str(), r.t_s, r.err.x_m, r.err.y_m,
            r.err.psi_rad / deg, r.wall_s, r.reason.empty() ? "" : "  ", r.reason.c_str(),
            r.logged_complete == false ? ("  LOG INCOMPLETE: " + r.logged_detail).c_str() : "");
    }
    std::fflush(stdout);
}

int run_campaign(int argc, char** argv)
{
    const campaign_options o = parse_options(argc, argv);
    // A damaged --db is the user's to fix: say so before starting anything.
    std::uint32_t next_run = harbour::cli::next_run_id(o.db);

    // The runs: every condition in order, each with its headings or its random starts, to the
    // scenario's berth or to berths drawn one per run.
    std::vector<run_row> rows;
    const auto add = [&](harbour::scenario::condition c, const harbour::dynamics::state& s) {
        run_row row;
        row.condition = c;
        row.initial = s;
        row.heading_deg = s.psi / deg;
        row.goal = harbour::cli::scenario_goal(o.sc, c);
        rows.push_back(row);
    };
    for (const auto c : o.conditions) {
        const std::size_t first = rows.size();
        if (o.starts) {
            const std::uint64_t seed = o.starts->seed_given ? o.starts->seed : o.seed;
            for (const auto& s :
                harbour::scenario::draw_starts(o.sc.starts, o.starts->count, seed)) {
                add(c, s);
            }
        } else if (!o.headings_deg.empty()) {
            for (const double h : o.headings_deg) {
                add(c, harbour::dynamics::state{o.sc.x0_m, o.sc.y0_m, h * deg, o.sc.u0_mps, 0, 0});
            }
        } else {
            for (const double h_rad : o.sc.headings(c)) {
                // Through degrees and back, as campaigns always have: the same bits as before.
                const double h_deg = h_rad / deg;
                add(c,
                    harbour::dynamics::state{o.sc.x0_m, o.sc.y0_m, h_deg * deg, o.sc.u0_mps, 0, 0});
            }
        }
        if (o.berth_seed) {
            const auto berths
                = harbour::scenario::draw_berths(o.sc.berths, rows.size() - first, *o.berth_seed);
            for (std::size_t i = first; i < rows.size(); ++i) {
                rows[i].goal = harbour::cli::drawn_goal(o.sc, c, berths[i - first]);
            }
        }
    }
    std::vector<harbour::cli::run_spec> specs;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        harbour::cli::run_spec spec;
        spec.run_id = next_run + static_cast<std::uint32_t>(i);
        spec.condition = rows[i].condition;
        spec.initial = rows[i].initial;
        // The scenario's berth with the condition's tolerance (paper: 5 % calm, 10 % waves), or
        // the run's drawn berth with the absolute one.
        spec.goal = rows[i].goal;
        spec.waves = o.sc.waves;
        spec.seed = o.seed;
        spec.dt_s = o.sc.dt_s;
        spec.substeps = o.sc.substeps;
        spec.realtime = o.realtime;
        spec.warp = o.warp;
        spec.time_limit_s = o.time_limit_s;
        spec.step_timeout_s = o.step_timeout_s;
        spec.run_timeout_s = o.run_timeout_s;
        specs.push_back(spec);
    }
    harbour::cli::session_options so;
    so.domain = o.domain;
    so.vessel = o.vessel;
    so.vessels = o.vessels;
    so.db = o.db;
    so.log_level = o.log_level;
    so.config = o.config;
    so.quiet_children = o.quiet_children;
    so.pin = o.pin;
    so.with_waves
        = std::find(o.conditions.begin(), o.conditions.end(), harbour::scenario::condition::waves)
        != o.conditions.end();
    so.attach = o.attach;
    so.security_dir = o.security_dir;
    so.attach_timeout_s = o.attach_timeout_s;
    harbour::cli::cosim_session session(so);
    if (o.attach) {
        // The deployment's logger is there now, so its file is: the runs follow the ones in it
        // (a plant that ran them ignores a START with a run id it has finished).
        if (!fs::exists(o.db)) {
            throw harbour::common::input_error("--attach: no log " + o.db
                + " — give --db the file the deployment's logger writes");
        }
        next_run = harbour::cli::next_run_id(o.db);
        for (std::size_t i = 0; i < specs.size(); ++i) {
            specs[i].run_id = next_run + static_cast<std::uint32_t>(i);
        }
    }
    std::fprintf(stdout, "campaign: %zu runs (%s), %s, domain %d%s, log %s (from run %u); %s\n",
        rows.size(), o.sc.name.c_str(),
        o.realtime ? ("realtime ×" + std::to_string(o.warp)).c_str() : "lockstep",
        session.options().domain,
        o.vessels > 1 ? (", " + std::to_string(o.vessels) + " vessels").c_str() : "", o.db.c_str(),
        next_run, session.describe_children().c_str());
    std::fflush(stdout);

    const auto t_runs = steady::now();
    const bool random_start = o.starts.has_value();
    const auto results
        = session.run_all(specs, [&](std::size_t i, const harbour::cli::run_result& r) {
              rows[i].run = r;
              print_progress(rows[i], random_start, o.berth_seed.has_value());
          });
    for (std::size_t i = 0; i < rows.size(); ++i) {
        rows[i].run = results[i];
    }
    const double runs_s = std::chrono::duration<double>(steady::now() - t_runs).count();
    const std::string stop_reason = session.stop_reason();
    bool log_ok = session.stop();

    // The log is the record: check every run is in it, complete.
    std::size_t incomplete = 0;
    try {
        const harbour::logstore::reader log(o.db);
        for (auto& row : rows) {
            if (row.run.outcome == "-") {
                continue;
            }
            const auto logged = log.run(row.run.vessel, row.run.run_id);
            if (!logged) {
                log_ok = false;
                ++incomplete;
                continue;
            }
            row.logged = true;
            row.steps = logged->steps;
            row.gaps = logged->gaps;
            row.complete = logged->complete;
            if (row.gaps > 0 || logged->complete != true) {
                log_ok = false;
                ++incomplete;
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "harbour campaign: cannot read the log back: %s\n", e.what());
        log_ok = false;
    }
    print_table(rows, o.vessels > 1, o.berth_seed.has_value());
    std::size_t docked = 0;
    for (const auto& row : rows) {
        docked += row.run.outcome == "DOCKED" ? 1 : 0;
    }
    std::printf("\n%zu of %zu docked; discovery %.2f s, runs %.2f s wall; log %s%s\n", docked,
        rows.size(), session.discovery_seconds(), runs_s, o.db.c_str(),
        log_ok ? ""
               : (" (INCOMPLETE: " + std::to_string(incomplete)
                   + " runs not logged complete; see steps/gaps)")
                     .c_str());
    if (!stop_reason.empty()) {
        std::printf("campaign stopped early: %s\n", stop_reason.c_str());
    }
    std::fflush(stdout);
    return docked == rows.size() && log_ok ? harbour::common::exit_ok
                                           : harbour::common::exit_failure;
}

const harbour::cli::registrar reg("campaign",
    "run docking campaigns through plant, pilot and logger "
    "processes",
    run_campaign);

} // namespace
