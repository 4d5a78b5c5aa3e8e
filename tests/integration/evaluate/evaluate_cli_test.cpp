// `harbour evaluate` end to end: the real CLI (which starts and reaps plant, controller and
// logger itself) on a model trained by `harbour train` from a small calm `harbour campaign` of the
// demonstrator (headings −60..60° every 30°). Small evaluations (8 runs over 4 vessels) checked on
// their numbers: the counts add up, every run is the seed's draw from the scenario's boxes
// (libs/scenario, computed here independently of the CLI), the same seed flies the same runs
// whatever the number of vessels and another seed other runs, the default seed is not the one a
// default campaign draws with, random berths come with absolute tolerances, the summary's
// quantiles are those of the runs it lists, bad flags are exit 2 and a run that cannot finish
// exit 1 with its reason. Every command runs under `timeout`, so a hang fails instead of stalling.

#include "cli_run.hpp"
#include "harbour/scenario/berths.hpp"
#include "harbour/scenario/starts.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace sc = harbour::scenario;
using harbour::test::cli_result;
using harbour::test::describe;
using harbour::test::lines;
using ::testing::HasSubstr;
using json = nlohmann::json;

constexpr double deg = std::numbers::pi / 180.0;
const fs::path out_dir = HARBOUR_TEST_OUT_DIR;

cli_result harbour(const std::vector<std::string>& args, int wall_s = 50)
{
    static int serial = 0;
    const fs::path base
        = out_dir / ("cmd-" + std::to_string(::getpid()) + "-" + std::to_string(++serial));
    return harbour::test::run_with_timeout(HARBOUR_BIN, args, wall_s, base);
}

// The last line of stdout as JSON (null when there is none or it is not JSON).
json last_json(const cli_result& r)
{
    const auto out = lines(r.out);
    return out.empty() ? json() : json::parse(out.back(), nullptr, false);
}

class evaluate_cli : public ::testing::Test {
protected:
    static inline fs::path dir, db, model;

    // The predict suite's recipe (it docks from headings between the trained ones), built once
    // into this build directory under a lock; a stamp of the binaries that make it rebuilds it
    // when one of them is rebuilt.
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
                                       "--db", db.string(), "--quiet", "--domain", "149"},
                50);
            ASSERT_EQ(c.status, 0) << describe(c);
            const auto t
                = harbour({"train", "--db", db.string(), "--condition", "calm", "--epochs", "1000",
                              "--layers", "2", "--width", "12", "--seed", "1", "--test-fraction",
                              "0.01", "--validation-fraction", "0", "--out", model.string()},
                    50);
            ASSERT_EQ(t.status, 0) << describe(t);
            ASSERT_THAT(t.out, HasSubstr(", 5 runs,")) << describe(t);
            once.done();
        }
    }

    void SetUp() override
    {
        ASSERT_TRUE(fs::exists(model)) << "the fixture failed to build " << model;
    }

    // `harbour evaluate --model M --json --quiet ARGS`; exit 0 and a JSON last line asserted.
    static json evaluate(std::vector<std::string> args)
    {
        std::vector<std::string> all = {"evaluate", "--model", model.string(), "--json", "--quiet"};
        all.insert(all.end(), args.begin(), args.end());
        const auto r = harbour(all);
        EXPECT_EQ(r.status, 0) << describe(r);
        const auto j = last_json(r);
        EXPECT_TRUE(j.is_object()) << describe(r);
        return j.is_object() ? j : json::object();
    }
};

void expect_start(const json& initial, const harbour::dynamics::state& want, std::size_t i)
{
    EXPECT_NEAR(initial.at("x").get<double>(), want.x, 1e-9) << "run " << i;
    EXPECT_NEAR(initial.at("y").get<double>(), want.y, 1e-9) << "run " << i;
    EXPECT_NEAR(initial.at("psi_deg").get<double>(), want.psi / deg, 1e-9) << "run " << i;
    EXPECT_NEAR(initial.at("u").get<double>(), want.u, 1e-12) << "run " << i;
}

void expect_in_default_start_box(const json& initial)
{
    EXPECT_GE(initial.at("x").get<double>(), -10.0);
    EXPECT_LE(initial.at("x").get<double>(), 10.0);
    EXPECT_GE(initial.at("y").get<double>(), -10.0);
    EXPECT_LE(initial.at("y").get<double>(), 10.0);
    EXPECT_GE(initial.at("psi_deg").get<double>(), -90.0);
    EXPECT_LE(initial.at("psi_deg").get<double>(), 90.0);
    EXPECT_EQ(initial.at("u").get<double>(), 0.0);
}

// The p-quantile of `v` by linear interpolation between order statistics, computed here.
double quantile(std::vector<double> v, double p)
{
    std::sort(v.begin(), v.end());
    const double pos = p * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(pos);
    const auto hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// (a) Eight held-out runs over four vessels: the counts add up, every run is start i of the
// seed's draw from the default [starts] box to the paper's berth, the docked ones are inside
// the paper's tolerance, and the summary's quantiles are those of the runs it lists. The time
// limit, 150 s, lies inside the spread of these starts' docking times (about 110–220 s with the
// scenario's 400 s), so some dock and some time out.
TEST_F(evaluate_cli, counts_add_up_and_every_run_is_the_seeds_draw)
{
    const auto j = evaluate(
        {"--starts", "random:8:5", "--vessels", "4", "--time-limit", "150", "--domain", "140"});
    ASSERT_TRUE(j.contains("runs")) << j.dump();
    EXPECT_EQ(j.at("total"), 8);
    EXPECT_EQ(j.at("flown"), 8);
    const auto docked = j.at("docked").get<std::size_t>();
    const auto& failures = j.at("failures");
    EXPECT_EQ(docked + failures.size(), 8u);
    std::size_t by_outcome = 0;
    for (const auto& [name, n] : j.at("outcomes").items()) {
        by_outcome += n.get<std::size_t>();
    }
    EXPECT_EQ(by_outcome, 8u);
    EXPECT_EQ(j.at("outcomes").value("DOCKED", 0u), docked);
    // The network trained on the demonstrator's runs docks at least some held-out starts.
    EXPECT_GE(docked, 1u);
    EXPECT_GE(failures.size(), 1u);
    EXPECT_EQ(j.at("starts").at("seed"), 5);
    EXPECT_TRUE(j.at("berths").is_null());

    const auto want = sc::draw_starts(sc::start_box{}, 8, 5);
    const auto& runs = j.at("runs");
    ASSERT_EQ(runs.size(), 8u);
    std::vector<double> times, position, heading;
    std::set<std::string> vessels;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        const auto& r = runs[i];
        EXPECT_EQ(r.at("run_id").get<std::size_t>(), i + 1); // a fresh temporary log
        expect_start(r.at("initial"), want[i], i);
        EXPECT_EQ(r.at("berth").at("x"), 75.0);
        EXPECT_EQ(r.at("berth").at("y"), 35.0);
        EXPECT_NEAR(r.at("berth").at("psi_deg").get<double>(), 15.0, 1e-12);
        EXPECT_FALSE(r.at("drawn_berth").get<bool>());
        // The paper's 5 % of each component.
        EXPECT_NEAR(r.at("tolerance").at("x_m").get<double>(), 3.75, 1e-12);
        EXPECT_NEAR(r.at("tolerance").at("y_m").get<double>(), 1.75, 1e-12);
        EXPECT_NEAR(r.at("tolerance").at("psi_deg").get<double>(), 0.75, 1e-12);
        vessels.insert(r.at("vessel").get<std::string>());
        const auto& e = r.at("error");
        ASSERT_TRUE(e.is_object()) << r.dump();
        const double ex = e.at("x").get<double>(), ey = e.at("y").get<double>();
        const double epsi = e.at("psi_deg").get<double>();
        // The error is the final pose's distance from the berth.
        EXPECT_NEAR(ex, r.at("final").at("x").get<double>() - 75.0, 1e-9);
        EXPECT_NEAR(ey, r.at("final").at("y").get<double>() - 35.0, 1e-9);
        position.push_back(std::hypot(ex, ey));
        heading.push_back(std::abs(epsi));
        const double t = r.at("time_s").get<double>();
        if (r.at("outcome") == "DOCKED") {
            times.push_back(t);
            EXPECT_LE(std::abs(ex), 3.75);
            EXPECT_LE(std::abs(ey), 1.75);
            EXPECT_LE(std::abs(epsi), 0.75);
            EXPECT_GT(t, 10.0);
            EXPECT_LT(t, 150.0);
        } else {
            EXPECT_EQ(r.at("outcome"), "TIMEOUT");
            EXPECT_NEAR(t, 150.0, 0.11) << r.dump(); // --time-limit
        }
    }
    // Four vessels flew them (each serves two runs when they take as long).
    EXPECT_GE(vessels.size(), 2u);
    for (const auto& v : vessels) {
        EXPECT_THAT(v, ::testing::MatchesRegex("boat[1-4]"));
    }
    for (const auto& f : failures) {
        EXPECT_NE(f.at("outcome"), "DOCKED");
        expect_in_default_start_box(f.at("initial"));
        const auto i = f.at("run_id").get<std::size_t>() - 1;
        ASSERT_LT(i, want.size());
        expect_start(f.at("initial"), want[i], i);
        EXPECT_EQ(f.at("outcome"), runs[i].at("outcome"));
    }
    const auto& tq = j.at("time_s");
    EXPECT_EQ(tq.at("count").get<std::size_t>(), docked);
    if (!times.empty()) {
        EXPECT_DOUBLE_EQ(tq.at("min").get<double>(), quantile(times, 0.0));
        EXPECT_DOUBLE_EQ(tq.at("p10").get<double>(), quantile(times, 0.1));
        EXPECT_DOUBLE_EQ(tq.at("p50").get<double>(), quantile(times, 0.5));
        EXPECT_DOUBLE_EQ(tq.at("p90").get<double>(), quantile(times, 0.9));
        EXPECT_DOUBLE_EQ(tq.at("max").get<double>(), quantile(times, 1.0));
    }
    const auto& pq = j.at("position_error_m");
    EXPECT_EQ(pq.at("count"), 8);
    EXPECT_NEAR(pq.at("p50").get<double>(), quantile(position, 0.5), 1e-9);
    EXPECT_NEAR(pq.at("max").get<double>(), quantile(position, 1.0), 1e-9);
    EXPECT_NEAR(j.at("heading_error_deg").at("p90").get<double>(), quantile(heading, 0.9), 1e-9);
}

// (b) The same seed flies the same runs whatever the number of vessels (lockstep: a run's
// trajectory is its own); another seed draws other starts.
TEST_F(evaluate_cli, same_seed_same_runs_another_seed_other_runs)
{
    const auto a = evaluate({"--starts", "random:8:5", "--vessels", "4", "--domain", "141"});
    const auto b = evaluate({"--starts", "random:8:5", "--vessels", "2", "--domain", "142"});
    const auto c = evaluate({"--starts", "random:8:6", "--vessels", "4", "--domain", "143"});
    ASSERT_EQ(a.at("runs").size(), 8u);
    ASSERT_EQ(b.at("runs").size(), 8u);
    ASSERT_EQ(c.at("runs").size(), 8u);
    EXPECT_EQ(a.at("docked"), b.at("docked"));
    for (std::size_t i = 0; i < 8; ++i) {
        const auto &ra = a.at("runs")[i], &rb = b.at("runs")[i], &rc = c.at("runs")[i];
        EXPECT_EQ(ra.at("initial"), rb.at("initial")) << i;
        EXPECT_EQ(ra.at("outcome"), rb.at("outcome")) << i;
        EXPECT_EQ(ra.at("time_s"), rb.at("time_s")) << i;
        EXPECT_EQ(ra.at("error"), rb.at("error")) << i;
        EXPECT_NE(ra.at("initial").at("x"), rc.at("initial").at("x")) << i;
        EXPECT_NE(ra.at("initial").at("psi_deg"), rc.at("initial").at("psi_deg")) << i;
    }
    const auto want = sc::draw_starts(sc::start_box{}, 8, 6);
    for (std::size_t i = 0; i < 8; ++i) {
        expect_start(c.at("runs")[i].at("initial"), want[i], i);
    }
}

// (c) Without SEED the starts are drawn with the held-out seed, the scenario's seed + 1000000,
// not with the scenario's seed a campaign's `--starts random:N` draws with.
TEST_F(evaluate_cli, default_seed_is_held_out_from_the_default_campaign)
{
    const auto j = evaluate({"--starts", "random:4", "--domain", "144"});
    EXPECT_EQ(j.at("starts").at("seed"), 1000001);
    const auto held_out = sc::draw_starts(sc::start_box{}, 4, 1000001);
    const auto training = sc::draw_starts(sc::start_box{}, 4, 1);
    ASSERT_EQ(j.at("runs").size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
        const auto& initial = j.at("runs")[i].at("initial");
        expect_start(initial, held_out[i], i);
        EXPECT_GT(std::abs(initial.at("x").get<double>() - training[i].x), 1e-6) << i;
    }
}

// (d) Random berths: berth i is berth i of the seed's draw from the default [berths] box (its
// own stream: the starts are those of the start seed still), judged by the paper's box at its
// own berth in absolute terms; without SEED the berths use the starts' seed.
TEST_F(evaluate_cli, random_berths_are_the_seeds_draw_with_absolute_tolerances)
{
    std::vector<std::string> args = {"evaluate", "--model", model.string(), "--json", "--quiet",
        "--starts", "random:8:5", "--berths", "random:3", "--time-limit", "150", "--domain", "145"};
    const auto r = harbour(args);
    ASSERT_EQ(r.status, 0) << describe(r);
    // The fixture's model sees (x, y, ψ) only: the CLI says what random berths then test.
    EXPECT_THAT(r.err, HasSubstr("do not include the berth"));
    const auto j = last_json(r);
    ASSERT_TRUE(j.is_object()) << describe(r);
    EXPECT_EQ(j.at("berths").at("seed"), 3);
    const auto berths = sc::draw_berths(sc::berth_box{}, 8, 3);
    const auto starts = sc::draw_starts(sc::start_box{}, 8, 5);
    ASSERT_EQ(j.at("runs").size(), 8u);
    EXPECT_EQ(j.at("docked").get<std::size_t>() + j.at("failures").size(), 8u);
    for (std::size_t i = 0; i < 8; ++i) {
        const auto& run = j.at("runs")[i];
        const auto& b = run.at("berth");
        EXPECT_TRUE(run.at("drawn_berth").get<bool>());
        EXPECT_NEAR(b.at("x").get<double>(), berths[i].x_m, 1e-9) << i;
        EXPECT_NEAR(b.at("y").get<double>(), berths[i].y_m, 1e-9) << i;
        EXPECT_NEAR(b.at("psi_deg").get<double>(), berths[i].psi_rad / deg, 1e-9) << i;
        EXPECT_GE(b.at("x").get<double>(), 55.0);
        EXPECT_LE(b.at("x").get<double>(), 95.0);
        EXPECT_GE(b.at("y").get<double>(), 15.0);
        EXPECT_LE(b.at("y").get<double>(), 55.0);
        EXPECT_GE(b.at("psi_deg").get<double>(), -15.0 - 1e-9);
        EXPECT_LE(b.at("psi_deg").get<double>(), 45.0 + 1e-9);
        expect_start(run.at("initial"), starts[i], i);
        // The same box at every berth, not 5 % of where it lies.
        EXPECT_NEAR(run.at("tolerance").at("x_m").get<double>(), 3.75, 1e-12);
        EXPECT_NEAR(run.at("tolerance").at("y_m").get<double>(), 1.75, 1e-12);
        EXPECT_NEAR(run.at("tolerance").at("psi_deg").get<double>(), 0.75, 1e-12);
        const auto& e = run.at("error");
        ASSERT_TRUE(e.is_object());
        EXPECT_NEAR(
            e.at("x").get<double>(), run.at("final").at("x").get<double>() - berths[i].x_m, 1e-9);
        if (run.at("outcome") == "DOCKED") {
            EXPECT_LE(std::abs(e.at("psi_deg").get<double>()), 0.75);
        }
    }
    // A model of one berth misses most others: each failure is listed with its own start and
    // berth, both the seeds' draws and inside their boxes.
    const auto& failures = j.at("failures");
    EXPECT_GE(failures.size(), 1u);
    for (const auto& f : failures) {
        const auto i = f.at("run_id").get<std::size_t>() - 1;
        ASSERT_LT(i, 8u);
        EXPECT_NE(f.at("outcome"), "DOCKED");
        expect_in_default_start_box(f.at("initial"));
        expect_start(f.at("initial"), starts[i], i);
        EXPECT_NEAR(f.at("berth").at("x").get<double>(), berths[i].x_m, 1e-9) << i;
        EXPECT_NEAR(f.at("berth").at("y").get<double>(), berths[i].y_m, 1e-9) << i;
        EXPECT_NEAR(f.at("berth").at("psi_deg").get<double>(), berths[i].psi_rad / deg, 1e-9) << i;
    }
    const auto d = evaluate(
        {"--starts", "random:8:5", "--berths", "random", "--time-limit", "20", "--domain", "146"});
    const auto same_seed = sc::draw_berths(sc::berth_box{}, 8, 5);
    ASSERT_EQ(d.at("runs").size(), 8u);
    EXPECT_EQ(d.at("berths").at("seed"), 5);
    for (std::size_t i = 0; i < 8; ++i) {
        EXPECT_NEAR(d.at("runs")[i].at("berth").at("x").get<double>(), same_seed[i].x_m, 1e-9);
    }
}

// (e) The demonstrator flies to drawn berths as well: `harbour campaign --berths` sends berth i
// of the draw to run i, the log records each run's berth (what training reads), and the pilot
// docks them within the absolute box.
TEST_F(evaluate_cli, campaign_flies_the_pilot_to_the_drawn_berths_and_logs_them)
{
    const fs::path log = out_dir / ("berths-" + std::to_string(::getpid()) + ".db");
    std::error_code ec;
    const auto c
        = harbour({"campaign", "--conditions", "calm", "--starts", "random:4:5", "--berths",
            "random:3", "--vessels", "2", "--db", log.string(), "--quiet", "--domain", "147"});
    const auto runs = harbour({"runs", "--db", log.string(), "--json"}, 20);
    for (const char* ext : {"", "-wal", "-shm"}) {
        fs::remove(log.string() + ext, ec);
    }
    ASSERT_EQ(runs.status, 0) << describe(runs);
    const auto listed = json::parse(runs.out);
    const auto& arr = listed.is_array() ? listed : listed.at("runs");
    ASSERT_EQ(arr.size(), 4u) << describe(c);
    const auto berths = sc::draw_berths(sc::berth_box{}, 4, 3);
    std::size_t docked = 0;
    for (const auto& run : arr) {
        const auto i = run.at("run_id").get<std::size_t>() - 1;
        ASSERT_LT(i, 4u);
        const auto& g = run.at("goal");
        EXPECT_NEAR(g.at("x").get<double>(), berths[i].x_m, 1e-9) << run.dump();
        EXPECT_NEAR(g.at("y").get<double>(), berths[i].y_m, 1e-9) << run.dump();
        EXPECT_NEAR(g.at("psi_deg").get<double>(), berths[i].psi_rad / deg, 1e-9) << run.dump();
        EXPECT_EQ(run.at("commander"), "pilot");
        docked += run.at("outcome") == "DOCKED" ? 1 : 0;
    }
    // The demonstrator docks 197 of 200 such runs (docs/usage.md); all of these four.
    EXPECT_EQ(docked, 4u) << describe(c);
    EXPECT_EQ(c.status, 0) << describe(c);
    EXPECT_THAT(c.out, HasSubstr("berth_x"));
}

// (f) Bad flags and files: exit 2, one line on stderr naming the problem, nothing on stdout.
TEST_F(evaluate_cli, bad_input_is_exit_2_with_one_line)
{
    const std::string m = model.string();
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"evaluate", "--starts", "random:8"}, "--model"},
        {{"evaluate", "--model", m}, "--starts"},
        {{"evaluate", "--model", m, "--starts", "random:0"}, "--starts"},
        {{"evaluate", "--model", m, "--starts", "grid:8"}, "--starts"},
        {{"evaluate", "--model", m, "--starts", "random:8", "--berths", "fixed"}, "--berths"},
        {{"evaluate", "--model", m, "--starts", "random:8", "--vessels", "0"}, "--vessels"},
        {{"evaluate", "--model", m, "--starts", "random:8", "--condition", "storm"}, "--condition"},
        {{"evaluate", "--model", (dir / "no-such.json").string(), "--starts", "random:8"},
            "no-such.json"},
        {{"evaluate", "--model", m, "--starts", "random:8", "--frobnicate"}, "frobnicate"},
    };
    for (const auto& [args, names] : cases) {
        auto all = args;
        all.insert(all.end(), {"--domain", "148"});
        const auto r = harbour(all, 20);
        EXPECT_EQ(r.status, 2) << describe(r);
        EXPECT_EQ(lines(r.err).size(), 1u) << describe(r);
        EXPECT_THAT(r.err, HasSubstr(names)) << describe(r);
        EXPECT_TRUE(r.out.empty()) << describe(r);
    }
}

// (g) Runs that cannot finish (50 ms of wall time for a run of minutes of sim time) are not a
// measurement of the model: exit 1 with the reason, and the JSON still adds up.
TEST_F(evaluate_cli, runs_that_cannot_finish_are_a_runtime_failure_with_the_reason)
{
    const auto r = harbour({"evaluate", "--model", model.string(), "--starts", "random:8:5",
        "--run-timeout", "0.05", "--json", "--quiet", "--domain", "148"});
    EXPECT_EQ(r.status, 1) << describe(r);
    EXPECT_THAT(r.err, HasSubstr("harbour evaluate: "));
    EXPECT_THAT(r.err, HasSubstr("wall time"));
    const auto j = last_json(r);
    ASSERT_TRUE(j.is_object()) << describe(r);
    EXPECT_TRUE(j.at("error").is_string());
    EXPECT_EQ(j.at("docked").get<std::size_t>() + j.at("failures").size(), 8u);
    EXPECT_LT(j.at("flown").get<std::size_t>(), 8u);
}

} // namespace
