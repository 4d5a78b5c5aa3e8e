// harbour-trainer: retrains the controller's network from the log as runs come in and publishes
// each better model as a ModelUpdate (trainer_node.hpp, docs/training.md "harbour-trainer").

#include "harbour/ann/features.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/node/serve.hpp"
#include "harbour/node/service_main.hpp"
#include "harbour/trainer/trainer_node.hpp"

#include <filesystem>

namespace {

using harbour::common::input_error;

std::string value_of(const cxxopts::ParseResult& r, const char* flag)
{
    return r[flag].as<std::string>();
}

} // namespace

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-trainer", [&] {
        cxxopts::Options options("harbour-trainer",
            "Retrains the network on every labelled sample of the log after every N runs the "
            "logger confirmed complete, records each model in the log's models table and "
            "publishes each better one as a ModelUpdate (docs/training.md).");
        harbour::node::add_common_flags(options);
        harbour::node::add_name_flag(options, "trainer name (its Presence)", "trainer");
        // clang-format off
        options.add_options()
            ("db", "the log (SQLite, written by harbour-logger) to train from and record in",
             cxxopts::value<std::string>())
            ("out", "directory for the model files MODEL_ID.vN.json", cxxopts::value<std::string>())
            ("like", "model file whose recorded training (architecture, epochs, seed, split, "
             "recipe) the new ones repeat; default harbour train's", cxxopts::value<std::string>())
            ("condition", "runs to learn from: calm, waves or all",
             cxxopts::value<std::string>()->default_value("calm"))
            ("features", "input recipe: paper, kinematic or berth (default --like's, else kinematic)",
             cxxopts::value<std::string>())
            ("labels", "label source: the commands (and shadow labels) of this source",
             cxxopts::value<std::string>()->default_value("PILOT"))
            ("epochs", "passes over the data per training (default --like's)",
             cxxopts::value<std::string>())
            ("every", "retrain after this many runs logged complete (0: only --train-now)",
             cxxopts::value<std::string>()->default_value("0"))
            ("train-now", "train once at start on what the log holds")
            ("model-id", "id of its models (ModelUpdate.model_id)",
             cxxopts::value<std::string>()->default_value("trainer"))
            ("controller", "name of the controller whose runs score the models",
             cxxopts::value<std::string>()->default_value("controller"));
        // clang-format on
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& r = *parsed;
        const auto flags = harbour::node::read_common_flags(r);
        for (const char* required : {"db", "out"}) {
            if (r.count(required) == 0) {
                throw input_error(std::string("--") + required + " is required");
            }
        }
        harbour::trainer::trainer_options opt;
        opt.domain = flags.domain;
        opt.dds_config = harbour::node::dds_config(flags, "trainer");
        opt.name = harbour::node::read_name_flag(r);
        opt.vessel = flags.vessel;
        opt.model_id = value_of(r, "model-id");
        opt.controller = value_of(r, "controller");
        opt.out_dir = value_of(r, "out");
        auto& q = opt.request;
        q.db = std::filesystem::absolute(value_of(r, "db")).string();
        if (!std::filesystem::exists(q.db)) {
            throw input_error("--db: " + q.db + ": no such file");
        }
        std::string recipe = "kinematic";
        if (r.count("like")) {
            const auto like = harbour::ann::load_model(value_of(r, "like"));
            q.fit = harbour::trainer::recorded_request(like);
            recipe = like.feature_set;
        }
        if (r.count("features")) {
            recipe = value_of(r, "features");
        }
        try {
            q.features = harbour::ann::feature_set_from_string(recipe);
        } catch (const input_error& e) {
            throw input_error(std::string("--features: ") + e.what());
        }
        if (r.count("epochs")) {
            q.fit.train.epochs = static_cast<int>(
                harbour::common::parse_integer(value_of(r, "epochs"), "--epochs", 1, 10000000));
        }
        q.selection.condition = harbour::dataset::condition_from_string(value_of(r, "condition"));
        q.selection.label_source = value_of(r, "labels");
        q.command_line = "harbour-trainer";
        for (int i = 1; i < argc; ++i) {
            q.command_line += std::string(" ") + argv[i];
        }
        opt.every_runs = static_cast<int>(
            harbour::common::parse_integer(value_of(r, "every"), "--every", 0, 1000000));
        opt.train_at_start = r.count("train-now") > 0;
        if (opt.every_runs == 0 && !opt.train_at_start) {
            throw input_error("nothing to do: give --every N (runs) or --train-now");
        }
        harbour::node::setup_logging(opt.name, flags.log_level);
        return harbour::node::serve([&] { return harbour::trainer::trainer_node(opt); });
    });
}
