// `harbour predict`: the trained network docks the boat from an initial state (paper §4.3,
// Table 4). Runs plant, wave provider (in waves), controller and logger as processes in lockstep
// until DOCKED or the time limit, prints the predicted motion states at a readable interval and a
// verdict (or one JSON object with --json). Exit 0 docked, 1 not docked, 2 bad input.
//
// --feed nmea flies the same through the navigation path in real time: the plant as a simulated
// GNSS receiver, [gpsd,] harbour-nav, the same controller; the table shows what the feed made
// of the boat, and the verdict adds the true error (the plant's own state) beside the feed's.

#include "cli_flags.hpp"
#include "command.hpp"
#include "cosim_session.hpp"
#include "harbour/ann/features.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dynamics/parse_state.hpp"
#include "harbour/logstore/reader.hpp"
#include "harbour/scenario/scenario.hpp"

#include <cxxopts.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
constexpr double deg = std::numbers::pi / 180.0;

struct predict_options {
    std::string model;
    harbour::scenario::condition condition = harbour::scenario::condition::calm;
    harbour::dynamics::state initial{};
    harbour::guidance::docking_goal goal{};
    double time_limit_s = 0.0; // 0: the scenario's
    std::string db; // empty: a temporary log, removed afterwards
    bool json = false;
    double interval_s = 10.0;
    int domain = -1;
    std::string config;
    std::string log_level = "warn";
    bool quiet = false;
    std::string pin = "auto";
    std::string feed = "plant";
    bool gpsd = false;
    double warp = 1.0;
    std::string harbour_file;
    bool attach = false; // fly the controller already running on `domain` (its own model)
    std::string security_dir; // --security: DDS-Security for every process
    double attach_timeout_s = 60.0;
    harbour::scenario::scenario sc;
};

// "X,Y,PSI_DEG" → a pose; the flag names itself in every error.
harbour::dynamics::state parse_pose(const std::string& text, const char* flag)
{
    const auto v = harbour::common::parse_number_list(text, flag, {3}, "X,Y,PSI_DEG");
    harbour::dynamics::state s;
    s.x = v[0];
    s.y = v[1];
    s.psi = v[2] * deg;
    return s;
}

predict_options parse_options(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "Let a trained network dock the boat from an initial state: plant, "
        "controller, logger (and wave provider in waves) as processes in "
        "lockstep.");
    opts.add_options()("model", "model file (JSON, from harbour train)",
        cxxopts::value<std::string>())("condition", "calm or waves",
        cxxopts::value<std::string>()->default_value("calm"))("initial",
        "initial state X,Y,PSI_DEG[,U,V,R_DEG_S] (m, m, deg[, m/s, m/s, deg/s])",
        cxxopts::value<std::string>())("target", "berth X,Y,PSI_DEG (m, m, deg)",
        cxxopts::value<std::string>()->default_value("75,35,15"))("tolerance",
        "docking tolerance, percent of each target component (default: 5 calm, 10 "
        "waves, from the scenario)",
        cxxopts::value<std::string>())("time-limit",
        "sim time after which the run ends TIMEOUT (s; default: "
        "the scenario's)",
        cxxopts::value<std::string>())("db",
        "log database to append the run to (default: a temporary one, removed)",
        cxxopts::value<std::string>())("json", "print one JSON object instead of the table")(
        "interval", "table row every this many seconds of sim time (s)",
        cxxopts::value<std::string>()->default_value("10"))("scenario",
        "scenario file for the wave parameters and run settings (default: the "
        "paper's Table 3)",
        cxxopts::value<std::string>())("domain", "DDS domain id 0..232 (default: 110 + pid % 100)",
        cxxopts::value<std::string>())("config", "ship file (TOML) for plant and controller",
        cxxopts::value<std::string>()->default_value(""))("log-level",
        "children's log level (trace .. off)",
        cxxopts::value<std::string>()->default_value("warn"))(
        "quiet", "do not re-print the children's output")("attach",
        "fly the plant, controller and logger already running on --domain (a compose "
        "deployment, `harbour up`) instead of starting them: the controller flies its own model "
        "(--model is then optional); --db must be that logger's file")("attach-timeout",
        "with --attach: how long to wait for them to announce themselves (s)",
        cxxopts::value<std::string>()->default_value("60"))("feed",
        "where the controller's states come from: plant (its ShipState, lockstep) or nmea (the "
        "plant as a simulated GNSS receiver → harbour-nav, in real time)",
        cxxopts::value<std::string>()->default_value("plant"))(
        "gpsd", "--feed nmea: through gpsd (simulated receiver → gpsd → harbour-nav)")("warp",
        "--feed nmea: sim seconds per wall second (without --gpsd; gpsd's path times the heading "
        "on the wall clock)",
        cxxopts::value<std::string>()->default_value("1"))("harbour",
        "--feed nmea: harbour file with the datum (default: the shipped example)",
        cxxopts::value<std::string>())("h,help", "this help");
    harbour::cli::add_pin_flag(opts);
    harbour::cli::add_security_flag(opts);
    const auto parsed = harbour::cli::parse_or_help(opts, argc, argv,
        "Exit status: 0 docked, 1 not docked (TIMEOUT, FAULT, ABORTED), 2 bad "
        "input.\n--json prints {docked, time_s, steps, final {x, y, psi_deg, u}, "
        "error {x, y, psi_deg}, run_id, outcome, reason, tolerance}.\n");
    if (!parsed) {
        std::exit(harbour::common::exit_ok);
    }
    const auto& args = *parsed;
    predict_options o;
    o.attach = args.count("attach") != 0;
    o.security_dir = harbour::cli::read_security_flag(args);
    if (!args.count("model") && !o.attach) {
        throw harbour::common::input_error("--model FILE is required");
    }
    if (args.count("model")) {
        o.model = args["model"].as<std::string>();
    }
    if (o.attach) {
        o.attach_timeout_s = harbour::common::parse_number(
            args["attach-timeout"].as<std::string>(), "--attach-timeout");
        if (!(o.attach_timeout_s > 0.0 && o.attach_timeout_s <= 3600.0)) {
            throw harbour::common::input_error("--attach-timeout: must be in (0, 3600] s");
        }
        if (!args.count("domain") || !args.count("db")) {
            throw harbour::common::input_error("--attach: give the --domain the processes run on "
                                               "and the --db their logger writes");
        }
    }
    const auto cond = args["condition"].as<std::string>();
    if (cond != "calm" && cond != "waves") {
        throw harbour::common::input_error("--condition: '" + cond + "' is not one of calm, waves");
    }
    o.condition
        = cond == "calm" ? harbour::scenario::condition::calm : harbour::scenario::condition::waves;
    if (!args.count("initial")) {
        throw harbour::common::input_error("--initial X,Y,PSI_DEG is required");
    }
    o.initial
        = harbour::dynamics::parse_initial_state(args["initial"].as<std::string>(), "--initial");
    const auto target = parse_pose(args["target"].as<std::string>(), "--target");
    const std::string scenario_path = args.count("scenario")
        ? args["scenario"].as<std::string>()
        : harbour::config::find_share_file(
            harbour::scenario::default_scenario_relative, harbour::cli::executable_dir());
    o.sc = harbour::scenario::load_scenario(scenario_path);
    o.goal.x_m = target.x;
    o.goal.y_m = target.y;
    o.goal.psi_rad = target.psi;
    o.goal.tolerance = o.sc.tolerance(o.condition);
    if (args.count("tolerance")) {
        const double pct
            = harbour::common::parse_number(args["tolerance"].as<std::string>(), "--tolerance");
        if (!(pct > 0.0 && pct <= 100.0)) {
            throw harbour::common::input_error("--tolerance: must be in (0, 100] percent");
        }
        o.goal.tolerance = pct / 100.0;
    }
    o.time_limit_s = o.sc.time_limit_s;
    if (args.count("time-limit")) {
        o.time_limit_s
            = harbour::common::parse_number(args["time-limit"].as<std::string>(), "--time-limit");
        if (!(o.time_limit_s > 0.0 && o.time_limit_s <= 1e5)) {
            throw harbour::common::input_error("--time-limit: must be in (0, 1e5] s");
        }
    }
    if (args.count("db")) {
        o.db = fs::absolute(args["db"].as<std::string>()).string();
    }
    o.json = args.count("json") != 0;
    o.interval_s = harbour::common::parse_number(args["interval"].as<std::string>(), "--interval");
    if (!(o.interval_s > 0.0)) {
        throw harbour::common::input_error("--interval: must be > 0 s");
    }
    if (args.count("domain")) {
        o.domain = static_cast<int>(
            harbour::common::parse_integer(args["domain"].as<std::string>(), "--domain", 0, 232));
    }
    o.config = args["config"].as<std::string>();
    if (!o.config.empty()) {
        o.config = fs::absolute(o.config).string();
        (void)harbour::config::load_ship_file(o.config); // a bad ship file: say so now
    }
    o.log_level = args["log-level"].as<std::string>();
    o.quiet = args.count("quiet") != 0 || o.json;
    o.pin = harbour::cli::read_pin_flag(args);
    o.feed = args["feed"].as<std::string>();
    if (o.feed != "plant" && o.feed != "nmea") {
        throw harbour::common::input_error("--feed: '" + o.feed + "' is not one of plant, nmea");
    }
    o.gpsd = args.count("gpsd") != 0;
    o.warp = harbour::common::parse_number(args["warp"].as<std::string>(), "--warp");
    if (!(o.warp > 0.0 && o.warp <= 100.0)) {
        throw harbour::common::input_error("--warp: must be in (0, 100]");
    }
    if (o.feed != "nmea" && (o.gpsd || args.count("harbour") || args.count("warp"))) {
        throw harbour::common::input_error("--gpsd, --warp and --harbour go with --feed nmea");
    }
    if (o.gpsd && o.warp != 1.0) {
        throw harbour::common::input_error(
            "--warp with --gpsd: gpsd passes no rate of turn, harbour-nav then takes it from the "
            "heading's rate on the wall clock, which is only right at warp 1");
    }
    if (args.count("harbour")) {
        o.harbour_file = fs::absolute(args["harbour"].as<std::string>()).string();
    }
    return o;
}

// A network knows only the region its training data covered: warn (not refuse) when the target
// pose lies more than 3 standard deviations of the training inputs away. (Initial headings are
// not checked this way: the campaigns' ±90° starts are themselves 3σ from the mean heading.)
void warn_outside_training(const harbour::ann::model& m, const predict_options& o)
{
    harbour::ann::feature_set fs_kind;
    try {
        fs_kind = harbour::ann::feature_set_from_string(m.feature_set);
    } catch (const harbour::common::input_error&) {
        return; // the controller refuses it with its own message
    }
    const harbour::ann::berth_pose berth{o.goal.x_m, o.goal.y_m, o.goal.psi_rad};
    auto check = [&](const char* what, const harbour::dynamics::state& s) {
        const harbour::ann::motion_state ms{s.x, s.y, s.psi, s.u, s.v, s.r};
        const Eigen::VectorXd f = harbour::ann::compute_features(fs_kind, ms, berth);
        for (Eigen::Index i = 0; i < f.size() && i < m.input_scaler.mean.size(); ++i) {
            const double z = (f[i] - m.input_scaler.mean[i]) / m.input_scaler.scale[i];
            if (std::abs(z) > 3.0) {
                std::fprintf(stderr,
                    "harbour predict: warning: the %s is outside the model's training "
                    "region (%s = %.3g %s is %.1f standard deviations from the training "
                    "mean); the prediction may not dock\n",
                    what, m.features[static_cast<std::size_t>(i)].name.c_str(), f[i],
                    m.features[static_cast<std::size_t>(i)].unit.c_str(), z);
                return;
            }
        }
    };
    // A model whose inputs do not include the berth learned one berth: the target is checked as
    // a pose the boat ends at.
    harbour::dynamics::state at_target;
    at_target.x = o.goal.x_m;
    at_target.y = o.goal.y_m;
    at_target.psi = o.goal.psi_rad;
    if (fs_kind != harbour::ann::feature_set::berth) {
        check("target", at_target);
    } else {
        const auto trained = m.provenance.value("berth", nlohmann::json::object());
        if (trained.is_object() && trained.contains("x")) {
            const double dx = trained.value("x", o.goal.x_m) - o.goal.x_m;
            const double dy = trained.value("y", o.goal.y_m) - o.goal.y_m;
            if (std::hypot(dx, dy) > 10.0) {
                std::fprintf(stderr,
                    "harbour predict: warning: the target is %.0f m from the "
                    "berth the model was trained for\n",
                    std::hypot(dx, dy));
            }
        }
    }
}

int run_predict(int argc, char** argv)
{
    const predict_options o = parse_options(argc, argv);
    // A bad model is bad input: load and check it before any process starts (the controller
    // checks it again itself).
    if (!o.model.empty()) {
        const harbour::ann::model m = harbour::ann::load_model(o.model);
        warn_outside_training(m, o);
    }

    const harbour::cli::scratch_log scratch(o.db, "predict");
    const std::string& db = scratch.path();

    harbour::cli::run_spec spec;
    spec.run_id = harbour::cli::next_run_id(db);
    spec.condition = o.condition;
    spec.initial = o.initial;
    spec.goal = o.goal;
    spec.waves = o.sc.waves;
    spec.seed = o.sc.seed;
    spec.dt_s = o.sc.dt_s;
    spec.substeps = o.sc.substeps;
    spec.time_limit_s = o.time_limit_s;
    spec.step_timeout_s = o.sc.step_timeout_s;
    spec.run_timeout_s = 120.0 + o.time_limit_s / 10.0;
    const bool feed = o.feed == "nmea";
    if (feed) {
        spec.realtime = true;
        spec.warp = o.warp;
        spec.run_timeout_s = 60.0 + o.time_limit_s / o.warp;
    }

    harbour::cli::session_options so;
    so.domain = o.domain;
    so.db = db;
    so.log_level = o.log_level;
    so.config = o.config;
    so.quiet_children = o.quiet;
    so.pin = o.pin;
    so.with_waves = o.condition == harbour::scenario::condition::waves;
    so.commander = "controller";
    so.model = o.model.empty() ? std::string() : fs::absolute(o.model).string();
    so.attach = o.attach;
    so.security_dir = o.security_dir;
    so.attach_timeout_s = o.attach_timeout_s;
    so.feed = o.feed;
    so.gpsd = o.gpsd;
    so.harbour_file = o.harbour_file;
    harbour::cli::run_result r;
    {
        harbour::cli::cosim_session session(so);
        if (o.attach) {
            // The deployment's logger is there now: the run follows the ones in its log.
            if (!fs::exists(db)) {
                throw harbour::common::input_error("--attach: no log " + db
                    + " — give --db the file the deployment's logger writes");
            }
            spec.run_id = harbour::cli::next_run_id(db);
        }
        if (!o.json) {
            std::printf("predict: model %s, %s, from (%.2f m, %.2f m, %.1f°) to (%.2f m, %.2f m, "
                        "%.1f°) within %.0f %%; %s\n",
                (o.model.empty() ? std::string("(the controller's own)") : o.model).c_str(),
                harbour::scenario::name_of(o.condition).data(), o.initial.x, o.initial.y,
                o.initial.psi / deg, o.goal.x_m, o.goal.y_m, o.goal.psi_rad / deg,
                o.goal.tolerance * 100.0, session.describe_children().c_str());
            std::fflush(stdout);
        }
        r = session.run(spec);
        if (!session.stop()) {
            std::fprintf(stderr, "harbour predict: the logger did not exit cleanly\n");
        }
    }
    const bool docked = r.outcome == "DOCKED";
    const harbour::logstore::reader log(db);
    const auto rows = log.steps(so.vessel, spec.run_id);
    // Through the feed, the boat's true state (logged by the plant beside it) at the end.
    std::optional<harbour::dynamics::state> truth;
    harbour::guidance::docking_error truth_err{};
    if (feed) {
        const auto t = log.steps(so.vessel + ".truth", spec.run_id);
        if (!t.empty()) {
            const auto& last = t.back().state;
            truth = harbour::dynamics::state{last.x, last.y, last.psi, last.u, last.v, last.r};
            truth_err = harbour::guidance::error_to(*truth, o.goal);
        }
    }
    if (o.json) {
        nlohmann::json j;
        j["docked"] = docked;
        j["outcome"] = r.outcome;
        j["reason"] = r.reason;
        j["run_id"] = spec.run_id;
        j["condition"] = harbour::scenario::name_of(o.condition);
        j["time_s"] = std::isnan(r.t_s) ? nlohmann::json(nullptr) : nlohmann::json(r.t_s);
        j["steps"] = r.step;
        j["tolerance"] = o.goal.tolerance;
        j["initial"] = {{"x", o.initial.x}, {"y", o.initial.y}, {"psi_deg", o.initial.psi / deg}};
        j["target"] = {{"x", o.goal.x_m}, {"y", o.goal.y_m}, {"psi_deg", o.goal.psi_rad / deg}};
        j["final"] = {{"x", r.final_state.x}, {"y", r.final_state.y},
            {"psi_deg", r.final_state.psi / deg}, {"u", r.final_state.u}};
        j["error"] = {{"x", r.err.x_m}, {"y", r.err.y_m}, {"psi_deg", r.err.psi_rad / deg}};
        j["db"] = o.db.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.db);
        j["feed"] = o.feed;
        if (truth) {
            j["truth_final"] = {
                {"x", truth->x}, {"y", truth->y}, {"psi_deg", truth->psi / deg}, {"u", truth->u}};
            j["truth_error"] = {
                {"x", truth_err.x_m}, {"y", truth_err.y_m}, {"psi_deg", truth_err.psi_rad / deg}};
        }
        std::cout << j.dump() << '\n';
    } else {
        std::printf("\n%8s %9s %9s %9s %7s %7s %9s %9s %7s\n", "t_s", "x_m", "y_m", "psi_deg",
            "u_mps", "v_mps", "r_deg_s", "rudder_deg", "rpm");
        double next_t = 0.0;
        for (std::size_t i = 0; i < rows.size(); ++i) {
            const auto& s = rows[i].state;
            const bool last = i + 1 == rows.size();
            if (s.t + 1e-9 < next_t && !last) {
                continue;
            }
            next_t = s.t + o.interval_s;
            const double rudder = rows[i].command ? rows[i].command->rudder / deg : NAN;
            const double rpm = rows[i].command ? rows[i].command->rpm : NAN;
            std::printf("%8.1f %9.2f %9.2f %9.2f %7.3f %7.3f %9.3f %9.2f %7.0f\n", s.t, s.x, s.y,
                s.psi / deg, s.u, s.v, s.r / deg, rudder, rpm);
        }
        if (docked) {
            std::printf("\nDOCKED at t = %.1f s (step %lld): error x %+.2f m, y %+.2f m, ψ %+.2f° "
                        "(tolerance %.3g m, %.3g m, %.3g°)\n",
                r.t_s, static_cast<long long>(r.step), r.err.x_m, r.err.y_m, r.err.psi_rad / deg,
                o.goal.tolerance * std::abs(o.goal.x_m), o.goal.tolerance * std::abs(o.goal.y_m),
                o.goal.tolerance * std::abs(o.goal.psi_rad) / deg);
        } else {
            std::printf("\nNOT DOCKED: %s%s%s\n", r.outcome.c_str(), r.reason.empty() ? "" : " — ",
                r.reason.c_str());
        }
        if (truth) {
            std::printf("true state at the end: error x %+.2f m, y %+.2f m, ψ %+.2f° (the feed's "
                        "above)\n",
                truth_err.x_m, truth_err.y_m, truth_err.psi_rad / deg);
        }
        if (!o.db.empty()) {
            std::printf("run %u logged in %s\n", spec.run_id, o.db.c_str());
        }
    }
    std::fflush(stdout);
    return docked ? harbour::common::exit_ok : harbour::common::exit_failure;
}

const harbour::cli::registrar reg("predict",
    "let a trained network dock the boat from an initial state "
    "(processes in lockstep)",
    run_predict);

} // namespace
