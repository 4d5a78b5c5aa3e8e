// A stalled reliable reader: the logger of a 13-heading calm campaign is stopped (SIGSTOP) for 25 s
// in the middle of a run, then resumed. The lockstep must either hold until it catches up, with
// every sample logged, or end the run ABORTED naming the logger — never a DOCKED run with
// missing samples, never "13 of 13 docked" over an incomplete log.

#include "complete_runs.hpp"
#include "harbour/logstore/reader.hpp"
#include "test_process.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <regex>
#include <string>

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using harbour::test::child_process;

TEST(stalled_logger, a_logger_stopped_for_25_s_mid_run_loses_nothing_and_mislabels_nothing)
{
    const fs::path dir
        = fs::temp_directory_path() / ("harbour-stalled-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string db = (dir / "stalled.db").string();
    child_process campaign({std::string(HARBOUR_BIN_DIR) + "/harbour", "campaign", "--conditions",
                               "calm", "--db", db, "--domain", "37", "--log-level", "info"},
        (dir / "campaign.log").string());
    ASSERT_TRUE(campaign.wait_output("logger pid ", 20s)) << campaign.output();
    std::smatch m;
    const std::string header = campaign.output();
    ASSERT_TRUE(std::regex_search(header, m, std::regex("logger pid ([0-9]+)"))) << header;
    const pid_t logger = static_cast<pid_t>(std::stol(m[1].str()));
    // In the middle of the campaign: run 4 has ended, run 5 is going on.
    ASSERT_TRUE(campaign.wait_output("run 4  calm", 30s)) << campaign.output();
    ASSERT_EQ(::kill(logger, SIGSTOP), 0);
    const auto stopped = std::chrono::steady_clock::now();
    // The plant notices and holds the run instead of timing it out or stepping past the logger.
    const auto held = campaign.wait_output("held at step", 10s);
    std::this_thread::sleep_until(stopped + 25s);
    ::kill(logger, SIGCONT);
    const auto status = campaign.wait_exit(120s);
    ASSERT_TRUE(status.has_value()) << campaign.output();
    const std::string out = campaign.output();

    const harbour::logstore::reader log(db);
    const auto runs = log.runs();
    std::size_t docked = 0, complete_docked = 0;
    for (const auto& r : runs) {
        SCOPED_TRACE("run " + std::to_string(r.run_id) + ": " + r.outcome.value_or("-") + " "
            + r.reason.value_or(""));
        // Every run has a verdict, and no DOCKED run is missing a sample.
        ASSERT_TRUE(r.complete.has_value());
        if (r.outcome.value_or("") == "DOCKED") {
            ++docked;
            EXPECT_TRUE(*r.complete) << r.complete_detail.value_or("");
            complete_docked += *r.complete ? 1 : 0;
            EXPECT_EQ(r.gaps, 0);
            const auto steps = log.steps(r.vessel_id, r.run_id);
            EXPECT_EQ(static_cast<std::int64_t>(steps.size()), r.steps.value_or(-2) + 1);
        } else {
            // The other way out: ABORTED, naming the logger.
            EXPECT_EQ(r.outcome.value_or(""), "ABORTED");
            EXPECT_NE(r.reason.value_or("").find("logger"), std::string::npos);
        }
    }
    EXPECT_EQ(runs.size(), 13u) << out;
    // What the campaign says agrees with the log.
    const bool all = complete_docked == 13;
    EXPECT_EQ(*status, all ? 0 : 1) << out;
    EXPECT_EQ(out.find("13 of 13 docked") != std::string::npos, docked == 13) << out;
    // This machine and configuration hold the lockstep: everything docked, complete.
    EXPECT_TRUE(held.has_value()) << out;
    EXPECT_TRUE(all) << out;
    harbour_test::expect_complete_docked_runs(db, 13);
    fs::remove_all(dir);
}
