// `harbour train` as a user runs it: the real binary on a log written by the real logstore
// writer. Checks the model file, the report, the grid and its thread-count independence, that
// every bad input is one line on stderr with exit status 2, and --publish (a test-side controller
// on loopback, domains 60–62).

#include "cli_run.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/logstore/writer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace ls = harbour::logstore;
using ::testing::HasSubstr;

using harbour::test::cli_result;
using harbour::test::lines;
using harbour::test::slurp;

// `runs` calm runs from the origin at different headings; the "pilot" steers with a smooth law
// of the pose so that there is something to learn.
void write_log(const fs::path& db, int runs, int steps)
{
    ls::writer w(db.string());
    for (int id = 1; id <= runs; ++id) {
        ls::run_info r;
        r.run_id = id;
        r.vessel_id = "boat1";
        r.condition = "calm";
        r.psi0 = -1.2 + 0.4 * id;
        r.commander = "pilot";
        r.mode = "lockstep";
        w.begin_run(r);
        w.set_goal(id, "boat1", 75.0, 35.0, 0.2617993877991494, 0.05);
        double x = 0, y = 0, psi = r.psi0;
        for (int k = 0; k <= steps; ++k) {
            ls::state_row s{id, k, 0.1 * k, x, y, psi, 2.0, 0.0, 0.0};
            w.add_state(s, "boat1");
            const double rudder = 0.3 * std::tanh(0.02 * (y - 0.4 * x) - 0.5 * psi);
            const double rpm = 250.0 + 350.0 * std::exp(-0.0004 * (x * x + y * y));
            if (k < steps) {
                w.add_command(ls::command_row{id, k, 0.1 * k, rudder, rpm, "PILOT"}, "boat1");
            }
            x += 0.2 * std::cos(psi);
            y += 0.2 * std::sin(psi);
            psi -= 0.05 * rudder;
        }
        ls::event_row e;
        e.run_id = id;
        e.kind = "DOCKED";
        e.step = steps;
        e.origin = "pilot";
        w.add_event(e, "boat1");
    }
    w.flush();
}

class TrainCli : public ::testing::Test {
protected:
    void SetUp() override
    {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path()
            / ("harbour_train_cli_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    fs::path path(const std::string& name) const { return dir_ / name; }

    // Runs harbour with argv as given (no shell), stdout/stderr to files; always waited for.
    cli_result run(const std::vector<std::string>& args)
    {
        return harbour::test::run_argv(HARBOUR_BIN, args, path("stdout.txt"), path("stderr.txt"));
    }

    fs::path dir_;
};

// Plays a harbour-controller for --publish with the DDS layer alone: a latched ModelUpdate
// reader, and a Presence (role commander) naming the model it has. With `takes` it names an
// update's model as soon as the update is here, as the controller does once the model passed its
// checks; otherwise it keeps naming `has_id` v`has_version`. Its thread is joined by finish() or
// the destructor, whatever the test did.
class fake_controller {
public:
    struct update {
        std::string vessel, id, text;
        std::uint32_t version = 0;
        double test_mse = 0;
    };

    fake_controller(int domain, const std::string& name, const std::string& vessel, bool takes,
        const std::string& has_id = "", std::uint32_t has_version = 0)
        : pp_(domain)
        , t_update_(pp_)
        , t_presence_(pp_)
        , r_update_(pp_, t_update_, harbour::dds::qos::latched())
        , w_presence_(pp_, t_presence_, harbour::dds::qos::presence())
        , c_update_(r_update_)
        , ws_(pp_)
        , takes_(takes)
    {
        namespace hd = harbour::dds;
        dds_guid_t g{};
        hd::check(dds_get_guid(pp_.handle(), &g), "dds_get_guid");
        std::copy(std::begin(g.v), std::end(g.v), std::begin(presence_.participant));
        hd::set_string(presence_.name, name);
        presence_.roles = harbour_msg_ROLE_COMMANDER;
        hd::set_string(presence_.vessel_id, vessel);
        hd::set_string(presence_.model_id, has_id);
        presence_.model_version = has_version;
        w_presence_.write(presence_);
        ws_.attach(c_update_, 1);
        thread_ = std::thread([this] { loop(); });
    }
    ~fake_controller() { finish(); }
    fake_controller(const fake_controller&) = delete;
    fake_controller& operator=(const fake_controller&) = delete;

    // Stops the thread; what it received.
    const std::vector<update>& finish()
    {
        stop_ = true;
        if (thread_.joinable()) {
            thread_.join();
        }
        return updates_;
    }

private:
    void loop()
    {
        namespace hd = harbour::dds;
        while (!stop_) {
            ws_.wait(std::chrono::milliseconds(20));
            r_update_.take_each([&](const harbour_msg_ModelUpdate& u, const dds_sample_info_t&) {
                updates_.push_back(update{std::string(hd::get_string(u.vessel_id)),
                    std::string(hd::get_string(u.model_id)),
                    u.model_json != nullptr ? u.model_json : "", u.version, u.test_mse});
                if (takes_) {
                    hd::set_string(presence_.model_id, updates_.back().id);
                    presence_.model_version = u.version;
                    w_presence_.write(presence_);
                }
            });
        }
    }

    harbour::dds::participant pp_;
    harbour::dds::topic<harbour_msg_ModelUpdate> t_update_;
    harbour::dds::topic<harbour_msg_Presence> t_presence_;
    harbour::dds::reader<harbour_msg_ModelUpdate> r_update_;
    harbour::dds::writer<harbour_msg_Presence> w_presence_;
    harbour::dds::read_condition c_update_;
    harbour::dds::waitset ws_;
    bool takes_;
    harbour_msg_Presence presence_{};
    std::vector<update> updates_; // the thread's until finish()
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

} // namespace

TEST_F(TrainCli, one_network_writes_a_loadable_model_and_its_report)
{
    write_log(path("log.db"), 4, 150);
    const auto r = run({"train", "--db", path("log.db").string(), "--condition", "calm", "--epochs",
        "300", "--layers", "2", "--width", "6", "--activation", "tanh", "--seed", "3", "--out",
        path("m.json").string(), "--report", path("rep").string(), "--quiet"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("4 runs, 600 samples"));
    EXPECT_THAT(r.out, HasSubstr("tanh 2×6"));
    const auto m = harbour::ann::load_model(path("m.json").string());
    EXPECT_EQ(m.network.layer_sizes(), (std::vector<int>{3, 6, 6, 2}));
    EXPECT_EQ(m.features[0].name, "x");
    EXPECT_EQ(m.targets[0].unit, "rad");
    const double test_mse = m.metrics.at("test_mse").get<double>();
    EXPECT_GT(test_mse, 0.0);
    EXPECT_LT(test_mse, 0.5); // learned something (an untrained network is near 1)
    EXPECT_GT(m.metrics.at("train_seconds").get<double>(), 0.0);
    EXPECT_EQ(m.provenance.at("split").at("kind"), "random");
    EXPECT_EQ(m.provenance.at("seed"), 3);
    EXPECT_EQ(m.provenance.at("epochs"), 300);
    EXPECT_EQ(m.provenance.at("data").at("runs").size(), 4u);

    const auto metrics = nlohmann::json::parse(slurp(path("rep") / "metrics.json"));
    EXPECT_EQ(metrics.at("metrics").at("test_mse").get<double>(), test_mse);
    const auto loss = lines(slurp(path("rep") / "loss.csv"));
    ASSERT_EQ(loss.size(), 301u); // header + one row per epoch
    EXPECT_EQ(loss[0], "epoch,train_loss,train_mse,validation_mse");
    // The loss fell: last epoch's training loss below the first's.
    auto train_loss
        = [](const std::string& row) { return std::stod(row.substr(row.find(',') + 1)); };
    EXPECT_LT(train_loss(loss.back()), train_loss(loss[1]));

    // Same command, same seed: the same weights (the file differs only in time stamps).
    const auto r2 = run({"train", "--db", path("log.db").string(), "--condition", "calm",
        "--epochs", "300", "--layers", "2", "--width", "6", "--activation", "tanh", "--seed", "3",
        "--out", path("m2.json").string(), "--quiet"});
    ASSERT_EQ(r2.status, 0) << r2.err;
    const auto m2 = harbour::ann::load_model(path("m2.json").string());
    EXPECT_EQ(harbour::ann::to_json(m2).at("network"), harbour::ann::to_json(m).at("network"));
}

TEST_F(TrainCli, the_paper_grid_selects_by_validation_and_does_not_depend_on_jobs)
{
    write_log(path("log.db"), 5, 80);
    auto grid = [&](const std::string& jobs, const std::string& tag) {
        return run({"train", "--db", path("log.db").string(), "--condition", "all", "--split",
            "by-run", "--grid", "paper", "--epochs", "3", "--jobs", jobs, "--out",
            path("m" + tag + ".json").string(), "--report", path("rep" + tag).string(), "--quiet"});
    };
    const auto r1 = grid("1", "1");
    ASSERT_EQ(r1.status, 0) << r1.err;
    const auto r2 = grid("2", "2");
    ASSERT_EQ(r2.status, 0) << r2.err;
    EXPECT_THAT(r1.out, HasSubstr("grid: 100 configurations"));
    EXPECT_THAT(r1.out, HasSubstr("paper's choice (lowest training error)"));

    auto table = [&](const std::string& tag) {
        const auto rows = lines(slurp(path("rep" + tag) / "grid.csv"));
        // Drop the train_seconds column (11th): everything else must match.
        std::vector<std::string> out;
        for (const auto& row : rows) {
            std::vector<std::string> cells;
            std::stringstream ss(row);
            for (std::string c; std::getline(ss, c, ',');) {
                cells.push_back(c);
            }
            std::string kept;
            for (std::size_t i = 0; i < cells.size(); ++i) {
                if (i != 10) {
                    kept += cells[i] + ",";
                }
            }
            out.push_back(kept);
        }
        return out;
    };
    const auto t1 = table("1"), t2 = table("2");
    ASSERT_EQ(t1.size(), 101u);
    EXPECT_EQ(t1, t2);

    // The written model is the row with the lowest validation MSE.
    const auto m = harbour::ann::load_model(path("m1.json").string());
    const auto rows = lines(slurp(path("rep1") / "grid.csv"));
    double best = 1e300;
    std::string best_arch;
    for (std::size_t i = 1; i < rows.size(); ++i) {
        std::vector<std::string> c;
        std::stringstream ss(rows[i]);
        for (std::string cell; std::getline(ss, cell, ',');) {
            c.push_back(cell);
        }
        const double v = std::stod(c[5]);
        if (v < best) {
            best = v;
            best_arch = c[1] + " " + c[2] + "×" + c[3];
        }
    }
    EXPECT_EQ(m.metrics.at("architecture"), best_arch);
    EXPECT_EQ(m.metrics.at("selected_by"), "validation_mse");
    EXPECT_TRUE(fs::exists(path("rep1") / "paper_choice_model.json"));
    EXPECT_TRUE(m.metrics.at("grid").contains("paper_choice_by_training"));
}

TEST_F(TrainCli, incomplete_runs_are_left_out_unless_allowed)
{
    write_log(path("log.db"), 5, 60);
    {
        // The pilot ended each run at state 60: its answer to state 60 and the plant's state 61
        // complete runs 1, 2 and 5; runs 3 and 4 never got them and are found incomplete. A
        // run not decided (there is none here) would be taken.
        ls::writer w(path("log.db").string());
        for (int id : {1, 2, 5}) {
            w.add_command(ls::command_row{id, 60, 6.0, 0.0, 0.0, "PILOT"}, "boat1");
            w.add_state(ls::state_row{id, 61, 6.1, 0, 0, 0, 0, 0, 0}, "boat1");
            ASSERT_TRUE(w.finish_run("boat1", id, false).value_or(ls::run_verdict{}).complete);
        }
        for (int id : {3, 4}) {
            ASSERT_FALSE(
                w.finish_run("boat1", id, true).value_or(ls::run_verdict{true, "", 0}).complete);
        }
    }
    const std::vector<std::string> base{"train", "--db", path("log.db").string(), "--condition",
        "calm", "--epochs", "20", "--layers", "1", "--width", "4", "--quiet"};
    auto with = [&](std::vector<std::string> extra) {
        auto args = base;
        args.insert(args.end(), extra.begin(), extra.end());
        return args;
    };

    const auto r = run(with({"--out", path("m.json").string()}));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(lines(r.err),
        (std::vector<std::string>{"harbour train: leaving out 2 incomplete runs (boat1/3, "
                                  "boat1/4); --allow-incomplete takes them"}));
    EXPECT_THAT(r.out, HasSubstr("3 runs, 183 samples")); // 61 state-command pairs each
    const auto m = harbour::ann::load_model(path("m.json").string());
    const auto& data = m.provenance.at("data");
    EXPECT_EQ(data.at("only_complete"), true);
    ASSERT_EQ(data.at("runs").size(), 3u);
    EXPECT_EQ(data.at("runs")[2].at("run_id"), 5);
    EXPECT_EQ(data.at("runs")[2].at("complete"), true);
    ASSERT_EQ(data.at("left_out_incomplete").size(), 2u);
    EXPECT_EQ(data.at("left_out_incomplete")[0].at("run_id"), 3);
    EXPECT_EQ(data.at("left_out_incomplete")[1].at("vessel_id"), "boat1");

    const auto all = run(with({"--allow-incomplete", "--out", path("all.json").string()}));
    ASSERT_EQ(all.status, 0) << all.err;
    EXPECT_EQ(all.err, "");
    EXPECT_THAT(all.out, HasSubstr("5 runs, 303 samples"));
    const auto ma = harbour::ann::load_model(path("all.json").string());
    EXPECT_EQ(ma.provenance.at("data").at("only_complete"), false);
    EXPECT_EQ(ma.provenance.at("data").at("runs").size(), 5u);

    // --docked-only still selects as before, next to the completeness filter.
    const auto docked = run(with({"--docked-only", "--out", path("docked.json").string()}));
    ASSERT_EQ(docked.status, 0) << docked.err;
    EXPECT_THAT(docked.out, HasSubstr("3 runs, 183 samples"));
}

TEST_F(TrainCli, bad_input_is_one_line_and_exit_2)
{
    write_log(path("one.db"), 1, 30);
    {
        std::ofstream(path("junk.db")) << "not a database";
    }
    const std::string one = path("one.db").string();
    const std::string out = path("m.json").string();
    struct bad_case {
        std::vector<std::string> args;
        std::string message;
    };
    const std::vector<bad_case> cases{
        {{"train", "--db", one, "--condition", "calm", "--split", "by-run", "--out", out},
            "needs at least 3 runs"},
        {{"train", "--db", one, "--condition", "calm", "--split", "by-run", "--validation-fraction",
             "0", "--out", out},
            "needs at least 2 runs"},
        {{"train", "--db", one, "--condition", "waves", "--out", out}, "no runs match"},
        {{"train", "--db", path("junk.db").string(), "--condition", "calm", "--out", out},
            "junk.db"},
        {{"train", "--db", one, "--condition", "rough", "--out", out}, "--condition"},
        {{"train", "--db", one, "--condition", "calm", "--activation", "swish", "--out", out},
            "--activation"},
        {{"train", "--db", one, "--condition", "calm", "--grid", "paper", "--layers", "2", "--out",
             out},
            "exclude each other"},
        {{"train", "--db", one, "--condition", "calm", "--epochs", "0", "--out", out}, "--epochs"},
        {{"train", "--db", one, "--condition", "calm"}, "--out is required"},
    };
    for (const auto& c : cases) {
        const auto r = run(c.args);
        EXPECT_EQ(r.status, 2) << c.message << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr(c.message));
        EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
        EXPECT_FALSE(fs::exists(out)) << c.message;
    }
}

TEST_F(TrainCli, publish_sends_the_model_file_as_a_model_update)
{
    write_log(path("log.db"), 3, 60);
    fake_controller controller(61, "controller", "boat7", true);
    const auto r = run({"train", "--db", path("log.db").string(), "--condition", "calm", "--epochs",
        "5", "--layers", "1", "--width", "3", "--out", path("dock-a.json").string(), "--publish",
        "--domain", "61", "--vessel", "boat7", "--model-version", "42", "--quiet"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("published: ModelUpdate 'dock-a' v42 for boat7"));
    // The trainer waited until our Presence named the model before it exited: the sample is
    // here.
    const auto& updates = controller.finish();
    ASSERT_EQ(updates.size(), 1u);
    EXPECT_EQ(updates[0].text, slurp(path("dock-a.json"))); // the file, byte for byte
    EXPECT_EQ(updates[0].vessel, "boat7");
    EXPECT_EQ(updates[0].id, "dock-a");
    EXPECT_EQ(updates[0].version, 42u);
    const auto m = harbour::ann::parse_model(updates[0].text, "update");
    EXPECT_EQ(updates[0].test_mse, m.metrics.at("test_mse").get<double>());
}

TEST_F(TrainCli, publish_to_a_controller_that_keeps_its_model_names_it)
{
    write_log(path("log.db"), 3, 60);
    fake_controller controller(60, "ctl-b", "boat1", false, "old", 3);
    const auto r = run({"train", "--db", path("log.db").string(), "--condition", "calm", "--epochs",
        "2", "--layers", "1", "--width", "3", "--out", path("m.json").string(), "--publish",
        "--domain", "60", "--model-version", "7", "--publish-wait", "3", "--quiet"});
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_THAT(r.err,
        HasSubstr("ModelUpdate 'm' v7 for boat1 matched on domain 60 but was not "
                  "taken within 3s: controller 'ctl-b' (vessel 'boat1') has 'old' "
                  "v3"));
    EXPECT_THAT(r.err, HasSubstr("the model file " + path("m.json").string() + " is written"));
    EXPECT_TRUE(fs::exists(path("m.json")));
    EXPECT_EQ(controller.finish().size(), 1u); // it did receive the update
}

TEST_F(TrainCli, publish_without_a_controller_fails_but_keeps_the_file)
{
    write_log(path("log.db"), 3, 60);
    const auto r = run({"train", "--db", path("log.db").string(), "--condition", "calm", "--epochs",
        "2", "--layers", "1", "--width", "3", "--out", path("m.json").string(), "--publish",
        "--domain", "62", "--publish-wait", "0.5", "--quiet"});
    EXPECT_EQ(r.status, 1);
    EXPECT_THAT(r.err, HasSubstr("no ModelUpdate reader matched on domain 62"));
    EXPECT_TRUE(fs::exists(path("m.json")));
    const auto bad = run({"train", "--db", path("log.db").string(), "--condition", "calm", "--out",
        path("n.json").string(), "--publish"});
    EXPECT_EQ(bad.status, 2);
    EXPECT_THAT(bad.err, HasSubstr("--publish needs --domain"));
}
