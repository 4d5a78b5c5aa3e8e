// harbour-trainer's pieces without DDS: the models table of a log, the "better" score, one
// retraining on a log written by the real logstore writer, and the training record a model
// passes on to its successors.

#include "harbour/ann/model.hpp"
#include "harbour/common/error.hpp"
#include "harbour/logstore/models.hpp"
#include "harbour/logstore/reader.hpp"
#include "harbour/logstore/sqlite.hpp"
#include "harbour/logstore/writer.hpp"
#include "harbour/trainer/retrain.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

namespace ls = harbour::logstore;
namespace tr = harbour::trainer;
namespace fs = std::filesystem;

namespace {

struct temp_log {
    fs::path path;
    explicit temp_log(const std::string& tag)
        : path(fs::temp_directory_path()
            / ("harbour_trainer_" + tag + "_" + std::to_string(::getpid()) + ".db"))
    {
        remove();
    }
    ~temp_log() { remove(); }
    void remove() const
    {
        for (const char* suffix : {"", "-wal", "-shm"}) {
            fs::remove(path.string() + suffix);
        }
    }
};

// A calm run whose commands are a smooth function of the state, so a network can learn them:
// rudder = 0.02·y − 0.1·ψ, rpm = 600 − 4·x.
void write_run(ls::writer& w, std::int64_t id, double psi0, int steps)
{
    const std::string vessel = "boat1";
    ls::run_info r;
    r.run_id = id;
    r.vessel_id = vessel;
    r.condition = "calm";
    r.psi0 = psi0;
    r.commander = "pilot";
    r.mode = "lockstep";
    w.begin_run(r);
    w.set_goal(id, vessel, 75.0, 35.0, 0.2617993877991494, 0.05);
    for (int k = 0; k <= steps; ++k) {
        ls::state_row s;
        s.run_id = id;
        s.step = k;
        s.t = 0.1 * k;
        s.x = 0.5 * k * std::cos(psi0);
        s.y = 0.5 * k * std::sin(psi0);
        s.psi = psi0 + 0.002 * k;
        s.u = 2.0;
        w.add_state(s, vessel);
        if (k < steps) {
            ls::command_row c;
            c.run_id = id;
            c.step = k;
            c.t = s.t;
            c.rudder = 0.02 * s.y - 0.1 * s.psi;
            c.rpm = 600.0 - 4.0 * s.x;
            c.source = "PILOT";
            w.add_command(c, vessel);
        }
    }
    ls::event_row e;
    e.run_id = id;
    e.kind = "DOCKED";
    e.step = steps;
    e.t = 0.1 * steps;
    e.origin = "pilot";
    w.add_event(e, vessel);
    w.flush();
}

void write_log(const fs::path& p, int runs)
{
    ls::writer w(p.string());
    for (int i = 1; i <= runs; ++i) {
        write_run(w, i, -1.0 + 2.0 * i / (runs + 1), 80);
    }
}

tr::retrain_request request_for(const fs::path& db, int epochs)
{
    tr::retrain_request q;
    q.db = db.string();
    q.features = harbour::ann::feature_set::paper;
    q.selection.condition = harbour::dataset::condition_filter::calm;
    q.fit.arch.layers = 2;
    q.fit.arch.width = 8;
    q.fit.train.epochs = epochs;
    q.fit.train.batch_size = 64;
    q.fit.train.seed = 3;
    q.fit.split.seed = 3;
    q.command_line = "trainer_test";
    return q;
}

} // namespace

TEST(model_registry, numbers_records_and_scores_models_beside_the_runs)
{
    temp_log log("registry");
    write_log(log.path, 2);
    ls::model_registry reg(log.path.string());
    EXPECT_EQ(reg.next_version("m"), 1);
    EXPECT_FALSE(reg.last_published("m").has_value());
    ls::model_record r;
    r.model_id = "m";
    r.version = 1;
    r.created_utc = "2026-12-16T20:00:00Z";
    r.file = "/tmp/m.v1.json";
    r.runs = 2;
    r.samples = 160;
    r.score = 0.2;
    r.published = true;
    reg.add(r);
    r.version = 2;
    r.score = 0.3;
    r.previous_score = 0.25;
    r.published = false;
    reg.add(r);
    EXPECT_THROW(reg.add(r), ls::sqlite_error); // (model_id, version) once
    EXPECT_EQ(reg.next_version("m"), 3);
    EXPECT_EQ(reg.next_version("other"), 1);
    reg.count_flight("m", 1, true);
    reg.count_flight("m", 1, false);
    reg.count_flight("m", 1, true);
    const auto last = reg.last_published("m");
    ASSERT_TRUE(last.has_value());
    EXPECT_EQ(last->version, 1); // v2 was not better
    EXPECT_EQ(last->flown, 3);
    EXPECT_EQ(last->docked, 2);
    const auto all = reg.all();
    ASSERT_EQ(all.size(), 2u);
    EXPECT_FALSE(all[0].previous_score.has_value());
    ASSERT_TRUE(all[1].previous_score.has_value());
    EXPECT_DOUBLE_EQ(*all[1].previous_score, 0.25);
    EXPECT_FALSE(all[1].published);
    // The log is still a log: the runs are untouched, a reader opens it.
    EXPECT_EQ(ls::reader(log.path.string()).runs().size(), 2u);
}

TEST(model_registry, a_missing_log_is_refused_not_created)
{
    const fs::path missing = fs::temp_directory_path() / "harbour_trainer_no_such.db";
    fs::remove(missing);
    EXPECT_THROW(ls::model_registry{missing.string()}, ls::bad_database);
    EXPECT_FALSE(fs::exists(missing));
}

TEST(retrain, a_trained_model_beats_a_barely_trained_one_on_the_same_held_out_states)
{
    temp_log log("retrain");
    write_log(log.path, 6);
    const auto weak = tr::retrain(request_for(log.path, 1), nullptr);
    EXPECT_TRUE(weak.better); // nothing to beat
    EXPECT_FALSE(weak.previous_score.has_value());
    EXPECT_EQ(weak.runs, 6u);
    EXPECT_EQ(weak.samples, 6 * 80);
    const auto good = tr::retrain(request_for(log.path, 300), &weak.model);
    ASSERT_TRUE(good.previous_score.has_value());
    EXPECT_LT(good.score, *good.previous_score);
    EXPECT_TRUE(good.better);
    EXPECT_LT(good.score, 0.2); // a smooth function of the inputs: well below the mean's 1.0
    // The other way round: the barely trained one does not replace the good one.
    const auto again = tr::retrain(request_for(log.path, 1), &good.model);
    ASSERT_TRUE(again.previous_score.has_value());
    EXPECT_FALSE(again.better);
    EXPECT_GT(again.score, *again.previous_score);
    EXPECT_DOUBLE_EQ(good.model.metrics.at("relative_test_error").get<double>(), good.score);
}

TEST(retrain, a_model_of_other_features_is_replaced_and_an_empty_log_is_an_input_error)
{
    temp_log log("features");
    write_log(log.path, 4);
    const auto paper = tr::retrain(request_for(log.path, 5), nullptr);
    auto q = request_for(log.path, 5);
    q.features = harbour::ann::feature_set::kinematic;
    const auto kin = tr::retrain(q, &paper.model);
    EXPECT_TRUE(kin.better);
    EXPECT_FALSE(kin.previous_score.has_value());
    EXPECT_THROW(tr::relative_test_error(paper.model,
                     [&] {
                         harbour::ann::split_data raw;
                         raw.x_test = Eigen::MatrixXd::Zero(6, 3);
                         raw.y_test = Eigen::MatrixXd::Zero(2, 3);
                         return raw;
                     }()),
        harbour::common::input_error);

    temp_log empty("empty");
    {
        ls::writer w(empty.path.string());
    }
    EXPECT_THROW(tr::retrain(request_for(empty.path, 5), nullptr), harbour::common::input_error);
}

TEST(recorded_request, a_successor_is_trained_the_way_its_model_was)
{
    temp_log log("record");
    write_log(log.path, 3);
    auto q = request_for(log.path, 7);
    q.fit.arch.layers = 3;
    q.fit.arch.width = 5;
    q.fit.train.alpha = 2e-4;
    q.fit.train.adam.learning_rate = 5e-3;
    q.fit.train.seed = 42;
    q.fit.split.seed = 42;
    q.fit.split.test_fraction = 0.3;
    const auto m = tr::retrain(q, nullptr).model;
    const auto f = tr::recorded_request(m);
    EXPECT_EQ(f.arch.layers, 3);
    EXPECT_EQ(f.arch.width, 5);
    EXPECT_EQ(f.train.epochs, 7);
    EXPECT_EQ(f.train.batch_size, 64);
    EXPECT_DOUBLE_EQ(f.train.alpha, 2e-4);
    EXPECT_DOUBLE_EQ(f.train.adam.learning_rate, 5e-3);
    EXPECT_EQ(f.train.seed, 42u);
    EXPECT_DOUBLE_EQ(f.split.test_fraction, 0.3);
}

TEST(recorded_request, an_empty_record_takes_the_defaults_and_a_bad_activation_is_named)
{
    const auto f = tr::recorded_request(nlohmann::json(), nlohmann::json());
    EXPECT_EQ(f.arch.layers, 5);
    EXPECT_EQ(f.arch.width, 15);
    EXPECT_EQ(f.train.epochs, 5000);
    EXPECT_DOUBLE_EQ(f.split.test_fraction, 0.25);
    const nlohmann::json tanh_record{{"activation", "tanh"}, {"epochs", 12}};
    EXPECT_EQ(tr::recorded_request(tanh_record, nlohmann::json()).arch.hidden,
        harbour::ann::activation::tanh);
    try {
        (void)tr::recorded_request(nlohmann::json{{"activation", "swish"}}, nlohmann::json());
        ADD_FAILURE() << "an unknown recorded activation was taken";
    } catch (const harbour::common::input_error& e) {
        EXPECT_NE(std::string(e.what()).find("swish"), std::string::npos) << e.what();
    }
}
