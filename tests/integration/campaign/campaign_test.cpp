// `harbour campaign` as a user runs it, with real plant, pilot and logger processes on loopback
// (domains 80–89): a small campaign docks with complete logs; two campaigns export byte-identical
// CSV; a pilot killed mid-run is reported ABORTED and the campaign exits non-zero, no hang.
// Every child is started through libs/launch, so it is reaped even when an assertion fails.

#include "cli_run.hpp"
#include "complete_runs.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/logstore/reader.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <numbers>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
namespace hl = harbour::launch;
namespace ls = harbour::logstore;
using namespace std::chrono_literals;

namespace {

const std::string bin_dir = HARBOUR_BIN_DIR;
using harbour::test::slurp;

// A child whose output lines are kept for the assertions.
class recorded {
public:
    recorded(const std::string& name, std::vector<std::string> args)
        : proc_({name, bin_dir + "/harbour", std::move(args), {}},
            [this](const std::string&, bool, const std::string& line) {
                std::lock_guard lock(m_);
                lines_.push_back(line);
            })
    {
    }
    hl::process& proc() { return proc_; }
    std::string text()
    {
        std::lock_guard lock(m_);
        std::string all;
        for (const auto& l : lines_) {
            all += l + "\n";
        }
        return all;
    }
    // The first line matching `re`, waiting up to `timeout` for it.
    std::optional<std::smatch> wait_line(const std::regex& re, std::chrono::milliseconds timeout)
    {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            {
                std::lock_guard lock(m_);
                for (const auto& l : lines_) {
                    std::smatch m;
                    if (std::regex_search(l, m, re)) {
                        keep_ = l; // smatch refers into the string: keep a stable copy
                        std::smatch stable;
                        std::regex_search(keep_, stable, re);
                        return stable;
                    }
                }
            }
            if (std::chrono::steady_clock::now() >= deadline) {
                return std::nullopt;
            }
            std::this_thread::sleep_for(5ms);
        }
    }

private:
    std::mutex m_;
    std::vector<std::string> lines_;
    std::string keep_;
    hl::process proc_; // last: destroyed (stopped, reaped, reader joined) first
};

class campaign_test : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir_ = fs::temp_directory_path()
            / ("harbour-campaign-" + std::to_string(::getpid()) + "-"
                + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string path(const std::string& name) const { return (dir_ / name).string(); }

    fs::path dir_;
};

TEST_F(campaign_test, a_small_calm_campaign_docks_every_heading_with_complete_logs)
{
    const auto db = path("small.db");
    recorded c("campaign",
        {"campaign", "--conditions", "calm", "--headings", "-30:30:30", "--db", db, "--domain",
            "80", "--quiet"});
    const auto st = c.proc().wait_for(60s);
    ASSERT_TRUE(st.has_value()) << "campaign still running after 60 s\n" << c.text();
    EXPECT_TRUE(st->success()) << st->describe() << "\n" << c.text();
    const auto out = c.text();
    EXPECT_NE(out.find("3 of 3 docked"), std::string::npos) << out;
    EXPECT_NE(out.find("heading   -30.0°: DOCKED"), std::string::npos) << out;
    harbour_test::expect_complete_docked_runs(db, 3);
    // Headings as asked, from (0, 0), in run order.
    const ls::reader log(db);
    const auto runs = log.runs();
    ASSERT_EQ(runs.size(), 3u);
    EXPECT_NEAR(runs[0].psi0, -30.0 * std::numbers::pi / 180.0, 1e-12);
    EXPECT_NEAR(runs[2].psi0, 30.0 * std::numbers::pi / 180.0, 1e-12);
    EXPECT_EQ(runs[1].x0, 0.0);
    EXPECT_EQ(runs[1].commander, "pilot");
    EXPECT_EQ(runs[1].mode, "lockstep");
    EXPECT_DOUBLE_EQ(runs[1].goal_x.value_or(0), 75.0);

    // A second campaign into the same log continues the run ids.
    recorded again("campaign",
        {"campaign", "--conditions", "calm", "--headings", "0", "--db", db, "--domain", "80",
            "--quiet"});
    const auto st2 = again.proc().wait_for(60s);
    ASSERT_TRUE(st2.has_value());
    EXPECT_TRUE(st2->success()) << again.text();
    EXPECT_EQ(ls::reader(db).max_run_id(), 4);
}

TEST_F(campaign_test, two_identical_campaigns_export_byte_identical_csv)
{
    std::vector<std::string> dbs = {path("a.db"), path("b.db")};
    for (std::size_t i = 0; i < dbs.size(); ++i) {
        recorded c("campaign",
            {"campaign", "--conditions", "calm", "--headings", "-75,10,60", "--db", dbs[i],
                "--domain", std::to_string(81 + i), "--quiet"});
        const auto st = c.proc().wait_for(60s);
        ASSERT_TRUE(st.has_value()) << c.text();
        ASSERT_TRUE(st->success()) << c.text();
    }
    for (int run = 1; run <= 3; ++run) {
        std::vector<std::string> csv;
        for (std::size_t i = 0; i < dbs.size(); ++i) {
            const auto out = path("run" + std::to_string(run) + "_" + std::to_string(i) + ".csv");
            recorded e(
                "export", {"export", "--db", dbs[i], "--run", std::to_string(run), "--csv", out});
            ASSERT_TRUE(e.proc().wait().success()) << e.text();
            csv.push_back(slurp(out));
        }
        EXPECT_GT(csv[0].size(), 50'000u); // > 1000 rows of a real run
        EXPECT_EQ(csv[0].rfind("t,x,y,psi_deg,u,v,r_deg_s,rudder_deg,rpm\n", 0), 0u);
        EXPECT_TRUE(csv[0] == csv[1]) << "run " << run << " differs between campaigns";
    }
}

TEST_F(campaign_test, a_pilot_killed_mid_run_is_reported_aborted_without_a_hang)
{
    const auto db = path("killed.db");
    recorded c("campaign",
        {"campaign", "--conditions", "calm", "--headings", "-90:90:15", "--db", db, "--domain",
            "84", "--step-timeout", "1", "--log-level", "warn"});
    const auto pids = c.wait_line(std::regex("pilot pid ([0-9]+)"), 20s);
    ASSERT_TRUE(pids.has_value()) << c.text();
    const pid_t pilot = static_cast<pid_t>(std::stol((*pids)[1].str()));
    // Kill it while a run is going: right after the first run's progress line.
    ASSERT_TRUE(c.wait_line(std::regex("^run 1 "), 30s).has_value()) << c.text();
    ASSERT_EQ(::kill(pilot, SIGKILL), 0);
    const auto killed = std::chrono::steady_clock::now();

    const auto st = c.proc().wait_for(30s);
    ASSERT_TRUE(st.has_value()) << "campaign hung after the pilot died\n" << c.text();
    const double after_s
        = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
    std::printf("campaign exited %.2f s after SIGKILL of the pilot\n", after_s);
    EXPECT_TRUE(st->exited);
    EXPECT_EQ(st->code, 1) << c.text();
    const auto out = c.text();
    EXPECT_NE(out.find("ABORTED"), std::string::npos) << out;
    EXPECT_NE(out.find("pilot"), std::string::npos) << out;
    EXPECT_NE(out.find("campaign stopped early"), std::string::npos) << out;
    EXPECT_LT(after_s, 15.0) << out;

    // The log holds the aborted run with the plant's reason, and the runs before it intact.
    const ls::reader log(db);
    EXPECT_EQ(log.integrity_check(), "ok");
    const auto runs = log.runs();
    ASSERT_GE(runs.size(), 2u);
    EXPECT_EQ(runs[0].outcome.value_or(""), "DOCKED");
    bool aborted = false;
    for (const auto& r : runs) {
        if (r.outcome.value_or("") == "ABORTED") {
            aborted = true;
            EXPECT_NE(r.reason.value_or("").find("pilot"), std::string::npos)
                << r.reason.value_or("");
            EXPECT_EQ(r.gaps, 0);
        }
    }
    if (!aborted) {
        // On a loaded machine the kill can land between two runs: the next run then never
        // began, and the campaign, which saw the pilot exit, aborted it itself, naming it.
        EXPECT_NE(
            out.find("ABORTED (campaign: pilot (killed by SIGKILL) exited)"), std::string::npos)
            << out;
    }
}

TEST_F(campaign_test, runs_spread_over_vessels_log_the_same_as_on_one)
{
    // The same six runs on one vessel and spread over three vessels in parallel.
    const std::vector<std::string> dbs = {path("one.db"), path("three.db")};
    const std::vector<std::string> vessels = {"1", "3"};
    std::string three_out;
    for (std::size_t i = 0; i < dbs.size(); ++i) {
        recorded c("campaign",
            {"campaign", "--conditions", "calm", "--headings", "-75:75:30", "--db", dbs[i],
                "--domain", std::to_string(85 + i), "--vessels", vessels[i], "--quiet"});
        const auto st = c.proc().wait_for(90s);
        ASSERT_TRUE(st.has_value()) << c.text();
        ASSERT_TRUE(st->success()) << c.text();
        if (i == 1) {
            three_out = c.text();
        }
    }
    EXPECT_NE(three_out.find("6 of 6 docked"), std::string::npos) << three_out;
    EXPECT_NE(three_out.find("3 vessels"), std::string::npos) << three_out;
    // Every vessel ran runs, every run is logged complete, and each run's export is the same
    // bytes whatever vessel it ran on.
    const ls::reader three(dbs[1]);
    std::set<std::string> seen;
    for (const auto& r : three.runs()) {
        seen.insert(r.vessel_id);
        EXPECT_EQ(r.complete, std::optional<bool>(true)) << "run " << r.run_id;
    }
    EXPECT_EQ(seen, (std::set<std::string>{"boat1", "boat2", "boat3"}));
    for (int run = 1; run <= 6; ++run) {
        std::vector<std::string> csv;
        for (std::size_t i = 0; i < dbs.size(); ++i) {
            const auto out
                = path(std::string("v") + std::to_string(run) + "_" + std::to_string(i) + ".csv");
            recorded e(
                "export", {"export", "--db", dbs[i], "--run", std::to_string(run), "--csv", out});
            ASSERT_TRUE(e.proc().wait().success()) << e.text();
            csv.push_back(slurp(out));
        }
        EXPECT_GT(csv[0].size(), 50'000u);
        EXPECT_TRUE(csv[0] == csv[1]) << "run " << run << " differs between 1 and 3 vessels";
    }
    // `harbour runs` names the vessel of every run.
    recorded runs("runs", {"runs", "--db", dbs[1]});
    ASSERT_TRUE(runs.proc().wait().success());
    const auto table = runs.text();
    for (const char* v : {"boat1", "boat2", "boat3"}) {
        EXPECT_NE(table.find(v), std::string::npos) << table;
    }
}

TEST_F(campaign_test, random_starts_are_drawn_from_the_box_the_same_for_the_same_seed)
{
    std::vector<std::string> dbs = {path("r1.db"), path("r2.db")};
    for (std::size_t i = 0; i < dbs.size(); ++i) {
        recorded c("campaign",
            {"campaign", "--conditions", "calm", "--starts", "random:4:7", "--db", dbs[i],
                "--domain", std::to_string(87 + i), "--vessels", "2", "--quiet"});
        const auto st = c.proc().wait_for(90s);
        ASSERT_TRUE(st.has_value()) << c.text();
        EXPECT_NE(c.text().find("from ("), std::string::npos) << c.text();
        // A run that does not dock from a random start is a result, not an error; the log
        // must be complete either way.
        EXPECT_EQ(c.text().find("INCOMPLETE"), std::string::npos) << c.text();
    }
    const ls::reader a(dbs[0]), b(dbs[1]);
    const auto ra = a.runs(), rb = b.runs();
    ASSERT_EQ(ra.size(), 4u);
    ASSERT_EQ(rb.size(), 4u);
    std::set<double> headings;
    for (std::size_t i = 0; i < ra.size(); ++i) {
        SCOPED_TRACE("run " + std::to_string(ra[i].run_id));
        // The default box: x, y in [-10, 10] m, psi in [-90, 90] deg, at rest.
        EXPECT_LE(std::abs(ra[i].x0), 10.0);
        EXPECT_LE(std::abs(ra[i].y0), 10.0);
        EXPECT_LE(std::abs(ra[i].psi0), std::numbers::pi / 2.0);
        EXPECT_EQ(ra[i].u0, 0.0);
        headings.insert(ra[i].psi0);
        // Same seed, same starts, same results.
        EXPECT_EQ(ra[i].x0, rb[i].x0);
        EXPECT_EQ(ra[i].psi0, rb[i].psi0);
        EXPECT_EQ(ra[i].outcome, rb[i].outcome);
        EXPECT_EQ(ra[i].steps, rb[i].steps);
        EXPECT_EQ(ra[i].complete, std::optional<bool>(true));
    }
    EXPECT_EQ(headings.size(), 4u) << "four different starts";
    // --starts and --headings together, or a bad spec: one line, exit 2.
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"campaign", "--db", path("x.db"), "--starts", "random:4", "--headings", "0"},
             {"campaign", "--db", path("x.db"), "--starts", "random:0"},
             {"campaign", "--db", path("x.db"), "--vessels", "0"},
         }) {
        recorded c("campaign", args);
        const auto st = c.proc().wait_for(10s);
        ASSERT_TRUE(st.has_value());
        const auto out = c.text();
        EXPECT_EQ(st->code, 2) << out;
        EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    }
}

TEST_F(campaign_test, bad_flags_are_one_line_and_exit_2)
{
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"campaign", "--headings", "-90:90:15"},
             {"campaign", "--db", path("x.db"), "--headings", "10:-10:5"},
             {"campaign", "--db", path("x.db"), "--mode", "warp-speed"},
             {"campaign", "--db", path("x.db"), "--conditions", "storm"},
             {"campaign", "--db", path("x.db"), "--domain", "999"},
         }) {
        recorded c("campaign", args);
        const auto st = c.proc().wait_for(10s);
        ASSERT_TRUE(st.has_value());
        const auto out = c.text();
        EXPECT_EQ(st->code, 2) << out;
        EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    }
    EXPECT_FALSE(fs::exists(path("x.db"))); // nothing started, nothing written
    // A damaged log is refused before any child starts.
    std::ofstream(path("junk.db")) << std::string(4096, 'j');
    recorded c("campaign", {"campaign", "--db", path("junk.db"), "--headings", "0"});
    const auto st = c.proc().wait_for(10s);
    ASSERT_TRUE(st.has_value());
    EXPECT_EQ(st->code, 2) << c.text();
    EXPECT_NE(c.text().find("junk.db"), std::string::npos) << c.text();
}

} // namespace
