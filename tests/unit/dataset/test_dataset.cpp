// Datasets from a log written by the real logstore writer: selection, feature recipes, and the
// two splits, including the refusals a user meets first.

#include "harbour/common/error.hpp"
#include "harbour/dataset/dataset.hpp"
#include "harbour/logstore/writer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <unistd.h>

namespace ds = harbour::dataset;
namespace ls = harbour::logstore;
using harbour::common::input_error;
using ::testing::HasSubstr;

namespace {

struct temp_log {
    std::filesystem::path path;
    explicit temp_log(const std::string& tag)
        : path(std::filesystem::temp_directory_path()
            / ("harbour_dataset_" + tag + "_" + std::to_string(::getpid()) + ".db"))
    {
        std::filesystem::remove(path);
    }
    ~temp_log()
    {
        for (const char* suffix : {"", "-wal", "-shm"}) {
            std::filesystem::remove(path.string() + suffix);
        }
    }
};

// A run of `steps` states (0..steps) and commands (0..steps−1), straight line from the origin at
// heading psi0, rudder/rpm a known function of the step so that joins can be checked.
void write_run(ls::writer& w, std::int64_t id, const std::string& condition,
    const std::string& commander, double psi0, int steps, const char* outcome,
    const std::string& vessel = "boat1")
{
    ls::run_info r;
    r.run_id = id;
    r.vessel_id = vessel;
    r.condition = condition;
    r.psi0 = psi0;
    r.commander = commander;
    r.mode = "lockstep";
    w.begin_run(r);
    w.set_goal(id, vessel, 75.0, 35.0, 0.2617993877991494, 0.05);
    for (int k = 0; k <= steps; ++k) {
        ls::state_row s;
        s.run_id = id;
        s.step = k;
        s.t = 0.1 * k;
        s.x = 0.5 * k;
        s.y = 0.2 * k;
        s.psi = psi0;
        s.u = 2.0;
        w.add_state(s, vessel);
        if (k < steps) {
            ls::command_row c;
            c.run_id = id;
            c.step = k;
            c.t = s.t;
            c.rudder = 0.001 * k + 0.1 * static_cast<double>(id);
            c.rpm = 600.0 - k;
            c.source = "PILOT";
            w.add_command(c, vessel);
        }
    }
    ls::event_row e;
    e.run_id = id;
    e.kind = outcome;
    e.step = steps;
    e.t = 0.1 * steps;
    e.origin = commander;
    w.add_event(e, vessel);
    w.flush();
}

} // namespace

TEST(dataset_load, selects_by_condition_and_commander_and_joins_by_step)
{
    temp_log log("select");
    {
        ls::writer w(log.path.string());
        write_run(w, 1, "calm", "pilot", 0.1, 40, "DOCKED");
        write_run(w, 2, "calm", "pilot", -0.3, 30, "DOCKED");
        write_run(w, 3, "waves", "pilot", 0.2, 25, "TIMEOUT");
        write_run(w, 4, "calm", "ann", 0.4, 10, "DOCKED");
    }
    ds::selection sel;
    sel.condition = ds::condition_filter::calm;
    sel.commander = "pilot";
    const auto s = ds::load(log.path.string(), sel, harbour::ann::feature_set::paper);
    ASSERT_EQ(s.runs.size(), 2u);
    EXPECT_EQ(s.x.cols(), 40 + 30); // commands 0..steps−1 answer states 0..steps−1
    EXPECT_EQ(s.x.rows(), 3);
    // Sample j is state k ⋈ command k: rudder = 0.001·k + 0.1·run, x = 0.5·k.
    for (Eigen::Index j = 0; j < s.x.cols(); ++j) {
        const auto k = static_cast<double>(s.step[static_cast<std::size_t>(j)]);
        const auto run = s.runs[s.run_index[static_cast<std::size_t>(j)]].run_id;
        EXPECT_DOUBLE_EQ(s.x(0, j), 0.5 * k);
        EXPECT_DOUBLE_EQ(s.y(0, j), 0.001 * k + 0.1 * static_cast<double>(run));
        EXPECT_DOUBLE_EQ(s.y(1, j), 600.0 - k);
    }
    sel.condition = ds::condition_filter::all;
    sel.commander.clear();
    EXPECT_EQ(ds::load(log.path.string(), sel, harbour::ann::feature_set::paper).runs.size(), 4u);
    sel.only_docked = true;
    EXPECT_EQ(ds::load(log.path.string(), sel, harbour::ann::feature_set::paper).runs.size(), 3u);
    sel = {};
    sel.condition = ds::condition_filter::waves;
    sel.commander = "ann";
    try {
        ds::load(log.path.string(), sel, harbour::ann::feature_set::paper);
        FAIL() << "empty selection accepted";
    } catch (const input_error& e) {
        EXPECT_THAT(e.what(), HasSubstr("no runs match condition waves, commander 'ann'"));
        EXPECT_THAT(e.what(), HasSubstr("commanders: ann, pilot"));
    }
}

TEST(dataset_load, berth_features_are_the_pose_in_the_berth_frame)
{
    temp_log log("berth");
    {
        ls::writer w(log.path.string());
        write_run(w, 1, "calm", "pilot", 0.0, 5, "DOCKED");
    }
    const auto s = ds::load(log.path.string(), {}, harbour::ann::feature_set::berth);
    ASSERT_EQ(s.x.rows(), 6);
    // Step 0 is at the origin, the berth at (75, 35) heading 15°.
    const double c = std::cos(0.2617993877991494), sn = std::sin(0.2617993877991494);
    EXPECT_NEAR(s.x(0, 0), -75.0 * c - 35.0 * sn, 1e-12); // along: short of the berth
    EXPECT_NEAR(s.x(1, 0), 75.0 * sn - 35.0 * c, 1e-12); // cross
    EXPECT_NEAR(s.x(2, 0), -0.2617993877991494, 1e-15); // Δψ
    EXPECT_DOUBLE_EQ(s.x(3, 0), 2.0); // u
}

TEST(dataset_load, a_file_that_is_not_a_log_is_refused)
{
    const auto p = std::filesystem::temp_directory_path()
        / ("harbour_dataset_junk_" + std::to_string(::getpid()) + ".db");
    {
        std::ofstream(p) << "this is not sqlite";
    }
    EXPECT_THROW(ds::load(p.string(), {}, harbour::ann::feature_set::paper), input_error);
    std::filesystem::remove(p);
    EXPECT_THROW(
        ds::load("/nonexistent/harbour.db", {}, harbour::ann::feature_set::paper), input_error);
}

TEST(dataset_split, random_is_75_25_over_samples_and_seeded)
{
    temp_log log("random");
    {
        ls::writer w(log.path.string());
        for (int id = 1; id <= 4; ++id) {
            write_run(w, id, "calm", "pilot", 0.1 * id, 100, "DOCKED");
        }
    }
    const auto s = ds::load(log.path.string(), {}, harbour::ann::feature_set::paper);
    ds::split_options o;
    o.validation_fraction = 0.0;
    o.seed = 5;
    const auto a = ds::make_split(s, o);
    EXPECT_EQ(a.test.size(), 100u); // ⌈0.25·400⌉
    EXPECT_EQ(a.train.size(), 300u);
    std::set<std::size_t> all(a.train.begin(), a.train.end());
    all.insert(a.test.begin(), a.test.end());
    EXPECT_EQ(all.size(), 400u); // a partition
    EXPECT_EQ(ds::make_split(s, o).test, a.test);
    o.seed = 6;
    EXPECT_NE(ds::make_split(s, o).test, a.test);
    o.validation_fraction = 0.1;
    const auto b = ds::make_split(s, o);
    EXPECT_EQ(b.validation.size(), 30u); // ⌈0.1·300⌉
    EXPECT_EQ(b.train.size(), 270u);
    const auto d = ds::gather(s, b);
    EXPECT_EQ(d.x_test.cols(), 100);
    EXPECT_EQ(d.y_validation.cols(), 30);
}

TEST(dataset_split, by_run_holds_out_whole_runs)
{
    temp_log log("byrun");
    {
        ls::writer w(log.path.string());
        for (int id = 1; id <= 13; ++id) {
            write_run(w, id, "calm", "pilot", 0.1 * id, 20 + id, "DOCKED");
        }
    }
    const auto s = ds::load(log.path.string(), {}, harbour::ann::feature_set::paper);
    ds::split_options o;
    o.kind = ds::split_kind::by_run;
    o.seed = 1;
    const auto sp = ds::make_split(s, o);
    EXPECT_EQ(sp.test_runs.size(), 4u); // ⌈0.25·13⌉
    EXPECT_EQ(sp.validation_runs.size(), 1u); // ⌈0.1·9⌉
    EXPECT_EQ(sp.train_runs.size(), 8u);
    auto runs_of = [&](const std::vector<std::size_t>& idx) {
        std::set<std::int64_t> r;
        for (auto i : idx) {
            r.insert(s.runs[s.run_index[i]].run_id);
        }
        return r;
    };
    const auto tr = runs_of(sp.train), va = runs_of(sp.validation), te = runs_of(sp.test);
    EXPECT_EQ(te, std::set<std::int64_t>(sp.test_runs.begin(), sp.test_runs.end()));
    for (auto r : te) {
        EXPECT_FALSE(tr.count(r) || va.count(r)) << "run " << r << " is in two parts";
    }
    EXPECT_EQ(sp.train.size() + sp.validation.size() + sp.test.size(),
        static_cast<std::size_t>(s.x.cols()));
}

TEST(dataset_split, by_run_with_one_run_or_no_sample_is_refused)
{
    temp_log log("onerun");
    {
        ls::writer w(log.path.string());
        write_run(w, 1, "calm", "pilot", 0.1, 50, "DOCKED");
        write_run(w, 2, "waves", "pilot", 0.1, 0, "ABORTED"); // a state, no command
    }
    ds::selection sel;
    sel.condition = ds::condition_filter::calm;
    const auto s = ds::load(log.path.string(), sel, harbour::ann::feature_set::paper);
    ds::split_options o;
    o.kind = ds::split_kind::by_run;
    o.validation_fraction = 0.0;
    try {
        ds::make_split(s, o);
        FAIL() << "one-run by-run split accepted";
    } catch (const input_error& e) {
        EXPECT_THAT(e.what(), HasSubstr("needs at least 2 runs"));
        EXPECT_THAT(e.what(), HasSubstr("has 1 run"));
    }
    sel.condition = ds::condition_filter::waves;
    try {
        ds::load(log.path.string(), sel, harbour::ann::feature_set::paper);
        FAIL() << "sample-less selection accepted";
    } catch (const input_error& e) {
        EXPECT_THAT(e.what(), HasSubstr("hold no samples"));
    }
    o.test_fraction = 1.5;
    EXPECT_THROW(ds::make_split(s, o), input_error);
}

TEST(dataset_load, runs_of_two_vessels_with_the_same_ids_stay_apart)
{
    temp_log log("vessels");
    {
        ls::writer w(log.path.string());
        write_run(w, 1, "calm", "pilot", 0.1, 40, "DOCKED", "boat1");
        write_run(w, 1, "calm", "pilot", 0.2, 25, "DOCKED", "boat2");
        write_run(w, 2, "waves", "pilot", 0.3, 10, "DOCKED", "boat2");
    }
    ds::selection sel;
    sel.condition = ds::condition_filter::calm;
    const auto s = ds::load(log.path.string(), sel, harbour::ann::feature_set::paper);
    ASSERT_EQ(s.runs.size(), 2u);
    EXPECT_EQ(s.runs[0].vessel_id, "boat1");
    EXPECT_EQ(s.runs[0].samples, 40u);
    EXPECT_EQ(s.runs[1].vessel_id, "boat2");
    EXPECT_EQ(s.runs[1].run_id, 1);
    EXPECT_EQ(s.runs[1].samples, 25u);
    EXPECT_EQ(s.x.cols(), 40 + 25);
    const auto j = ds::data_json(s, sel);
    EXPECT_EQ(j["runs"][1]["vessel_id"], "boat2");
}

TEST(dataset_load, incomplete_runs_are_left_out_unless_allowed)
{
    temp_log log("complete");
    {
        ls::writer w(log.path.string());
        // The pilot ends each run at its last state k: its answer to k and the plant's state
        // k + 1 complete the run.
        write_run(w, 1, "calm", "pilot", 0.1, 20, "DOCKED");
        ls::command_row answer;
        answer.run_id = 1;
        answer.step = 20;
        w.add_command(answer, "boat1");
        ls::state_row last;
        last.run_id = 1;
        last.step = 21;
        w.add_state(last, "boat1");
        ASSERT_TRUE(w.finish_run("boat1", 1, false).value_or(ls::run_verdict{}).complete);
        write_run(w, 2, "calm", "pilot", 0.2, 30, "DOCKED"); // decided incomplete
        ASSERT_FALSE(
            w.finish_run("boat1", 2, true).value_or(ls::run_verdict{true, "", 0}).complete);
        write_run(w, 3, "calm", "pilot", 0.3, 10, "DOCKED"); // never decided: taken
        write_run(w, 4, "waves", "pilot", 0.4, 10, "DOCKED"); // incomplete, not selected
        ASSERT_TRUE(w.finish_run("boat1", 4, true));
    }
    ds::selection sel;
    sel.condition = ds::condition_filter::calm;
    const auto s = ds::load(log.path.string(), sel, harbour::ann::feature_set::paper);
    ASSERT_EQ(s.runs.size(), 2u);
    EXPECT_EQ(s.runs[0].run_id, 1);
    EXPECT_EQ(s.runs[0].complete, std::optional<bool>(true));
    EXPECT_EQ(s.runs[1].run_id, 3);
    EXPECT_FALSE(s.runs[1].complete.has_value());
    EXPECT_EQ(s.x.cols(), 21 + 10);
    ASSERT_EQ(s.left_out_incomplete.size(), 1u);
    EXPECT_EQ(s.left_out_incomplete[0], (ls::run_key{"boat1", 2}));
    EXPECT_EQ(ds::describe_left_out(s), "1 incomplete run (boat1/2)");
    const auto j = ds::data_json(s, sel);
    EXPECT_EQ(j["only_complete"], true);
    ASSERT_EQ(j["left_out_incomplete"].size(), 1u);
    EXPECT_EQ(j["left_out_incomplete"][0]["run_id"], 2);
    EXPECT_EQ(j["runs"][0]["complete"], true);
    EXPECT_TRUE(j["runs"][1]["complete"].is_null());

    sel.only_complete = false;
    const auto all = ds::load(log.path.string(), sel, harbour::ann::feature_set::paper);
    EXPECT_EQ(all.runs.size(), 3u);
    EXPECT_TRUE(all.left_out_incomplete.empty());
    EXPECT_EQ(all.x.cols(), 21 + 30 + 10);

    // When nothing else is left, the refusal says what was left out.
    sel = {};
    sel.condition = ds::condition_filter::waves;
    try {
        ds::load(log.path.string(), sel, harbour::ann::feature_set::paper);
        FAIL() << "an incomplete-only selection was accepted";
    } catch (const input_error& e) {
        EXPECT_THAT(e.what(), HasSubstr("no runs match condition waves"));
        EXPECT_THAT(e.what(), HasSubstr("1 incomplete run (boat1/4)"));
        EXPECT_THAT(e.what(), HasSubstr("--allow-incomplete"));
    }
}
