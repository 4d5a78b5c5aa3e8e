// `harbour improve`: a network that learns from its own mistakes (data aggregation, DAgger). Each
// round flies the current model from N random starts with the demonstrator alongside in shadow
// (harbour-pilot --shadow: it answers every state the network visits on ShipCommandShadow, which
// the plant never obeys and the logger stores as shadow_commands), then retrains on every label
// so far — the demonstrations in --db plus each round's states labelled by the shadow pilot — and
// the next round flies the new model. The last one is written to --out (docs/training.md,
// "Improving a model on its own runs").
//
// Exit 0 when every round ran, 2 bad input, 1 when a round could not be flown (a child died, runs
// never flew or were ABORTED) or a retraining failed.

#include "cli_flags.hpp"
#include "command.hpp"
#include "cosim_session.hpp"
#include "evaluation.hpp"
#include "harbour/ann/features.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dataset/dataset.hpp"
#include "harbour/logstore/reader.hpp"
#include "harbour/logstore/records.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/trainer/retrain.hpp"
#include "harbour/trainer/training.hpp"

#include <cxxopts.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace cli = harbour::cli;
namespace ann = harbour::ann;
namespace ds = harbour::dataset;
namespace hc = harbour::common;
using harbour::common::input_error;
using json = nlohmann::json;

// Round k draws its starts with the base seed + k (k = 1 … R); the base defaults to the
// scenario's [run] seed + 2 000 000, clear of a default campaign (the seed itself) and of a
// default evaluation (+ 1 000 000), so no round flies a held-out start.
constexpr std::uint64_t improve_seed_offset = 2'000'000;

// commands.source / shadow_commands.source of the demonstrator's answers.
const std::string pilot_source = "PILOT";

struct improve_options {
    std::string model; // absolute
    ann::model start_model;
    harbour::scenario::condition condition = harbour::scenario::condition::calm;
    harbour::scenario::scenario sc;
    std::size_t count = 0;
    std::uint64_t base_seed = 0;
    bool berths = false;
    std::optional<std::uint64_t> berth_base_seed; // given: round k uses it + k
    int rounds = 2;
    std::string db; // absolute
    std::string out;
    ann::feature_set features = ann::feature_set::paper;
    harbour::trainer::fit_request fit;
    int vessels = 4;
    int domain = -1;
    std::string config;
    std::string log_level = "warn";
    bool quiet = true;
    std::string pin = "auto";
    double time_limit_s = 0.0;
    double step_timeout_s = 0.0;
    double run_timeout_s = 120.0;
    std::string command_line;
};

const char* const epilogue
    = "Rounds: round k (1..R) flies model v(k-1) (v0: --model) with harbour-controller from N "
      "starts drawn from the scenario's [starts] box with seed S + k, where S is SEED of "
      "--starts random:N:SEED or by default the scenario's [run] seed + 2000000 (so 2000001 + k "
      "for the shipped scenarios: never a default campaign's or evaluation's draw). "
      "harbour-pilot runs beside it in shadow and labels every state the network visits; the "
      "logger stores those labels in the log's shadow_commands table. Then model vk is trained "
      "on every state of --db labelled by the pilot: its own commands in the demonstration runs, "
      "its shadow labels in the network's runs.\n"
      "Berths: --berths random draws round k's berths with the round's start seed (its own "
      "stream); --berths random:SEED with SEED + k.\n"
      "Training: the architecture, epochs, batch size, alpha, learning rate, split and seed "
      "default to those recorded in --model; --features to its recipe. Intermediate models go "
      "beside --out as NAME.vK.json; vR is --out itself.\n"
      "Output: one line per round, 'round k: docked n/N, mean time T s, model vK' (T over the "
      "docked runs), with the labels added and the training errors.\n"
      "Exit status: 0 every round ran, 2 bad input, 1 a round could not be flown (a child died, "
      "runs never flew or were ABORTED) or a training failed.\n";

improve_options parse_options(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "Improve a trained network on its own runs (DAgger): fly it, let the demonstrator label "
        "every state it visited (in shadow), retrain on all labels so far, repeat.");
    // clang-format off
    opts.add_options()
        ("model", "model file to start from (JSON, from harbour train)",
         cxxopts::value<std::string>())
        ("condition", "calm or waves", cxxopts::value<std::string>()->default_value("calm"))
        ("starts", "random:N[:SEED]: N starts per round from the scenario's [starts] box; round k "
         "draws with SEED + k (default SEED: the scenario's [run] seed + 2000000)",
         cxxopts::value<std::string>())
        ("rounds", "rounds of fly, label, retrain (1..100)",
         cxxopts::value<std::string>()->default_value("2"))
        ("db", "log with the demonstrations; every round's runs and labels are added to it",
         cxxopts::value<std::string>())
        ("out", "final model file to write (JSON)", cxxopts::value<std::string>())
        ("berths", "random[:SEED]: each run's berth drawn from the scenario's [berths] box",
         cxxopts::value<std::string>())
        ("features", "input recipe: paper, kinematic or berth (default: the model's)",
         cxxopts::value<std::string>())
        ("vessels", "fly each round over this many vessels in parallel (1..64)",
         cxxopts::value<std::string>()->default_value("4"))
        ("epochs", "passes over the training data (default: the model's)",
         cxxopts::value<std::string>())
        ("layers", "hidden layers (default: the model's)", cxxopts::value<std::string>())
        ("width", "units per hidden layer (default: the model's)", cxxopts::value<std::string>())
        ("activation", "hidden activation (default: the model's)", cxxopts::value<std::string>())
        ("batch-size", "Adam minibatch (default: the model's)", cxxopts::value<std::string>())
        ("alpha", "L2 penalty (default: the model's)", cxxopts::value<std::string>())
        ("learning-rate", "Adam step size (default: the model's)", cxxopts::value<std::string>())
        ("seed", "seed of split, initial weights and batch order (default: the model's)",
         cxxopts::value<std::string>())
        ("test-fraction", "samples held out for the test error (default: the model's)",
         cxxopts::value<std::string>())
        ("validation-fraction", "part of the rest held out for validation (default: the "
         "model's)", cxxopts::value<std::string>())
        ("scenario", "scenario file (default: the paper's Table 3)", cxxopts::value<std::string>())
        ("domain", "DDS domain id 0..232 (default: 110 + pid % 100)",
         cxxopts::value<std::string>())
        ("config", "ship file (TOML) for plant, controller and pilot",
         cxxopts::value<std::string>()->default_value(""))
        ("time-limit", "sim time after which a run ends TIMEOUT (s; default: the scenario's)",
         cxxopts::value<std::string>())
        ("step-timeout", "wall time the plant waits for an answer before ABORTED (s; default: "
         "the scenario's)", cxxopts::value<std::string>())
        ("run-timeout", "wall time allowed per run (s)",
         cxxopts::value<std::string>()->default_value("120"))
        ("log-level", "children's log level (trace .. off)",
         cxxopts::value<std::string>()->default_value("warn"))
        ("verbose", "re-print the children's output")
        ("h,help", "this help");
    // clang-format on
    cli::add_pin_flag(opts);
    const auto parsed = cli::parse_or_help(opts, argc, argv, epilogue);
    if (!parsed) {
        std::exit(hc::exit_ok);
    }
    const auto& args = *parsed;
    improve_options o;
    for (int i = 0; i < argc; ++i) {
        o.command_line += (i ? " " : "") + std::string(argv[i]);
    }
    for (const char* required : {"model", "starts", "db", "out"}) {
        if (!args.count(required)) {
            throw input_error(std::string("--") + required + " is required (see --help)");
        }
    }
    o.model = fs::absolute(cli::single_flag(args, "model")).string();
    const auto cond = cli::single_flag(args, "condition");
    if (cond != "calm" && cond != "waves") {
        throw input_error("--condition: '" + cond + "' is not one of calm, waves");
    }
    o.condition
        = cond == "calm" ? harbour::scenario::condition::calm : harbour::scenario::condition::waves;
    const auto starts = harbour::scenario::parse_start_spec(cli::single_flag(args, "starts"));
    const std::string scenario_path = args.count("scenario")
        ? cli::single_flag(args, "scenario")
        : harbour::config::find_share_file(
            harbour::scenario::default_scenario_relative, cli::executable_dir());
    o.sc = harbour::scenario::load_scenario(scenario_path);
    o.count = starts.count;
    o.base_seed = starts.seed_given ? starts.seed : o.sc.seed + improve_seed_offset;
    if (args.count("berths")) {
        const auto b = harbour::scenario::parse_berth_spec(cli::single_flag(args, "berths"));
        o.berths = true;
        if (b.seed_given) {
            o.berth_base_seed = b.seed;
        }
        (void)cli::drawn_goal(o.sc, o.condition, harbour::scenario::berth{});
    }
    o.rounds
        = static_cast<int>(hc::parse_integer(cli::single_flag(args, "rounds"), "--rounds", 1, 100));
    const auto db = cli::single_flag(args, "db");
    if (db.empty()) {
        throw input_error("--db: give a file name");
    }
    o.db = fs::absolute(db).string();
    if (!fs::exists(o.db)) {
        throw input_error("--db: " + o.db + " does not exist (the demonstrations to start from)");
    }
    o.out = cli::single_flag(args, "out");
    if (o.out.empty()) {
        throw input_error("--out: give a file name");
    }
    o.vessels = static_cast<int>(
        hc::parse_integer(cli::single_flag(args, "vessels"), "--vessels", 1, 64));
    if (args.count("domain")) {
        o.domain = static_cast<int>(
            hc::parse_integer(cli::single_flag(args, "domain"), "--domain", 0, 232));
    }
    o.config = cli::single_flag(args, "config");
    if (!o.config.empty()) {
        o.config = fs::absolute(o.config).string();
        (void)harbour::config::load_ship_file(o.config);
    }
    o.time_limit_s = cli::number_flag(args, "time-limit", o.sc.time_limit_s);
    if (!(o.time_limit_s > 0.0 && o.time_limit_s <= 1e5)) {
        throw input_error("--time-limit: must be in (0, 1e5] s");
    }
    o.step_timeout_s = cli::number_flag(args, "step-timeout", o.sc.step_timeout_s);
    if (!(o.step_timeout_s > 0.0 && o.step_timeout_s <= 3600.0)) {
        throw input_error("--step-timeout: must be in (0, 3600] s");
    }
    o.run_timeout_s = cli::number_flag(args, "run-timeout", 120.0);
    if (!(o.run_timeout_s > 0.0 && o.run_timeout_s <= 1e6)) {
        throw input_error("--run-timeout: must be in (0, 1e6] s");
    }
    o.log_level = cli::single_flag(args, "log-level");
    o.quiet = args.count("verbose") == 0;
    o.pin = cli::read_pin_flag(args);

    // The model: a bad one is bad input, before any process starts.
    o.start_model = ann::load_model(o.model);
    o.features = ann::feature_set_from_string(
        args.count("features") ? cli::single_flag(args, "features") : o.start_model.feature_set);
    // Its successors are trained the way it was (harbour-trainer --like does the same), each
    // flag overriding one recorded value; a flagged activation replaces a recorded one unread.
    json training = o.start_model.training;
    if (args.count("activation") && training.is_object()) {
        training.erase("activation");
    }
    try {
        o.fit = harbour::trainer::recorded_request(training, o.start_model.provenance);
    } catch (const input_error& e) {
        throw input_error("--model " + o.model + ": its recorded training: " + e.what());
    }
    auto& f = o.fit;
    const auto integer = [&](const char* flag, int& field, long long lo, long long hi) {
        if (args.count(flag)) {
            field = static_cast<int>(
                hc::parse_integer(cli::single_flag(args, flag), std::string("--") + flag, lo, hi));
        }
    };
    integer("layers", f.arch.layers, 1, 100);
    integer("width", f.arch.width, 1, 100000);
    if (args.count("activation")) {
        try {
            f.arch.hidden = ann::activation_from_string(cli::single_flag(args, "activation"));
        } catch (const input_error& e) {
            throw input_error(std::string("--activation: ") + e.what());
        }
    }
    integer("epochs", f.train.epochs, 1, 10000000);
    integer("batch-size", f.train.batch_size, 1, 1000000);
    f.train.alpha = cli::number_flag(args, "alpha", f.train.alpha);
    if (!(f.train.alpha >= 0.0)) {
        throw input_error("--alpha must be ≥ 0");
    }
    f.train.adam.learning_rate
        = cli::number_flag(args, "learning-rate", f.train.adam.learning_rate);
    if (!(f.train.adam.learning_rate > 0.0)) {
        throw input_error("--learning-rate must be > 0");
    }
    if (args.count("seed")) {
        const auto seed = static_cast<std::uint64_t>(hc::parse_integer(
            cli::single_flag(args, "seed"), "--seed", 0, std::numeric_limits<long long>::max()));
        f.train.seed = seed;
        f.split.seed = seed;
    }
    f.split.test_fraction = cli::number_flag(args, "test-fraction", f.split.test_fraction);
    f.split.validation_fraction
        = cli::number_flag(args, "validation-fraction", f.split.validation_fraction);
    if (!(f.split.test_fraction > 0.0 && f.split.test_fraction < 1.0)) {
        throw input_error("--test-fraction: must be in (0, 1)");
    }
    if (!(f.split.validation_fraction >= 0.0 && f.split.validation_fraction < 1.0)) {
        throw input_error("--validation-fraction: must be in [0, 1)");
    }
    // The log must be one: a damaged file is bad input too.
    (void)cli::next_run_id(o.db);
    return o;
}

// `out` with ".vK" before its extension: where model vK (K < R) is kept.
std::string version_path(const std::string& out, int k)
{
    fs::path p(out);
    const std::string ext = p.has_extension() ? p.extension().string() : std::string(".json");
    p.replace_extension();
    return p.string() + ".v" + std::to_string(k) + ext;
}

// The states of the runs the network answered (the plant's last state of a run is answered by
// nobody) and how many of them the shadow pilot labelled.
struct label_count {
    std::size_t states = 0, labelled = 0;
};

label_count count_labels(const std::string& db, const std::vector<cli::run_result>& results)
{
    const harbour::logstore::reader log(db);
    label_count c;
    std::vector<std::int64_t> ids;
    for (const auto& r : results) {
        ids.push_back(r.run_id);
    }
    // Every state the network's runs visited, and those with the pilot's label: the network's
    // own commands are ANN, so with "PILOT" only the shadow labels count.
    const auto labelled = log.dataset(ids, {}, false, false, pilot_source);
    c.labelled = labelled.size();
    for (const auto& r : results) {
        for (const auto& step : log.steps(r.vessel, r.run_id)) {
            c.states += step.command ? 1 : 0;
        }
    }
    return c;
}

int run_improve(int argc, char** argv)
{
    const improve_options o = parse_options(argc, argv);
    const std::string cond(harbour::scenario::name_of(o.condition));
    ds::selection sel;
    sel.condition = o.condition == harbour::scenario::condition::calm ? ds::condition_filter::calm
                                                                      : ds::condition_filter::waves;
    sel.label_source = pilot_source;
    std::printf("improve: model %s (%s inputs, retrained as %s), %s, %d round%s of %zu runs, "
                "starts seed %llu + round, log %s\n",
        o.model.c_str(), o.start_model.feature_set.c_str(),
        std::string(ann::to_string(o.features)).c_str(), cond.c_str(), o.rounds,
        o.rounds == 1 ? "" : "s", o.count, static_cast<unsigned long long>(o.base_seed),
        o.db.c_str());
    std::fflush(stdout);

    std::string model_path = o.model;
    int domain = o.domain;
    for (int k = 1; k <= o.rounds; ++k) {
        const std::uint64_t seed = o.base_seed + static_cast<std::uint64_t>(k);
        std::optional<std::uint64_t> berth_seed;
        if (o.berths) {
            berth_seed
                = o.berth_base_seed ? *o.berth_base_seed + static_cast<std::uint64_t>(k) : seed;
        }
        const auto runs
            = cli::draw_runs(o.sc, cli::draw_request{o.condition, o.count, seed, berth_seed});
        cli::batch_settings bs;
        bs.run_seed = seed;
        bs.time_limit_s = o.time_limit_s;
        bs.step_timeout_s = o.step_timeout_s;
        bs.run_timeout_s = o.run_timeout_s;
        const auto specs = cli::make_specs(o.sc, runs, cli::next_run_id(o.db), bs);

        cli::session_options so;
        so.domain = domain;
        so.vessels = o.vessels;
        so.db = o.db;
        so.log_level = o.log_level;
        so.config = o.config;
        so.quiet_children = o.quiet;
        so.pin = o.pin;
        so.commander = "controller";
        so.model = model_path;
        so.shadow_pilot = true;
        const auto batch = cli::fly_batch(so, specs,
            [&](const cli::cosim_session& session) { domain = session.options().domain; });
        const auto summary = cli::summarise(batch.results);

        double time_sum = 0.0;
        for (const auto& r : batch.results) {
            if (r.outcome == harbour::logstore::outcome_docked) {
                time_sum += r.t_s;
            }
        }
        const double mean_time = summary.docked == 0
            ? std::numeric_limits<double>::quiet_NaN()
            : time_sum / static_cast<double>(summary.docked);
        std::string failure = batch.stop_reason;
        if (failure.empty() && summary.flown < summary.total) {
            failure = std::to_string(summary.total - summary.flown) + " of "
                + std::to_string(summary.total) + " runs never flew";
        }
        const auto aborted = summary.outcomes.count(harbour::logstore::outcome_aborted)
            ? summary.outcomes.at(harbour::logstore::outcome_aborted)
            : std::size_t{0};
        if (failure.empty() && aborted > 0) {
            failure = std::to_string(aborted)
                + " runs ABORTED (a process did not answer within the step timeout)";
        }
        if (failure.empty() && !batch.logger_ok) {
            failure = "the logger did not exit cleanly";
        }
        if (!failure.empty()) {
            std::fprintf(stderr, "harbour improve: round %d: %s\n", k, failure.c_str());
            return hc::exit_failure;
        }
        const auto labels = count_labels(o.db, batch.results);

        // Retrain on everything the pilot labelled so far.
        const ds::samples s = ds::load(o.db, sel, o.features);
        const harbour::trainer::fit_outcome fit
            = harbour::trainer::fit_one(s, sel, o.fit, o.command_line);
        ann::model m = fit.model;
        m.provenance["improve"] = json{{"round", k}, {"rounds", o.rounds}, {"from_model", o.model},
            {"flown_model", model_path}, {"start_seed", seed},
            {"berth_seed", berth_seed ? json(*berth_seed) : json(nullptr)}, {"starts", o.count},
            {"docked", summary.docked}};
        const std::string next = k == o.rounds ? o.out : version_path(o.out, k);
        ann::save_model(m, next);

        char mean[32];
        if (std::isnan(mean_time)) {
            std::snprintf(mean, sizeof mean, "-");
        } else {
            std::snprintf(mean, sizeof mean, "%.1f", mean_time);
        }
        std::printf(
            "round %d: docked %zu/%zu, mean time %s s, model v%d; labels +%zu of %zu "
            "states answered (%zu runs, %lld samples in all); retrained v%d: train_mse %.6f "
            "test_mse %.6f → %s\n",
            k, summary.docked, summary.total, mean, k - 1, labels.labelled, labels.states,
            s.runs.size(), static_cast<long long>(s.x.cols()), k, fit.evaluation.train_mse,
            fit.evaluation.test_mse, next.c_str());
        std::fflush(stdout);
        model_path = fs::absolute(next).string();
    }
    std::printf("model: %s\n", o.out.c_str());
    return hc::exit_ok;
}

const cli::registrar reg("improve",
    "improve a trained network on its own runs: fly it, let the demonstrator label its states "
    "in shadow, retrain (DAgger)",
    run_improve);

} // namespace
