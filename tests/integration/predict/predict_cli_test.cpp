// `harbour predict` end to end: the real CLI on a model trained by `harbour train` from a small
// calm `harbour campaign` (headings −60..60° every 30°). It docks from 15°, a heading it was not
// trained on; bad model paths, non-finite initial states and truncated model files are one line
// on stderr with exit 2; a target far outside the training region is warned about (and does not
// dock); --db keeps the run. The CLI starts and reaps its own children; each command here runs
// under `timeout` so a hang fails the test instead of stalling it.

#include "cli_run.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path out_dir = HARBOUR_TEST_OUT_DIR;

using harbour::test::cli_result;
using harbour::test::describe;
using harbour::test::lines;
using harbour::test::slurp;

// Runs `harbour ARGS` with a wall-time limit (s), stdout and stderr captured separately; exit
// status 124 when `timeout` had to stop it.
cli_result harbour(const std::vector<std::string>& args, int wall_s = 120)
{
    static int serial = 0;
    const fs::path base
        = out_dir / ("cmd-" + std::to_string(::getpid()) + "-" + std::to_string(++serial));
    return harbour::test::run_with_timeout(HARBOUR_BIN, args, wall_s, base);
}

class predict_cli : public ::testing::Test {
protected:
    static inline fs::path dir, db, model;

    // The recipe trains on (nearly) every sample with no validation hold-out and 1000 epochs:
    // measured, that docks from 15°, −45° and 45° for seeds 1–6, whereas 2×12 at 300 epochs
    // with the default split timed out from 15° for seed 1.
    // ctest runs every test in its own process: the first one builds the campaign log and the
    // model under a lock, the others reuse them. A stamp of the binaries that make them (size,
    // mtime) makes a rebuilt CLI, plant, pilot or logger rebuild them.
    static void SetUpTestSuite()
    {
        dir = out_dir / "fixture";
        db = dir / "calm.db";
        model = dir / "calm.json";
        harbour::test::built_once once(dir, fs::path(HARBOUR_BIN).parent_path(),
            {"harbour", "harbour-plant", "harbour-pilot", "harbour-logger"}, {db, model});
        if (once.stale()) {
            once.clear();
            const auto c = harbour({"campaign", "--conditions", "calm", "--headings", "-60:60:30",
                                       "--db", db.string(), "--quiet", "--domain", "212"},
                240);
            ASSERT_EQ(c.status, 0) << describe(c);
            const auto t
                = harbour({"train", "--db", db.string(), "--condition", "calm", "--epochs", "1000",
                              "--layers", "2", "--width", "12", "--seed", "1", "--test-fraction",
                              "0.01", "--validation-fraction", "0", "--out", model.string()},
                    240);
            ASSERT_EQ(t.status, 0) << describe(t);
            // Every run of the campaign made it into the log whole: a run whose RunControl the
            // logger missed has no condition and would be left out, and the model trained
            // without it does not dock from 15°.
            ASSERT_THAT(t.out, HasSubstr(", 5 runs,")) << describe(t);
            once.done();
        }
    }

    void SetUp() override
    {
        ASSERT_TRUE(fs::exists(model)) << "the fixture failed to build " << model;
    }
};

// (a) The network docks from 15°, between the headings it was trained on, within 5 % of each
// berth component, and reports it as one JSON object.
TEST_F(predict_cli, docks_from_an_unseen_heading)
{
    const auto r = harbour({"predict", "--model", model.string(), "--initial", "0,0,15", "--json",
        "--quiet", "--domain", "213"});
    ASSERT_EQ(r.status, 0) << describe(r);
    const auto out = lines(r.out);
    ASSERT_EQ(out.size(), 1u) << r.out;
    const auto j = nlohmann::json::parse(out.front());
    EXPECT_TRUE(j.at("docked").get<bool>());
    EXPECT_EQ(j.at("outcome"), "DOCKED");
    const double t = j.at("time_s").get<double>();
    const auto steps = j.at("steps").get<long long>();
    EXPECT_GT(t, 10.0);
    EXPECT_NEAR(t, 0.1 * static_cast<double>(steps), 1e-6); // dt = 0.1 s
    EXPECT_GE(j.at("run_id").get<long long>(), 1);
    const auto& f = j.at("final");
    const auto& e = j.at("error");
    EXPECT_NEAR(f.at("x").get<double>(), 75.0, 0.05 * 75.0);
    EXPECT_NEAR(f.at("y").get<double>(), 35.0, 0.05 * 35.0);
    EXPECT_NEAR(f.at("psi_deg").get<double>(), 15.0, 0.05 * 15.0);
    EXPECT_TRUE(std::isfinite(f.at("u").get<double>()));
    EXPECT_LE(std::abs(e.at("x").get<double>()), 0.05 * 75.0);
    EXPECT_LE(std::abs(e.at("y").get<double>()), 0.05 * 35.0);
    EXPECT_LE(std::abs(e.at("psi_deg").get<double>()), 0.05 * 15.0);
    // The error is the final pose's distance from the berth, whichever sign convention is used.
    EXPECT_NEAR(std::abs(e.at("x").get<double>()), std::abs(f.at("x").get<double>() - 75.0), 1e-6);
    EXPECT_NEAR(std::abs(e.at("y").get<double>()), std::abs(f.at("y").get<double>() - 35.0), 1e-6);
}

// (a') Table 4's first calm case through the navigation path: the plant as a simulated GNSS
// receiver (NMEA over loopback TCP), [gpsd,] harbour-nav, the same controller binary and model,
// in real time. It docks within 5 % by the feed's state and by the boat's true one, the two
// agree (a noiseless receiver: the feed's final state is the truth of a moment before), and it
// docks about when the plant's own ShipState path does.
void expect_docks_through_the_feed(const nlohmann::json& feed, const nlohmann::json& plant)
{
    EXPECT_TRUE(feed.at("docked").get<bool>()) << feed.dump();
    EXPECT_EQ(feed.at("feed"), "nmea");
    for (const char* which : {"error", "truth_error"}) {
        const auto& e = feed.at(which);
        EXPECT_LE(std::abs(e.at("x").get<double>()), 0.05 * 75.0) << which;
        EXPECT_LE(std::abs(e.at("y").get<double>()), 0.05 * 35.0) << which;
        EXPECT_LE(std::abs(e.at("psi_deg").get<double>()), 0.05 * 15.0) << which;
    }
    const auto& f = feed.at("final");
    const auto& t = feed.at("truth_final");
    // The truth is the plant's last step, up to one feed period (0.1 s wall) after the feed's.
    EXPECT_NEAR(f.at("x").get<double>(), t.at("x").get<double>(), 0.5);
    EXPECT_NEAR(f.at("y").get<double>(), t.at("y").get<double>(), 0.5);
    EXPECT_NEAR(f.at("psi_deg").get<double>(), t.at("psi_deg").get<double>(), 0.5);
    EXPECT_NEAR(feed.at("time_s").get<double>(), plant.at("time_s").get<double>(), 10.0);
}

nlohmann::json last_json(const cli_result& r)
{
    const auto out = lines(r.out);
    return out.empty() ? nlohmann::json() : nlohmann::json::parse(out.back());
}

TEST_F(predict_cli, docks_table_4_calm_through_the_nmea_feed)
{
    const auto plant = harbour({"predict", "--model", model.string(), "--initial", "0,0,23.3",
        "--json", "--quiet", "--domain", "214"});
    ASSERT_EQ(plant.status, 0) << describe(plant);
    const auto r = harbour({"predict", "--model", model.string(), "--initial", "0,0,23.3", "--feed",
                               "nmea", "--warp", "4", "--json", "--quiet", "--domain", "215"},
        150);
    ASSERT_EQ(r.status, 0) << describe(r);
    expect_docks_through_the_feed(last_json(r), last_json(plant));
}

TEST_F(predict_cli, docks_table_4_calm_through_gpsd)
{
    const auto plant = harbour({"predict", "--model", model.string(), "--initial", "0,0,23.3",
        "--json", "--quiet", "--domain", "216"});
    ASSERT_EQ(plant.status, 0) << describe(plant);
    const auto r = harbour({"predict", "--model", model.string(), "--initial", "0,0,23.3", "--feed",
                               "nmea", "--gpsd", "--json", "--quiet", "--domain", "217"},
        280);
    ASSERT_EQ(r.status, 0) << describe(r);
    expect_docks_through_the_feed(last_json(r), last_json(plant));
}

TEST_F(predict_cli, feed_flags_without_the_feed_are_refused)
{
    for (const std::vector<std::string>& extra : {std::vector<std::string>{"--gpsd"},
             {"--warp", "2"}, {"--feed", "gnss"}, {"--feed", "nmea", "--gpsd", "--warp", "2"}}) {
        std::vector<std::string> args
            = {"predict", "--model", model.string(), "--initial", "0,0,15", "--domain", "89"};
        args.insert(args.end(), extra.begin(), extra.end());
        const auto r = harbour(args, 30);
        EXPECT_EQ(r.status, 2) << describe(r);
        EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    }
}

// (b) A model path that does not exist: exit 2, one line naming the file, nothing started.
TEST_F(predict_cli, missing_model_is_one_line_naming_the_file)
{
    const std::string missing = (dir / "no-such-model.json").string();
    const auto r = harbour(
        {"predict", "--model", missing, "--initial", "0,0,15", "--json", "--domain", "89"}, 30);
    EXPECT_EQ(r.status, 2) << describe(r);
    ASSERT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_THAT(r.err, HasSubstr("no-such-model.json"));
    EXPECT_TRUE(r.out.empty()) << r.out;
}

// (c) A NaN in the initial state: exit 2, one line naming --initial.
TEST_F(predict_cli, nan_initial_state_is_one_line_naming_the_flag)
{
    const auto r = harbour(
        {"predict", "--model", model.string(), "--initial", "0,nan,10", "--json", "--domain", "89"},
        30);
    EXPECT_EQ(r.status, 2) << describe(r);
    ASSERT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_THAT(r.err, HasSubstr("--initial"));
    EXPECT_TRUE(r.out.empty()) << r.out;
}

// (d) A berth far from anything the campaign visited: a warning about the training region, then
// the run happens and does not dock (exit 1).
TEST_F(predict_cli, target_outside_training_region_warns_and_does_not_dock)
{
    const auto r = harbour({"predict", "--model", model.string(), "--initial", "0,0,15", "--target",
        "300,-80,90", "--time-limit", "20", "--json", "--quiet", "--domain", "218"});
    EXPECT_EQ(r.status, 1) << describe(r);
    EXPECT_THAT(r.err, HasSubstr("training region"));
    EXPECT_THAT(r.err, HasSubstr("warning"));
    const auto out = lines(r.out);
    ASSERT_EQ(out.size(), 1u) << describe(r);
    const auto j = nlohmann::json::parse(out.front());
    EXPECT_FALSE(j.at("docked").get<bool>());
    EXPECT_EQ(j.at("outcome"), "TIMEOUT");
    EXPECT_NEAR(j.at("time_s").get<double>(), 20.0, 0.11);
}

// (e) A model file cut off mid-JSON: exit 2 with one line, no crash.
TEST_F(predict_cli, truncated_model_is_refused)
{
    const std::string text = slurp(model);
    ASSERT_GT(text.size(), 100u);
    const fs::path cut = out_dir / ("truncated-" + std::to_string(::getpid()) + ".json");
    std::ofstream(cut, std::ios::binary) << text.substr(0, text.size() / 2);
    const auto r = harbour(
        {"predict", "--model", cut.string(), "--initial", "0,0,15", "--json", "--domain", "89"},
        30);
    std::error_code ec;
    fs::remove(cut, ec);
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_THAT(r.err, HasSubstr(cut.filename().string()));
    EXPECT_TRUE(r.out.empty()) << r.out;
}

// (f) --db FILE keeps the run: `harbour runs` lists it, steered by the controller, with the
// outcome predict reported.
TEST_F(predict_cli, db_keeps_the_run_with_commander_controller)
{
    const fs::path log = out_dir / ("predict-" + std::to_string(::getpid()) + ".db");
    std::error_code ec;
    fs::remove(log, ec);
    const auto r = harbour({"predict", "--model", model.string(), "--initial", "0,0,15", "--db",
        log.string(), "--json", "--quiet", "--domain", "219"});
    ASSERT_EQ(r.status, 0) << describe(r);
    const auto j = nlohmann::json::parse(lines(r.out).at(0));
    EXPECT_EQ(j.at("db").get<std::string>(), fs::absolute(log).string());
    const auto runs = harbour({"runs", "--db", log.string(), "--json"}, 30);
    ASSERT_EQ(runs.status, 0) << describe(runs);
    const auto listed = nlohmann::json::parse(runs.out);
    const nlohmann::json* found = nullptr;
    const auto& arr = listed.is_array() ? listed : listed.at("runs");
    for (const auto& run : arr) {
        if (run.at("run_id") == j.at("run_id")) {
            found = &run;
        }
    }
    ASSERT_NE(found, nullptr) << runs.out;
    EXPECT_EQ(found->at("commander"), "controller");
    EXPECT_EQ(found->at("outcome"), "DOCKED");
    EXPECT_EQ(found->at("condition"), "calm");
    for (const char* ext : {"", "-wal", "-shm"}) {
        fs::remove(log.string() + ext, ec);
    }
}

} // namespace
