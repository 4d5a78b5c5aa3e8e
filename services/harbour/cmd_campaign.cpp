// `harbour campaign`: the paper's control simulations (Table 3) as a campaign of real, separate
// processes. Starts harbour-logger, harbour-plant and harbour-pilot as children on the loopback
// Cyclone config and a private domain, runs one run per heading from (0, 0) following the run
// protocol (DockingGoal + RunControl START, then wait for the run's terminal RunEvent), prints a
// progress line per run and a final table, stops its children, and exits 0 only if every run
// docked with a complete log. A dead child never hangs it: every wait has a wall-clock deadline
// and checks that the children are alive.

#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/dynamics/ship.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/logstore/reader.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/wave_node/wave_message.hpp"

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
    int domain = -1;
    std::string vessel = "boat1";
    double time_limit_s = 400.0;
    double step_timeout_s = 2.0;
    double run_timeout_s = 0.0; // wall; 0: derived from the mode
    std::string log_level = "warn";
    std::string config; // ship file passed to plant and pilot
    std::uint64_t seed = 1;
    bool quiet_children = false;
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

std::atomic<int> interrupted{0};
extern "C" void on_interrupt(int sig)
{
    interrupted.store(sig);
}

class interrupt_handlers {
public:
    interrupt_handlers()
    {
        struct sigaction sa { };
        sa.sa_handler = on_interrupt;
        sigemptyset(&sa.sa_mask);
        ::sigaction(SIGINT, &sa, &old_int_);
        ::sigaction(SIGTERM, &sa, &old_term_);
    }
    ~interrupt_handlers()
    {
        ::sigaction(SIGINT, &old_int_, nullptr);
        ::sigaction(SIGTERM, &old_term_, nullptr);
    }
    interrupt_handlers(const interrupt_handlers&) = delete;
    interrupt_handlers& operator=(const interrupt_handlers&) = delete;

private:
    struct sigaction old_int_ { };
    struct sigaction old_term_ { };
};

// The CLI's side of the run protocol: DockingGoal and RunControl out, RunEvent in.
class bus {
public:
    explicit bus(int domain)
        : pp_(static_cast<dds_domainid_t>(domain))
        , t_goal_(pp_)
        , t_control_(pp_)
        , t_event_(pp_)
        , w_goal_(pp_, t_goal_, harbour::dds::qos::latched())
        , w_control_(pp_, t_control_, harbour::dds::qos::latched())
        , r_event_(pp_, t_event_, harbour::dds::qos::events())
        , c_event_(r_event_)
        , ws_(pp_)
    {
        ws_.attach(c_event_, 1);
    }

    // Every endpoint the campaign talks to is matched: plant and logger read RunControl, pilot
    // and logger read DockingGoal, plant and pilot write RunEvents.
    // In waves the wave provider reads RunControl and writes RunEvents as well.
    bool discovered(bool with_waves) const
    {
        const std::uint32_t n = with_waves ? 3 : 2;
        return w_control_.publication_matched().current_count >= n
            && w_goal_.publication_matched().current_count >= 2
            && r_event_.subscription_matched().current_count >= n;
    }

    void start(std::uint32_t run_id, const campaign_options& o, double heading_deg,
        const harbour::guidance::docking_goal& goal, harbour::scenario::condition cond)
    {
        harbour_msg_DockingGoal g{};
        harbour::dds::set_string(g.vessel_id, o.vessel);
        g.run_id = run_id;
        g.x = goal.x_m;
        g.y = goal.y_m;
        g.psi = goal.psi_rad;
        g.tolerance = goal.tolerance;
        w_goal_.write(g);

        harbour_msg_RunControl c{};
        harbour::dds::set_string(c.vessel_id, o.vessel);
        c.run_id = run_id;
        c.action = harbour_msg_ACTION_START;
        c.x0 = o.sc.x0_m;
        c.y0 = o.sc.y0_m;
        c.u0 = o.sc.u0_mps;
        c.psi0 = heading_deg * deg;
        if (cond == harbour::scenario::condition::waves) {
            c.condition = harbour_msg_CONDITION_WAVES;
            harbour::wave_node::to_message(o.sc.waves, o.hull, c.waves);
        } else {
            c.condition = harbour_msg_CONDITION_CALM;
            harbour::dds::set_string(c.waves.model, "calm");
        }
        c.seed = o.seed;
        c.dt = o.sc.dt_s;
        c.substeps = static_cast<std::uint32_t>(o.sc.substeps);
        c.mode = o.realtime ? harbour_msg_MODE_REALTIME : harbour_msg_MODE_LOCKSTEP;
        c.warp = o.warp;
        c.time_limit_s = o.time_limit_s;
        c.step_timeout_s = o.step_timeout_s;
        harbour::dds::set_string(c.commander, "pilot");
        w_control_.write(c);
    }

    void stop(std::uint32_t run_id, const std::string& vessel)
    {
        harbour_msg_RunControl c{};
        harbour::dds::set_string(c.vessel_id, vessel);
        c.run_id = run_id;
        c.action = harbour_msg_ACTION_STOP;
        c.dt = 0.1;
        c.substeps = 10;
        c.warp = 1.0;
        w_control_.write(c);
    }

    // Waits up to `timeout` for RunEvents; returns the first terminal one of (vessel, run_id).
    std::optional<harbour_msg_RunEvent> wait_terminal(
        const std::string& vessel, std::uint32_t run_id, std::chrono::nanoseconds timeout)
    {
        ws_.wait(timeout);
        std::optional<harbour_msg_RunEvent> found;
        r_event_.take_each([&](const harbour_msg_RunEvent& e, const dds_sample_info_t&) {
            if (!found && e.run_id == run_id && harbour::dds::get_string(e.vessel_id) == vessel
                && e.kind != harbour_msg_EVENT_STARTED) {
                found = e;
            }
        });
        return found;
    }

private:
    harbour::dds::participant pp_;
    harbour::dds::topic<harbour_msg_DockingGoal> t_goal_;
    harbour::dds::topic<harbour_msg_RunControl> t_control_;
    harbour::dds::topic<harbour_msg_RunEvent> t_event_;
    harbour::dds::writer<harbour_msg_DockingGoal> w_goal_;
    harbour::dds::writer<harbour_msg_RunControl> w_control_;
    harbour::dds::reader<harbour_msg_RunEvent> r_event_;
    harbour::dds::read_condition c_event_;
    harbour::dds::waitset ws_;
};

struct run_result {
    std::uint32_t run_id = 0;
    harbour::scenario::condition condition = harbour::scenario::condition::calm;
    double heading_deg = 0;
    std::string outcome = "-"; // DOCKED, TIMEOUT, ABORTED, FAULT, STOPPED; "-" never ran
    std::string reason;
    double t_s = NAN; // sim time of the terminal event (s)
    harbour::guidance::docking_error err{};
    double wall_s = 0;
    std::optional<std::int64_t> steps; // from the log, after the logger flushed
    std::int64_t gaps = 0;
    bool logged = false;
};

// Which child died, if any, as "plant (killed by SIGKILL)".
std::string dead_child(harbour::launch::process_group& g)
{
    if (auto* p = g.first_exited()) {
        return p->name() + " (" + p->exit_status()->describe() + ")";
    }
    return {};
}

// Polls the log (read-only; WAL lets us read while the logger writes) until `run_id` has state
// `last_step` committed, the timeout passes, or the logger is gone.
bool wait_logged(const std::string& db, std::uint32_t run_id, std::int64_t last_step,
    std::chrono::milliseconds timeout, harbour::launch::process_group& children)
{
    const auto deadline = steady::now() + timeout;
    std::optional<harbour::logstore::reader> log;
    for (;;) {
        try {
            if (!log) {
                log.emplace(db);
            }
            const auto got = log->last_state_step(run_id);
            if (got && *got >= last_step) {
                return true;
            }
        } catch (const harbour::logstore::bad_database&) {
            // The logger creates the file and its schema on start; not there yet.
            log.reset();
        }
        if (steady::now() >= deadline || !children.children().front()->running()) {
            return false;
        }
        std::this_thread::sleep_for(2ms);
    }
}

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
        "seed of the runs (-; default: the scenario's)", cxxopts::value<std::string>())(
        "log-level",
        "children's log level (trace .. off)",
        cxxopts::value<std::string>()->default_value("warn"))(
        "quiet", "do not re-print the children's output")("h,help", "this help");
    cxxopts::ParseResult args;
    try {
        args = opts.parse(argc, argv);
    } catch (const cxxopts::exceptions::exception& e) {
        throw harbour::common::input_error(e.what());
    }
    if (args.count("help")) {
        std::cout << opts.help()
                  << "Starts harbour-logger, harbour-plant, harbour-pilot (and harbour-wave for "
                     "waves; siblings of this harbour) on deploy/dds/cyclonedds-loopback.xml "
                     "($HARBOUR_SHARE_DIR overrides). Tolerances per condition come from the "
                     "scenario (paper: 5 % calm, 10 % waves). Exit 0 only if every run docked and "
                     "its log is complete.\n";
        std::exit(harbour::common::exit_ok);
    }
    if (!args.unmatched().empty()) {
        throw harbour::common::input_error(
            "unexpected argument '" + args.unmatched().front() + "'");
    }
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
    if (args.count("headings")) {
        o.headings_deg = parse_headings(args["headings"].as<std::string>());
    } else {
        for (const auto c : o.conditions) {
            if (o.sc.headings(c).empty()) {
                throw harbour::common::input_error(scenario_path + ": no start headings for "
                    + std::string(harbour::scenario::name_of(c)) + " runs (or give --headings)");
            }
        }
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
    o.seed = args.count("seed") ? static_cast<std::uint64_t>(harbour::common::parse_integer(
                 args["seed"].as<std::string>(), "--seed", 0,
                 std::numeric_limits<long long>::max()))
                                : o.sc.seed;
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
    return o;
}

void print_table(const std::vector<run_result>& results)
{
    std::printf("\n%6s %-5s %9s  %-8s %9s %9s %9s %10s %7s %5s\n", "run", "cond", "heading",
        "outcome", "sim_t_s", "err_x_m", "err_y_m", "err_psi_deg", "steps", "gaps");
    for (const auto& r : results) {
        const std::string steps = r.steps ? std::to_string(*r.steps) : "-";
        const std::string gaps = r.logged ? std::to_string(r.gaps) : "-";
        if (r.outcome == "-" || std::isnan(r.t_s)) {
            std::printf("%6u %-5s %9.1f  %-8s %9s %9s %9s %10s %7s %5s\n", r.run_id,
                harbour::scenario::name_of(r.condition).data(), r.heading_deg, r.outcome.c_str(),
                "-", "-", "-", "-", steps.c_str(), gaps.c_str());
        } else {
            std::printf("%6u %-5s %9.1f  %-8s %9.1f %+9.3f %+9.3f %+10.3f %7s %5s\n", r.run_id,
                harbour::scenario::name_of(r.condition).data(), r.heading_deg, r.outcome.c_str(),
                r.t_s, r.err.x_m, r.err.y_m, r.err.psi_rad / deg, steps.c_str(), gaps.c_str());
        }
    }
}

int run_campaign(int argc, char** argv)
{
    const campaign_options o = parse_options(argc, argv);
    const std::string bin = harbour::cli::executable_dir();

    // A damaged --db is the user's to fix: say so before starting anything.
    std::uint32_t next_run = 1;
    if (fs::exists(o.db)) {
        const harbour::logstore::reader existing(o.db);
        next_run = static_cast<std::uint32_t>(existing.max_run_id() + 1);
    }
    const std::string dds_config
        = harbour::config::find_share_file("dds/cyclonedds-loopback.xml", bin);
    const std::string uri = "file://" + dds_config;
    // Our own participant reads the same variable as the children.
    ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);

    interrupt_handlers handlers;
    harbour::launch::line_sink sink;
    if (!o.quiet_children) {
        // Children's lines go to stderr, so stdout keeps only the progress lines and the table.
        sink = [](const std::string& name, bool, const std::string& line) {
            const std::string text = "[" + name + "] " + line + "\n";
            std::fwrite(text.data(), 1, text.size(), stderr);
        };
    }
    const std::vector<std::pair<std::string, std::string>> env = {{"CYCLONEDDS_URI", uri}};
    const std::string domain = std::to_string(o.domain);
    auto common_args = [&](std::vector<std::string> extra) {
        std::vector<std::string> a
            = {"--domain", domain, "--vessel", o.vessel, "--log-level", o.log_level};
        if (!o.config.empty()) {
            a.insert(a.end(), {"--config", o.config});
        }
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    };
    namespace hl = harbour::launch;
    hl::process_group children;
    // The logger first, so it is there before the first sample; the plant waits for two
    // ShipState readers (pilot and logger) before it publishes step 0 of a lockstep run.
    auto& logger = children.start(
        {"logger", hl::resolve_executable("harbour-logger", bin), common_args({"--db", o.db}), env},
        sink);
    // In waves the wave provider is a third ShipState reader the plant waits for.
    const bool with_waves = std::find(o.conditions.begin(), o.conditions.end(),
                                harbour::scenario::condition::waves)
        != o.conditions.end();
    auto& plant = children.start({"plant", hl::resolve_executable("harbour-plant", bin),
                                     common_args({"--min-state-readers", with_waves ? "3" : "2"}),
                                     env},
        sink);
    auto& pilot = children.start(
        {"pilot", hl::resolve_executable("harbour-pilot", bin), common_args({}), env}, sink);
    hl::process* wave = nullptr;
    if (with_waves) {
        wave = &children.start(
            {"wave", hl::resolve_executable("harbour-wave", bin), common_args({}), env}, sink);
    }
    // The runs: every condition in order, each with its headings.
    std::vector<std::pair<harbour::scenario::condition, double>> plan;
    for (const auto c : o.conditions) {
        if (!o.headings_deg.empty()) {
            for (const double h : o.headings_deg) {
                plan.emplace_back(c, h);
            }
        } else {
            for (const double h_rad : o.sc.headings(c)) {
                plan.emplace_back(c, h_rad / deg);
            }
        }
    }
    std::fprintf(stdout,
        "campaign: %zu runs (%s), %s, domain %d, log %s (from run %u); logger pid %d, "
        "plant pid %d, pilot pid %d%s\n",
        plan.size(), o.sc.name.c_str(),
        o.realtime ? ("realtime ×" + std::to_string(o.warp)).c_str() : "lockstep", o.domain,
        o.db.c_str(), next_run, logger.pid(), plant.pid(), pilot.pid(),
        wave ? (", wave pid " + std::to_string(wave->pid())).c_str() : "");
    std::fflush(stdout);

    bus b(o.domain);
    const auto t_start = steady::now();
    {
        const auto deadline = t_start + 15s;
        while (!b.discovered(with_waves)) {
            if (const auto dead = dead_child(children); !dead.empty()) {
                throw std::runtime_error("campaign: " + dead + " exited before discovery");
            }
            if (interrupted.load() != 0) {
                throw std::runtime_error("campaign: interrupted");
            }
            if (steady::now() >= deadline) {
                throw std::runtime_error(std::string("campaign: plant, pilot, logger")
                    + (with_waves ? " and wave provider" : "")
                    + " not all discovered within 15 s on domain " + domain);
            }
            std::this_thread::sleep_for(5ms);
        }
        // Our endpoints see everyone; give the children a moment to finish matching each other
        // (the logger's ShipCommand reader with the pilot's writer is invisible from here).
        std::this_thread::sleep_for(300ms);
    }
    const double discovery_s = std::chrono::duration<double>(steady::now() - t_start).count();

    std::vector<run_result> results;
    std::string stop_reason;
    for (std::size_t i = 0; i < plan.size(); ++i) {
        run_result r;
        r.run_id = next_run + static_cast<std::uint32_t>(i);
        r.condition = plan[i].first;
        r.heading_deg = plan[i].second;
        // The scenario's berth with the condition's tolerance (paper: 5 % calm, 10 % waves).
        harbour::guidance::docking_goal goal;
        goal.x_m = o.sc.goal.x_m;
        goal.y_m = o.sc.goal.y_m;
        goal.psi_rad = o.sc.goal.psi_rad;
        goal.tolerance = o.sc.tolerance(r.condition);
        if (!stop_reason.empty()) {
            r.outcome = "-";
            results.push_back(r);
            continue;
        }
        const auto t0 = steady::now();
        b.start(r.run_id, o, r.heading_deg, goal, r.condition);
        const auto deadline = t0
            + std::chrono::duration_cast<steady::duration>(
                std::chrono::duration<double>(o.run_timeout_s));
        std::optional<harbour_msg_RunEvent> e;
        // A child found dead is given the plant's step timeout to have the run end properly
        // (a silent pilot is the plant's to report, with its reason).
        std::optional<steady::time_point> dead_since;
        while (!e) {
            e = b.wait_terminal(o.vessel, r.run_id, 50ms);
            if (e) {
                break;
            }
            const auto now = steady::now();
            if (interrupted.load() != 0) {
                stop_reason = "interrupted by signal " + std::to_string(interrupted.load());
                break;
            }
            if (const auto dead = dead_child(children); !dead.empty()) {
                if (!dead_since) {
                    dead_since = now;
                }
                const bool plant_dead = !plant.running();
                if (plant_dead
                    || now - *dead_since > std::chrono::duration<double>(o.step_timeout_s + 3.0)) {
                    stop_reason = dead + " exited";
                    break;
                }
            }
            if (now >= deadline) {
                stop_reason = "no terminal RunEvent within " + std::to_string(o.run_timeout_s)
                    + " s of wall time";
                break;
            }
        }
        if (e) {
            // The run is over only once its log is: wait until the logger has committed the
            // last state (k+1 when a commander ended it at k, k when the plant did). This also
            // keeps the next START from overtaking the end of this run at the plant.
            const bool by_commander
                = std::string_view(harbour::dds::get_string(e->origin)) != "plant";
            const std::int64_t last = e->step + (by_commander && e->step >= 0 ? 1 : 0);
            if (!wait_logged(o.db, r.run_id, last, 3s, children)) {
                std::fprintf(stderr,
                    "harbour campaign: run %u: the logger has not committed state %lld "
                    "within 3 s\n",
                    r.run_id, static_cast<long long>(last));
            }
        }
        r.wall_s = std::chrono::duration<double>(steady::now() - t0).count();
        if (e) {
            r.outcome = harbour::dds::event_kind_name(e->kind);
            r.reason = std::string(harbour::dds::get_string(e->reason));
            r.t_s = e->t;
            harbour::dynamics::state s;
            s.x = e->x;
            s.y = e->y;
            s.psi = e->psi;
            r.err = harbour::guidance::error_to(s, goal);
        } else {
            r.outcome = "ABORTED";
            r.reason = "campaign: " + stop_reason;
            b.stop(r.run_id, o.vessel);
        }
        if (e && !pilot.running() && r.outcome != "DOCKED") {
            stop_reason = "pilot " + pilot.exit_status()->describe();
        } else if (const auto dead = dead_child(children); e && !dead.empty()) {
            stop_reason = dead + " exited";
        }
        if (std::isnan(r.t_s)) {
            std::printf("run %u  %-5s heading %+7.1f°: %s (%s)\n", r.run_id,
                harbour::scenario::name_of(r.condition).data(), r.heading_deg, r.outcome.c_str(),
                r.reason.c_str());
        } else {
            std::printf("run %u  %-5s heading %+7.1f°: %-7s t = %6.1f s  error x %+6.2f m  y %+6.2f "
                        "m  ψ %+6.2f°  (%.2f s wall)%s%s\n",
                r.run_id, harbour::scenario::name_of(r.condition).data(), r.heading_deg,
                r.outcome.c_str(), r.t_s, r.err.x_m, r.err.y_m,
                r.err.psi_rad / deg, r.wall_s, r.reason.empty() ? "" : "  ", r.reason.c_str());
        }
        std::fflush(stdout);
        results.push_back(r);
    }
    const double runs_s
        = std::chrono::duration<double>(steady::now() - t_start).count() - discovery_s;

    // Commander and plant first (nothing new is produced), then the logger: SIGTERM makes it
    // take what is left and commit.
    pilot.stop(3s);
    if (wave != nullptr) {
        wave->stop(3s);
    }
    plant.stop(3s);
    const auto logger_exit = logger.stop(10s);
    if (!logger_exit.success()) {
        std::fprintf(stderr, "harbour campaign: logger %s\n", logger_exit.describe().c_str());
    }

    // The log is the record: check every run is in it, complete.
    bool log_ok = logger_exit.success();
    try {
        const harbour::logstore::reader log(o.db);
        for (auto& r : results) {
            if (const auto row = log.run(r.run_id)) {
                r.logged = true;
                r.steps = row->steps;
                r.gaps = row->gaps;
                if (r.outcome != "-" && r.gaps > 0) {
                    log_ok = false;
                }
            } else if (r.outcome != "-") {
                log_ok = false;
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "harbour campaign: cannot read the log back: %s\n", e.what());
        log_ok = false;
    }
    print_table(results);
    std::size_t docked = 0;
    for (const auto& r : results) {
        docked += r.outcome == "DOCKED" ? 1 : 0;
    }
    std::printf("\n%zu of %zu docked; discovery %.2f s, runs %.2f s wall; log %s%s\n", docked,
        results.size(), discovery_s, runs_s, o.db.c_str(),
        log_ok ? "" : " (INCOMPLETE: see gaps/steps)");
    if (!stop_reason.empty()) {
        std::printf("campaign stopped early: %s\n", stop_reason.c_str());
    }
    std::fflush(stdout);
    return docked == results.size() && log_ok ? harbour::common::exit_ok
                                              : harbour::common::exit_failure;
}

const harbour::cli::registrar reg("campaign",
    "run docking campaigns through plant, pilot and logger "
    "processes",
    run_campaign);

} // namespace
