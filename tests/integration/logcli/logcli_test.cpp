// `harbour runs` and `harbour export` as a user runs them: the real binary on a log written by
// logstore. Checks the JSON fields, the CSV header and rows, determinism, and bad inputs.

#include "cli_run.hpp"
#include "harbour/logstore/writer.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
namespace ls = harbour::logstore;

namespace {

using harbour::test::cli_result;
using harbour::test::slurp;

// Runs `harbour ARGS` (stderr folded into stdout when `merge`) and returns exit status and text.
cli_result harbour(const std::string& args, bool merge = false)
{
    return harbour::test::run_shell(
        std::string(HARBOUR_BIN_DIR) + "/harbour " + args + (merge ? " 2>&1" : " 2>/dev/null"));
}

class logcli_test : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir_ = fs::temp_directory_path()
            / ("harbour-logcli-" + std::to_string(::getpid()) + "-"
                + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        db_ = (dir_ / "log.db").string();
        ls::writer w(db_);
        // Run 1: calm, docked at state 3 (states 0..4, commands 0..3). Run 2: waves, timed out.
        ls::run_info r1;
        r1.run_id = 1;
        r1.vessel_id = "boat1";
        r1.condition = "calm";
        r1.psi0 = -std::numbers::pi / 4;
        r1.commander = "pilot";
        r1.mode = "lockstep";
        w.begin_run(r1);
        for (std::int64_t k = 0; k <= 4; ++k) {
            const double t = 0.1 * static_cast<double>(k);
            w.add_state(
                {1, k, t, 1.5 * t, -0.25 * t, -std::numbers::pi / 4 + 0.01 * k, 2.0, 0.1, 0.002});
            if (k <= 3) {
                w.add_command({1, k, t, k == 3 ? 0.0 : -0.1, k == 3 ? 0.0 : 600.0, "PILOT"});
            }
        }
        w.add_event({1, "DOCKED", 3, 0.3, 0, 0, 0, 0, 0, 0, "pilot", "inside tolerance"});

        ls::run_info r2 = r1;
        r2.run_id = 2;
        r2.condition = "waves";
        r2.x0 = 1.0;
        w.begin_run(r2);
        for (std::int64_t k = 0; k <= 2; ++k) {
            const double t = 0.1 * static_cast<double>(k);
            w.add_state({2, k, t, 1.0, 0, 0, 0, 0, 0});
            w.add_wave({2, k, t, 100.0 + k, -50.0, 12.5, 0, 0, 0});
            if (k < 2) {
                w.add_command({2, k, t, 0.05, 400.0, "PILOT"});
            }
        }
        w.add_event({2, "TIMEOUT", 2, 0.2, 0, 0, 0, 0, 0, 0, "plant", "time limit"});
    }
    void TearDown() override { fs::remove_all(dir_); }

    fs::path dir_;
    std::string db_;
};

TEST_F(logcli_test, runs_json_lists_every_run_with_the_contract_fields)
{
    const auto r = harbour("runs --db " + db_ + " --json");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.is_array());
    ASSERT_EQ(j.size(), 2u);
    EXPECT_EQ(j[0]["run_id"], 1);
    EXPECT_EQ(j[0]["condition"], "calm");
    EXPECT_NEAR(j[0]["initial"]["psi_deg"].get<double>(), -45.0, 1e-9);
    EXPECT_EQ(j[0]["initial"]["x"], 0.0);
    EXPECT_EQ(j[0]["commander"], "pilot");
    EXPECT_EQ(j[0]["outcome"], "DOCKED");
    EXPECT_NEAR(j[0]["time_s"].get<double>(), 0.3, 1e-12);
    EXPECT_EQ(j[1]["outcome"], "TIMEOUT");
    EXPECT_EQ(j[1]["condition"], "waves");
    EXPECT_EQ(j[1]["initial"]["x"], 1.0);
}

TEST_F(logcli_test, runs_table_has_one_line_per_run)
{
    const auto r = harbour("runs --db " + db_);
    ASSERT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("DOCKED"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("TIMEOUT"), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3); // header + 2 runs
}

TEST_F(logcli_test, export_writes_one_row_per_step_with_the_held_last_command)
{
    const auto csv = dir_ / "run1.csv";
    const auto r = harbour("export --db " + db_ + " --run 1 --csv " + csv.string());
    ASSERT_EQ(r.status, 0);
    std::istringstream in(slurp(csv));
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
        lines.push_back(line);
    }
    ASSERT_EQ(lines.size(), 6u); // header + states 0..4
    EXPECT_EQ(lines[0], "t,x,y,psi_deg,u,v,r_deg_s,rudder_deg,rpm");
    EXPECT_EQ(lines[1],
        "0.000,0.000000,0.000000,-45.000000,2.000000,0.100000,0.114592,"
        "-5.729578,600.000");
    // State 3 is answered by rpm 0; state 4 (no command) holds it.
    EXPECT_EQ(lines[4].substr(lines[4].rfind(',') + 1), "0.000");
    EXPECT_EQ(lines[5].substr(lines[5].rfind(',') + 1), "0.000");
    EXPECT_EQ(lines[5].substr(0, 6), "0.400,");
}

TEST_F(logcli_test, export_adds_wave_columns_when_the_run_has_waves)
{
    const auto r = harbour("export --db " + db_ + " --run 2 --csv -");
    ASSERT_EQ(r.status, 0);
    std::istringstream in(r.out);
    std::string header, row0;
    std::getline(in, header);
    std::getline(in, row0);
    EXPECT_EQ(header, "t,x,y,psi_deg,u,v,r_deg_s,rudder_deg,rpm,wave_x_n,wave_y_n,wave_n_nm");
    EXPECT_EQ(row0.substr(row0.size() - 30), "400.000,100.000,-50.000,12.500") << row0;
}

TEST_F(logcli_test, export_is_byte_identical_twice)
{
    const auto a = dir_ / "a.csv", b = dir_ / "b.csv";
    ASSERT_EQ(harbour("export --db " + db_ + " --run 1 --csv " + a.string()).status, 0);
    ASSERT_EQ(harbour("export --db " + db_ + " --run 1 --csv " + b.string()).status, 0);
    EXPECT_FALSE(slurp(a).empty());
    EXPECT_EQ(slurp(a), slurp(b));
}

TEST_F(logcli_test, bad_inputs_are_one_line_and_exit_2)
{
    {
        const auto r = harbour("export --db " + db_ + " --run 99 --csv -", true);
        EXPECT_EQ(r.status, 2);
        EXPECT_NE(r.out.find("no run 99"), std::string::npos) << r.out;
    }
    {
        const auto r = harbour("runs --db " + (dir_ / "missing.db").string(), true);
        EXPECT_EQ(r.status, 2);
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    }
    {
        const auto junk = dir_ / "junk.db";
        std::ofstream(junk) << "not a database at all, just text\n" << std::string(3000, 'x');
        const auto r = harbour("runs --db " + junk.string() + " --json", true);
        EXPECT_EQ(r.status, 2);
        EXPECT_NE(r.out.find("junk.db"), std::string::npos) << r.out;
    }
    {
        const auto r = harbour("runs --db " + db_ + " --frobnicate", true);
        EXPECT_EQ(r.status, 2);
    }
    {
        const auto r = harbour("export --db " + db_ + " --run 1", true);
        EXPECT_EQ(r.status, 2);
        EXPECT_NE(r.out.find("--csv"), std::string::npos) << r.out;
    }
}

} // namespace
