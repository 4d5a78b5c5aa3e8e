// `harbour train`: trains the paper's MLP (or its whole 100-configuration grid) on logged runs and
// writes the model file a controller loads (docs/training.md).
//
//   harbour train --db LOG --condition calm --out model.json [--grid paper] [--report DIR] ...
//
// Data: states ⋈ commands of the selected runs (libs/dataset; runs whose log is known to be
// incomplete are left out unless --allow-incomplete), features by recipe, split random
// (over samples) or by-run (whole runs held out), with a validation part taken from the training
// side. Scalers are fitted on the training part. A grid selects by validation error and records
// the paper's choice (lowest training error) beside it.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/ann/features.hpp"
#include "harbour/ann/fit.hpp"
#include "harbour/ann/isa.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dataset/dataset.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/node/convert.hpp"
#include "harbour/node/presence.hpp"
#include "harbour/protocol/peers.hpp"
#include "harbour/security/security.hpp"
#include "harbour/trainer/training.hpp"

#include <cxxopts.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace {

namespace ann = harbour::ann;
namespace ds = harbour::dataset;
using harbour::common::input_error;
using json = nlohmann::json;
using harbour::trainer::evaluation_json;
using harbour::trainer::make_model;
using harbour::trainer::metrics_json;
using harbour::trainer::physical_test_mse;
using harbour::trainer::utc_now;

struct train_config {
    std::string db;
    ds::selection selection;
    ann::feature_set features = ann::feature_set::paper;
    ds::split_options split;
    ann::architecture arch;
    bool grid = false;
    ann::train_options train;
    int jobs = 1;
    std::string out;
    std::string report_dir;
    std::string export_csv;
    bool quiet = false;
    std::string command_line;
    // --publish: the model as a ModelUpdate on this domain, for a running controller.
    bool publish = false;
    int domain = 0;
    std::string vessel = "boat1";
    std::string model_id;
    std::uint32_t model_version = 0;
    double publish_wait_s = 10.0;
    std::string security_dir; // --security: publish with DDS-Security as the trainer
};

std::string flag_value(const cxxopts::ParseResult& args, const char* name)
{
    return args[name].as<std::string>();
}

train_config parse_options(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "Train the ANN (MLP: state → rudder, rpm) on logged runs and write its model file.");
    // clang-format off
    opts.add_options()
        ("db", "log database (SQLite) written by harbour-logger / harbour campaign",
         cxxopts::value<std::string>())
        ("condition", "runs to use: calm, waves or all", cxxopts::value<std::string>())
        ("commander", "only runs steered by this commander (e.g. pilot; default: any)",
         cxxopts::value<std::string>()->default_value(""))
        ("docked-only", "only runs whose outcome is DOCKED")
        ("allow-incomplete", "also runs whose log is known to be incomplete (harbour runs: "
         "complete no); by default they are left out")
        ("features", "input recipe: paper (x, y, ψ), kinematic (+ u, v, r) or berth (pose in the "
         "berth frame + u, v, r)", cxxopts::value<std::string>()->default_value("paper"))
        ("split", "random (over samples, the paper's) or by-run (whole runs held out)",
         cxxopts::value<std::string>()->default_value("random"))
        ("test-fraction", "part held out for the test error, of samples or runs (-)",
         cxxopts::value<std::string>()->default_value("0.25"))
        ("validation-fraction", "part of the rest held out for validation / selection (-; 0: "
         "none)", cxxopts::value<std::string>()->default_value("0.1"))
        ("epochs", "passes over the training data", cxxopts::value<std::string>()->default_value("5000"))
        ("layers", "hidden layers", cxxopts::value<std::string>()->default_value("5"))
        ("width", "units per hidden layer", cxxopts::value<std::string>()->default_value("15"))
        ("activation", "hidden activation: relu, tanh, logistic or identity",
         cxxopts::value<std::string>()->default_value("relu"))
        ("grid", "train a grid instead of one network: paper (4 activations × 1..5 layers × "
         "3..15 units)", cxxopts::value<std::string>())
        ("seed", "seed of the split, initial weights and batch order (-)",
         cxxopts::value<std::string>()->default_value("0"))
        ("split-seed", "seed of the split alone, to vary the initial weights on a fixed split "
         "(default: --seed)", cxxopts::value<std::string>())
        ("jobs", "threads for --grid (default: all cores)", cxxopts::value<std::string>())
        ("batch-size", "Adam minibatch (samples; min(this, training samples) is used)",
         cxxopts::value<std::string>()->default_value("200"))
        ("alpha", "L2 penalty (-)", cxxopts::value<std::string>()->default_value("1e-4"))
        ("learning-rate", "Adam step size (-)", cxxopts::value<std::string>()->default_value("1e-3"))
        ("early-stopping", "stop when the validation error stops improving; keep the best weights")
        ("patience", "early stopping: epochs without improvement > tol before stopping",
         cxxopts::value<std::string>()->default_value("10"))
        ("tol", "early stopping: improvement that counts (standardised MSE)",
         cxxopts::value<std::string>()->default_value("1e-4"))
        ("out", "model file to write (JSON)", cxxopts::value<std::string>())
        ("report", "directory for metrics.json, loss.csv and (grid) grid.csv",
         cxxopts::value<std::string>())
        ("export-dataset", "also write the samples with their split part as CSV",
         cxxopts::value<std::string>())
        ("quiet", "no progress line on stderr")
        ("publish", "also send the model as a ModelUpdate (DDS) to running controllers")
        ("domain", "--publish: DDS domain id 0..232", cxxopts::value<std::string>())
        ("vessel", "--publish: vessel the model is for ('': every vessel without a model of its "
         "own)",
         cxxopts::value<std::string>()->default_value("boat1"))
        ("model-id", "--publish: model id (default: the --out file name without .json)",
         cxxopts::value<std::string>())
        ("model-version", "--publish: version of model-id (default: seconds since 1970, so a "
         "later training is newer)", cxxopts::value<std::string>())
        ("security", "--publish: with DDS-Security as the trainer role (harbour security init)",
            cxxopts::value<std::string>())
        ("publish-wait", "--publish: wait this long for a controller to receive it (s)",
         cxxopts::value<std::string>()->default_value("10"))
        ("h,help", "this help");
    // clang-format on
    const auto parsed = harbour::cli::parse_or_help(opts, argc, argv,
        "The model's metrics are mean squared errors on the standardised targets, "
        "averaged over samples and both outputs (train_mse, validation_mse, "
        "test_mse). With --grid the model written is the configuration with the "
        "lowest validation error; the paper's choice (lowest training error) is "
        "recorded beside it (and written as DIR/paper_choice_model.json with "
        "--report). Training follows scikit-learn's MLPRegressor (Adam, "
        "β 0.9/0.999, ε 1e-8, Glorot init, shuffled batches).\n");
    if (!parsed) {
        std::exit(harbour::common::exit_ok);
    }
    const auto& args = *parsed;
    for (const char* required : {"db", "condition", "out"}) {
        if (!args.count(required)) {
            throw input_error(std::string("--") + required + " is required (see --help)");
        }
    }
    namespace hc = harbour::common;
    train_config c;
    for (int i = 0; i < argc; ++i) {
        c.command_line += (i ? " " : "") + std::string(argv[i]);
    }
    c.db = flag_value(args, "db");
    c.selection.condition = ds::condition_from_string(flag_value(args, "condition"));
    c.selection.commander = flag_value(args, "commander");
    c.selection.only_docked = args.count("docked-only") > 0;
    c.selection.only_complete = args.count("allow-incomplete") == 0;
    c.features = ann::feature_set_from_string(flag_value(args, "features"));
    c.split.kind = ds::split_from_string(flag_value(args, "split"));
    c.split.test_fraction = hc::parse_number(flag_value(args, "test-fraction"), "--test-fraction");
    c.split.validation_fraction
        = hc::parse_number(flag_value(args, "validation-fraction"), "--validation-fraction");
    const auto seed = hc::parse_integer(
        flag_value(args, "seed"), "--seed", 0, std::numeric_limits<long long>::max());
    c.split.seed = static_cast<std::uint64_t>(seed);
    c.train.seed = static_cast<std::uint64_t>(seed);
    if (args.count("split-seed")) {
        c.split.seed = static_cast<std::uint64_t>(hc::parse_integer(flag_value(args, "split-seed"),
            "--split-seed", 0, std::numeric_limits<long long>::max()));
    }
    c.train.epochs
        = static_cast<int>(hc::parse_integer(flag_value(args, "epochs"), "--epochs", 1, 10000000));
    c.train.batch_size = static_cast<int>(
        hc::parse_integer(flag_value(args, "batch-size"), "--batch-size", 1, 1000000));
    c.train.alpha = hc::parse_number(flag_value(args, "alpha"), "--alpha");
    if (c.train.alpha < 0.0) {
        throw input_error("--alpha must be ≥ 0");
    }
    c.train.adam.learning_rate
        = hc::parse_number(flag_value(args, "learning-rate"), "--learning-rate");
    if (!(c.train.adam.learning_rate > 0.0)) {
        throw input_error("--learning-rate must be > 0");
    }
    c.train.patience = static_cast<int>(
        hc::parse_integer(flag_value(args, "patience"), "--patience", 0, 1000000));
    c.train.tol = hc::parse_number(flag_value(args, "tol"), "--tol");
    if (args.count("early-stopping")) {
        c.train.stop = ann::stopping::validation;
        if (!(c.split.validation_fraction > 0.0)) {
            throw input_error(
                "--early-stopping needs a validation part (--validation-fraction > 0)");
        }
    }
    c.arch.layers
        = static_cast<int>(hc::parse_integer(flag_value(args, "layers"), "--layers", 1, 100));
    c.arch.width
        = static_cast<int>(hc::parse_integer(flag_value(args, "width"), "--width", 1, 100000));
    try {
        c.arch.hidden = ann::activation_from_string(flag_value(args, "activation"));
    } catch (const input_error& e) {
        throw input_error(std::string("--activation: ") + e.what());
    }
    if (args.count("grid")) {
        if (flag_value(args, "grid") != "paper") {
            throw input_error("--grid: '" + flag_value(args, "grid")
                + "' is not a known grid "
                  "(expected paper)");
        }
        for (const char* single : {"layers", "width", "activation"}) {
            if (args[single].count()) {
                throw input_error(std::string("--") + single
                    + " and --grid exclude each other "
                      "(the grid sets every architecture)");
            }
        }
        if (!(c.split.validation_fraction > 0.0)) {
            throw input_error("--grid selects by validation error: --validation-fraction must "
                              "be > 0");
        }
        c.grid = true;
    }
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    c.jobs = args.count("jobs")
        ? static_cast<int>(hc::parse_integer(flag_value(args, "jobs"), "--jobs", 1, 1024))
        : static_cast<int>(cores);
    c.out = flag_value(args, "out");
    if (args.count("report")) {
        c.report_dir = flag_value(args, "report");
    }
    if (args.count("export-dataset")) {
        c.export_csv = flag_value(args, "export-dataset");
    }
    c.quiet = args.count("quiet") > 0;
    c.publish = args.count("publish") > 0;
    if (args.count("security") && !c.publish) {
        throw input_error("--security is only used with --publish");
    }
    if (c.publish) {
        std::string dir = args.count("security") ? harbour::cli::single_flag(args, "security") : "";
        // A deployment (compose) sets it once for every process.
        if (const char* env = std::getenv("HARBOUR_SECURITY");
            dir.empty() && env != nullptr && *env != '\0') {
            dir = env;
        }
        if (!dir.empty()) {
            c.security_dir = std::filesystem::absolute(dir);
            harbour::security::cyclone_fragment(c.security_dir, "trainer");
        }
    }
    if (c.publish) {
        if (!args.count("domain")) {
            throw input_error("--publish needs --domain (the controllers' DDS domain id)");
        }
        c.domain
            = static_cast<int>(hc::parse_integer(flag_value(args, "domain"), "--domain", 0, 232));
        // "" is the default model: every vessel without a model of its own.
        c.vessel = flag_value(args, "vessel");
        if (c.vessel.size() > 31) {
            throw input_error("--vessel must be at most 31 characters ('' is every vessel)");
        }
        c.model_id = args.count("model-id") ? flag_value(args, "model-id")
                                            : std::filesystem::path(c.out).stem().string();
        if (c.model_id.empty() || c.model_id.size() > 63) {
            throw input_error("--model-id must be 1..63 characters (got '" + c.model_id + "')");
        }
        c.model_version = args.count("model-version")
            ? static_cast<std::uint32_t>(hc::parse_integer(
                flag_value(args, "model-version"), "--model-version", 0, 4294967295LL))
            : static_cast<std::uint32_t>(std::time(nullptr));
        c.publish_wait_s = hc::parse_number(flag_value(args, "publish-wait"), "--publish-wait");
        if (!(c.publish_wait_s > 0.0)) {
            throw input_error("--publish-wait must be > 0 s");
        }
    } else {
        for (const char* only : {"domain", "model-id", "model-version"}) {
            if (args.count(only)) {
                throw input_error(std::string("--") + only + " is only used with --publish");
            }
        }
    }
    return c;
}

std::string format_duration(double s)
{
    char buf[32];
    if (!(s >= 0.0) || !std::isfinite(s)) {
        return "?";
    }
    const auto t = static_cast<long long>(s + 0.5);
    if (t >= 3600) {
        std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t / 60) % 60);
    } else if (t >= 60) {
        std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
    } else {
        std::snprintf(buf, sizeof buf, "%llds", t);
    }
    return buf;
}

// The progress line on stderr: which configuration, its epoch and loss, how long is left. Work
// is measured by ann::epoch_cost so that a grid's estimate is not fooled by its mix of small and
// large networks. Updated in place on a terminal, one line every 10 s otherwise.
class progress_meter {
public:
    progress_meter(const std::vector<ann::architecture>& configs, int inputs, int outputs,
        int epochs, bool enabled)
        : configs_(configs)
        , epochs_(epochs)
        , enabled_(enabled)
        , tty_(::isatty(STDERR_FILENO) != 0)
        , epoch_(configs.size())
        , loss_(configs.size())
        , start_(std::chrono::steady_clock::now())
    {
        for (const auto& a : configs_) {
            cost_.push_back(ann::epoch_cost(a, inputs, outputs));
            total_ += cost_.back();
        }
        for (std::size_t i = 0; i < configs_.size(); ++i) {
            epoch_[i] = 0;
            loss_[i] = std::numeric_limits<double>::quiet_NaN();
        }
        if (enabled_) {
            thread_ = std::thread([this] { loop(); });
        }
    }
    ~progress_meter() { stop(); }

    void update(std::size_t config, int epoch, double loss)
    {
        epoch_[config].store(epoch, std::memory_order_relaxed);
        loss_[config].store(loss, std::memory_order_relaxed);
    }
    void finished(std::size_t config) { epoch_[config].store(epochs_, std::memory_order_relaxed); }

    void stop()
    {
        if (!thread_.joinable()) {
            return;
        }
        {
            std::lock_guard lock(mutex_);
            stopping_ = true;
        }
        wake_.notify_all();
        thread_.join();
        if (tty_) {
            std::fputs("\r\033[K", stderr);
        }
    }

private:
    void loop()
    {
        const auto period = tty_ ? std::chrono::seconds(1) : std::chrono::seconds(10);
        std::unique_lock lock(mutex_);
        while (!wake_.wait_for(lock, period, [this] { return stopping_; })) {
            print();
        }
    }

    void print()
    {
        double done = 0.0;
        std::size_t finished = 0, running = 0, latest = configs_.size();
        int latest_epoch = 0;
        for (std::size_t i = 0; i < configs_.size(); ++i) {
            const int e = epoch_[i].load(std::memory_order_relaxed);
            done += cost_[i] * static_cast<double>(e) / epochs_;
            if (e >= epochs_) {
                ++finished;
            } else if (e > 0) {
                ++running;
                if (latest == configs_.size() || e > latest_epoch) {
                    latest = i;
                    latest_epoch = e;
                }
            }
        }
        const double elapsed
            = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        const double fraction = done / total_;
        const double left = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : NAN;
        char line[256];
        int n = 0;
        if (configs_.size() > 1) {
            n = std::snprintf(line, sizeof line, "train: %zu/%zu configurations done, %zu running",
                finished, configs_.size(), running);
        } else {
            n = std::snprintf(line, sizeof line, "train:");
        }
        if (latest < configs_.size() && n >= 0 && n < static_cast<int>(sizeof line)) {
            n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n),
                " | %s epoch %d/%d loss %.5f", ann::describe(configs_[latest]).c_str(),
                latest_epoch, epochs_, loss_[latest].load(std::memory_order_relaxed));
        }
        std::fprintf(stderr, "%s%s | %s elapsed, ~%s left%s", tty_ ? "\r\033[K" : "", line,
            format_duration(elapsed).c_str(), format_duration(left).c_str(), tty_ ? "" : "\n");
        std::fflush(stderr);
    }

    std::vector<ann::architecture> configs_;
    int epochs_;
    bool enabled_;
    bool tty_;
    std::vector<double> cost_;
    double total_ = 0.0;
    std::vector<std::atomic<int>> epoch_;
    std::vector<std::atomic<double>> loss_;
    std::chrono::steady_clock::time_point start_;
    std::mutex mutex_;
    std::condition_variable wake_;
    bool stopping_ = false;
    std::thread thread_;
};

struct file_closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

void write_text(const std::filesystem::path& path, const std::string& text)
{
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) {
        throw input_error("cannot write " + path.string());
    }
}

void write_loss_csv(const std::filesystem::path& path, const ann::train_result& r)
{
    std::unique_ptr<std::FILE, file_closer> f(std::fopen(path.c_str(), "w"));
    if (!f) {
        throw input_error("cannot write " + path.string());
    }
    std::fputs("epoch,train_loss,train_mse,validation_mse\n", f.get());
    for (const auto& h : r.history) {
        std::fprintf(f.get(), "%d,%.9g,%.9g,", h.epoch, h.train_loss, h.train_mse);
        if (std::isfinite(h.validation_mse)) {
            std::fprintf(f.get(), "%.9g", h.validation_mse);
        }
        std::fputc('\n', f.get());
    }
}

void write_grid_csv(const std::filesystem::path& path, const std::vector<ann::evaluation>& all,
    std::size_t chosen, std::size_t paper)
{
    std::unique_ptr<std::FILE, file_closer> f(std::fopen(path.c_str(), "w"));
    if (!f) {
        throw input_error("cannot write " + path.string());
    }
    std::fputs("index,activation,layers,width,train_mse,validation_mse,test_mse,final_train_loss,"
               "epochs_run,best_epoch,train_seconds,selected,paper_choice,error\n",
        f.get());
    for (std::size_t i = 0; i < all.size(); ++i) {
        const auto& e = all[i];
        const double loss = e.result.history.empty() ? NAN : e.result.history.back().train_loss;
        std::fprintf(f.get(), "%zu,%s,%d,%d,%.9g,%.9g,%.9g,%.9g,%d,%d,%.3f,%d,%d,%s\n", i,
            std::string(ann::to_string(e.arch.hidden)).c_str(), e.arch.layers, e.arch.width,
            e.train_mse, e.validation_mse, e.test_mse, loss, e.result.epochs_run,
            e.result.best_epoch, e.result.seconds, i == chosen ? 1 : 0, i == paper ? 1 : 0,
            e.error.c_str());
    }
}

// Whom a ModelUpdate for `vessel` is for, in messages ("" is the default model).
std::string update_scope(const std::string& vessel)
{
    return vessel.empty() ? std::string("every vessel") : vessel;
}

// "controller 'controller' (every vessel) has 'calm' v3", from its Presence.
std::string describe_controller(const harbour::protocol::presence& p)
{
    std::string s = "controller '" + p.name + "' ("
        + (p.vessel.empty() ? std::string("every vessel") : "vessel '" + p.vessel + "'") + ") has ";
    s += p.model_id.empty() ? std::string("no model")
                            : "'" + p.model_id + "' v" + std::to_string(p.model_version);
    return s;
}

// The trainer on the domain for --publish: a node whose loop waits, a latched ModelUpdate
// writer, and a Presence (role trainer) whose peer table shows every controller's model in force.
struct model_publisher {
    harbour::dds::node n;
    harbour::dds::topic<harbour_msg_ModelUpdate> topic;
    harbour::dds::writer<harbour_msg_ModelUpdate> writer;
    harbour::node::presence_link presence;

    // `config`: the Cyclone configuration ("file://…"; empty: CYCLONEDDS_URI's).
    model_publisher(dds_domainid_t domain, const std::string& config, const std::string& vessel)
        : n(domain, config)
        , topic(n.pp())
        , writer(n.pp(), topic, harbour::dds::qos::latched())
        , presence(
              n, "train", harbour::protocol::role_bit(harbour::protocol::role::trainer), vessel)
    {
        // A reader matching (or leaving) wakes the loop; reading the status resets it.
        n.on_status(
            writer, DDS_PUBLICATION_MATCHED_STATUS, [this] { (void)writer.publication_matched(); });
    }
    ~model_publisher() { n.close(); } // no handler runs while the members go
    model_publisher(const model_publisher&) = delete;
    model_publisher& operator=(const model_publisher&) = delete;

    // The controllers (announced commanders) among the participants of the matched readers.
    std::vector<const harbour::protocol::presence*> matched_controllers() const
    {
        std::vector<const harbour::protocol::presence*> out;
        for (const auto& id : harbour::node::to_peers(writer.matched_reader_participants())) {
            const auto* p = presence.peers().find(id);
            if (p != nullptr && p->has(harbour::protocol::role::commander)
                && std::find(out.begin(), out.end(), p) == out.end()) {
                out.push_back(p);
            }
        }
        return out;
    }
};

// Sends the model file's text as a ModelUpdate (latched: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1)
// and stays until a controller's Presence names it as its model in force, or the wait ran out:
// the writer's durability lasts only as long as this process, so leaving before a controller has
// it could lose the update. Returns the number of readers that had matched.
std::size_t publish_model(const train_config& c, const ann::model& m)
{
    namespace hd = harbour::dds;
    // Loopback only (docs/dds.md, "Network"): our own config unless the caller chose one;
    // pinned on our participant, not through the environment.
    std::string config;
    if (std::getenv("CYCLONEDDS_URI") == nullptr) {
        config = "file://"
            + harbour::config::find_share_file(
                "dds/cyclonedds-loopback.xml", harbour::cli::executable_dir());
    }
    if (!c.security_dir.empty()) {
        const char* env = std::getenv("CYCLONEDDS_URI");
        config = harbour::security::participant_config(
            config.empty() && env != nullptr ? std::string(env) : config, c.security_dir,
            "trainer");
    }
    const std::string text = ann::to_text(m);
    model_publisher pub(static_cast<dds_domainid_t>(c.domain), config, c.vessel);
    pub.presence.start();
    harbour_msg_ModelUpdate msg{};
    hd::set_string(msg.vessel_id, c.vessel);
    hd::set_string(msg.model_id, c.model_id);
    msg.version = c.model_version;
    msg.train_mse = m.metrics.value("train_mse", std::numeric_limits<double>::quiet_NaN());
    msg.test_mse = m.metrics.value("test_mse", std::numeric_limits<double>::quiet_NaN());
    msg.model_json = const_cast<char*>(text.c_str());
    pub.writer.write(msg);
    // A controller announces the model that answers its next step once the update passed its
    // checks (docs/controller.md): a matched controller whose Presence names this model_id and
    // version is the receipt. The loop wakes on every Presence and every match change: no sleep.
    const auto taken = [&] {
        for (const auto* p : pub.matched_controllers()) {
            if (p->model_id == c.model_id && p->model_version == c.model_version) {
                return true;
            }
        }
        return false;
    };
    const auto deadline = hd::node::clock::now()
        + std::chrono::duration_cast<hd::node::clock::duration>(
            std::chrono::duration<double>(c.publish_wait_s));
    if (pub.n.run_until(taken, deadline)) {
        return pub.writer.publication_matched().current_count;
    }
    const std::string within = " within " + format_duration(c.publish_wait_s);
    const std::string written = "; the model file " + c.out + " is written";
    const std::string update = "ModelUpdate '" + c.model_id + "' v"
        + std::to_string(c.model_version) + " for " + update_scope(c.vessel);
    auto lock = pub.n.lock();
    if (pub.writer.publication_matched().current_count == 0) {
        throw std::runtime_error("--publish: no ModelUpdate reader matched on domain "
            + std::to_string(c.domain) + within + " (is harbour-controller running there?)"
            + written);
    }
    const auto controllers = pub.matched_controllers();
    if (controllers.empty()) {
        throw std::runtime_error("--publish: a ModelUpdate reader matched on domain "
            + std::to_string(c.domain) + ", but no controller announced taking " + update + within
            + written);
    }
    std::string which;
    for (const auto* p : controllers) {
        which += (which.empty() ? "" : "; ") + describe_controller(*p);
    }
    throw std::runtime_error("--publish: " + update + " matched on domain "
        + std::to_string(c.domain) + " but was not taken" + within + ": " + which + written);
}

int run_train(int argc, char** argv)
{
    const train_config c = parse_options(argc, argv);
    const auto t0 = std::chrono::steady_clock::now();

    const ds::samples s = ds::load(c.db, c.selection, c.features);
    if (!s.left_out_incomplete.empty()) {
        // A run with a missing sample would teach the network from a hole; say which were
        // skipped so that nobody wonders why the run count is short.
        std::fprintf(stderr, "harbour train: leaving out %s; --allow-incomplete takes them\n",
            ds::describe_left_out(s).c_str());
    }
    const ds::split sp = ds::make_split(s, c.split);
    if (!c.export_csv.empty()) {
        ds::write_csv(c.export_csv, s, sp);
    }
    const ann::split_data raw = ds::gather(s, sp);
    const ann::prepared_data p = ann::prepare(raw);
    std::printf("data: %s, %zu runs, %lld samples (%s features) → train %zu, validation %zu, test "
                "%zu (%s split, seed %llu)%s\n",
        c.db.c_str(), s.runs.size(), static_cast<long long>(s.x.cols()),
        std::string(ann::to_string(c.features)).c_str(), sp.train.size(), sp.validation.size(),
        sp.test.size(), std::string(ds::to_string(sp.options.kind)).c_str(),
        static_cast<unsigned long long>(c.split.seed),
        s.dropped_non_finite
            ? (" — " + std::to_string(s.dropped_non_finite) + " non-finite rows skipped").c_str()
            : "");
    if (sp.options.kind == ds::split_kind::by_run) {
        auto list = [](const std::vector<std::int64_t>& ids) {
            std::string out;
            for (auto id : ids) {
                // Two appends, not "," + to_string(): GCC 12 warns falsely (-Wrestrict).
                if (!out.empty()) {
                    out += ',';
                }
                out += std::to_string(id);
            }
            return out;
        };
        std::printf("runs: train %s | validation %s | test %s\n", list(sp.train_runs).c_str(),
            list(sp.validation_runs).c_str(), list(sp.test_runs).c_str());
    }
    std::fflush(stdout);

    const std::vector<ann::architecture> configs
        = c.grid ? ann::paper_grid() : std::vector<ann::architecture>{c.arch};
    progress_meter meter(configs, static_cast<int>(p.x_train.rows()),
        static_cast<int>(p.y_train.rows()), c.train.epochs, !c.quiet);
    std::vector<ann::evaluation> results;
    if (c.grid) {
        results = ann::run_grid(
            p, configs, c.train, c.jobs, [&](std::size_t i, int epoch, double loss) {
                if (epoch == 0) {
                    meter.finished(i);
                } else {
                    meter.update(i, epoch, loss);
                }
            });
    } else {
        ann::train_options o = c.train;
        o.on_epoch = [&](int epoch, double loss, double) { meter.update(0, epoch, loss); };
        results.push_back(ann::train_and_evaluate(p, c.arch, o));
        if (!results.back().error.empty()) {
            throw harbour::common::domain_error(results.back().error);
        }
    }
    meter.stop();
    const double wall
        = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const std::size_t chosen = c.grid ? ann::best_by_validation(results) : 0;
    const std::size_t paper = c.grid ? ann::best_by_training(results) : 0;
    const ann::evaluation& best = results[chosen];

    json provenance{{"data", ds::data_json(s, c.selection)}, {"split", ds::split_json(s, sp)},
        {"seed", c.train.seed}, {"epochs", c.train.epochs},
        {"grid", c.grid ? json("paper") : json(nullptr)}, {"created_utc", utc_now()},
        {"harbour_version", "0.1.0"}, {"kernel_isa", std::string(ann::kernel_isa())},
        {"command", c.command_line}};
    auto metrics_for = [&](const ann::evaluation& e, const char* selected_by) {
        json m = metrics_json(e);
        if (c.grid) {
            m["selected_by"] = selected_by;
            m["grid"]
                = json{{"configurations", results.size()}, {"jobs", c.jobs}, {"wall_seconds", wall},
                    {"selected_by_validation", evaluation_json(results[chosen])},
                    {"paper_choice_by_training", evaluation_json(results[paper])}};
        }
        return m;
    };
    json metrics = metrics_for(best, "validation_mse");
    ann::model model = make_model(c.train, s, p, best, metrics, provenance);
    model.metrics["test_mse_physical"] = physical_test_mse(model, raw);
    ann::save_model(model, c.out);

    if (!c.report_dir.empty()) {
        std::filesystem::path dir(c.report_dir);
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec) {
            throw input_error("--report: cannot create " + dir.string() + ": " + ec.message());
        }
        write_text(dir / "metrics.json",
            json{{"metrics", model.metrics}, {"training", model.training},
                {"provenance", provenance}}
                    .dump(1)
                + "\n");
        write_loss_csv(dir / "loss.csv", best.result);
        if (c.grid) {
            write_grid_csv(dir / "grid.csv", results, chosen, paper);
            ann::model pm = make_model(c.train, s, p, results[paper],
                metrics_for(results[paper], "train_mse"), provenance);
            pm.metrics["test_mse_physical"] = physical_test_mse(pm, raw);
            ann::save_model(pm, (dir / "paper_choice_model.json").string());
            write_loss_csv(dir / "paper_choice_loss.csv", results[paper].result);
        }
    }

    auto line = [](const char* label, const ann::evaluation& e) {
        std::printf(
            "%s%s: train_mse %.6f  validation_mse %.6f  test_mse %.6f  (%d epochs, %.1f s)\n",
            label, ann::describe(e.arch).c_str(), e.train_mse, e.validation_mse, e.test_mse,
            e.result.epochs_run, e.result.seconds);
    };
    if (c.grid) {
        std::size_t failed = 0;
        for (const auto& e : results) {
            failed += e.error.empty() ? 0 : 1;
        }
        std::printf("grid: %zu configurations × %d epochs on %d threads in %s%s\n", results.size(),
            c.train.epochs, c.jobs, format_duration(wall).c_str(),
            failed ? (" (" + std::to_string(failed) + " diverged)").c_str() : "");
        line("selected (lowest validation error): ", best);
        line("paper's choice (lowest training error): ", results[paper]);
    } else {
        line("", best);
    }
    std::printf("model: %s\n", c.out.c_str());
    if (c.publish) {
        std::fflush(stdout);
        const std::size_t readers = publish_model(c, model);
        std::printf("published: ModelUpdate '%s' v%u for %s (%zu bytes) on domain %d, %zu "
                    "reader(s)\n",
            c.model_id.c_str(), c.model_version, update_scope(c.vessel).c_str(),
            ann::to_text(model).size(), c.domain, readers);
    }
    return harbour::common::exit_ok;
}

const harbour::cli::registrar reg(
    "train", "train the ANN (one network or the paper's grid) on a log", run_train);

} // namespace
