// `harbour runs` and `harbour export` as a user runs them: the real binary on a log written by
// logstore. Checks the JSON fields, the CSV header and rows, determinism, runs of several vessels
// with the same ids, the completeness verdict, a version-1 log, and bad inputs.

#include "cli_run.hpp"
#include "harbour/logstore/schema.hpp"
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

// Run 1: calm, docked at state 3 (states 0..4, commands 0..3). Run 2: waves, timed out.
void write_fixture_runs(ls::writer& w, const std::string& vessel)
{
    ls::run_info r1;
    r1.run_id = 1;
    r1.vessel_id = vessel;
    r1.condition = "calm";
    r1.psi0 = -std::numbers::pi / 4;
    r1.commander = "pilot";
    r1.mode = "lockstep";
    w.begin_run(r1);
    for (std::int64_t k = 0; k <= 4; ++k) {
        const double t = 0.1 * static_cast<double>(k);
        w.add_state(
            {1, k, t, 1.5 * t, -0.25 * t, -std::numbers::pi / 4 + 0.01 * k, 2.0, 0.1, 0.002},
            vessel);
        if (k <= 3) {
            w.add_command({1, k, t, k == 3 ? 0.0 : -0.1, k == 3 ? 0.0 : 600.0, "PILOT"}, vessel);
        }
    }
    w.add_event({1, "DOCKED", 3, 0.3, 0, 0, 0, 0, 0, 0, "pilot", "inside tolerance"}, vessel);

    ls::run_info r2 = r1;
    r2.run_id = 2;
    r2.condition = "waves";
    r2.x0 = 1.0;
    w.begin_run(r2);
    for (std::int64_t k = 0; k <= 2; ++k) {
        const double t = 0.1 * static_cast<double>(k);
        w.add_state({2, k, t, 1.0, 0, 0, 0, 0, 0}, vessel);
        w.add_wave({2, k, t, 100.0 + k, -50.0, 12.5, 0, 0, 0}, vessel);
        if (k < 2) {
            w.add_command({2, k, t, 0.05, 400.0, "PILOT"}, vessel);
        }
    }
    w.add_event({2, "TIMEOUT", 2, 0.2, 0, 0, 0, 0, 0, 0, "plant", "time limit"}, vessel);
}

void write_fixture(const std::string& db, const std::string& vessel)
{
    ls::writer w(db);
    write_fixture_runs(w, vessel);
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
        write_fixture(db_, "boat1");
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

TEST_F(logcli_test, runs_show_whether_each_log_is_complete)
{
    const auto db = (dir_ / "verdicts.db").string();
    {
        ls::writer w(db);
        write_fixture_runs(w, "boat1");
        ASSERT_TRUE(w.finish_run("boat1", 1, false)); // complete: states 0..4, commands 0..3
        // Run 3: ended by the pilot at state 5, but states 3 and 6 never arrived.
        ls::run_info r3;
        r3.run_id = 3;
        r3.vessel_id = "boat1";
        r3.condition = "calm";
        w.begin_run(r3);
        for (std::int64_t k = 0; k <= 5; ++k) {
            if (k != 3) {
                w.add_state({3, k, 0.1 * static_cast<double>(k), 0, 0, 0, 0, 0, 0}, "boat1");
            }
            w.add_command({3, k, 0.1 * static_cast<double>(k), 0, 0, "PILOT"}, "boat1");
        }
        w.add_event({3, "DOCKED", 5, 0.5, 0, 0, 0, 0, 0, 0, "pilot", ""}, "boat1");
        ASSERT_TRUE(w.finish_run("boat1", 3, true));
        // Run 2 is left undecided.
    }
    const auto r = harbour("runs --db " + db + " --json");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::ordered_json::parse(r.out);
    ASSERT_EQ(j.size(), 3u);
    EXPECT_EQ(j[0]["complete"], true);
    EXPECT_TRUE(j[0]["complete_detail"].is_null());
    EXPECT_TRUE(j[1]["complete"].is_null());
    EXPECT_TRUE(j[1]["complete_detail"].is_null());
    EXPECT_EQ(j[2]["complete"], false);
    EXPECT_EQ(j[2]["complete_detail"], "states 3, 6 missing (of 0..6)");
    // Every field of before, in its order, then the new ones (source: schema version 3).
    std::vector<std::string> keys;
    for (const auto& [key, value] : j[0].items()) {
        keys.push_back(key);
    }
    EXPECT_EQ(keys,
        (std::vector<std::string>{"run_id", "vessel_id", "condition", "initial", "goal",
            "commander", "mode", "seed", "dt", "substeps", "outcome", "time_s", "steps", "reason",
            "origin", "gaps", "complete", "complete_detail", "source"}));
    EXPECT_TRUE(j[0]["source"].is_null()); // states written without their source

    const auto table = harbour("runs --db " + db);
    ASSERT_EQ(table.status, 0);
    std::istringstream in(table.out);
    std::vector<std::string> rows;
    for (std::string line; std::getline(in, line);) {
        rows.push_back(line);
    }
    ASSERT_EQ(rows.size(), 4u);
    // The completeness column, then the source column last.
    auto words = [](const std::string& line) {
        std::istringstream w(line);
        std::vector<std::string> out;
        for (std::string word; w >> word;) {
            out.push_back(word);
        }
        return out;
    };
    auto from_end = [&](const std::string& line, std::size_t i) {
        const auto w = words(line);
        return w.size() > i ? w[w.size() - 1 - i] : std::string();
    };
    EXPECT_EQ(from_end(rows[0], 1), "complete");
    EXPECT_EQ(from_end(rows[1], 1), "yes");
    EXPECT_EQ(from_end(rows[2], 1), "-");
    EXPECT_EQ(from_end(rows[3], 1), "no");
    EXPECT_EQ(from_end(rows[0], 0), "source");
    EXPECT_EQ(from_end(rows[1], 0), "-");
}

TEST_F(logcli_test, export_needs_the_vessel_only_when_a_run_id_is_shared)
{
    const auto shared = (dir_ / "shared.db").string();
    {
        ls::writer w(shared);
        // boat2 logs the fixture's runs; boat1 has other data under run id 1.
        write_fixture_runs(w, "boat2");
        ls::run_info other;
        other.run_id = 1;
        other.vessel_id = "boat1";
        other.condition = "calm";
        w.begin_run(other);
        for (std::int64_t k = 0; k <= 7; ++k) {
            w.add_state({1, k, 0.1 * static_cast<double>(k), 9, 9, 0, 0, 0, 0}, "boat1");
        }
    }
    {
        const auto r = harbour("export --db " + shared + " --run 1 --csv -", true);
        EXPECT_EQ(r.status, 2);
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
        EXPECT_NE(r.out.find("run 1 exists for vessels boat1, boat2"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("--vessel"), std::string::npos) << r.out;
    }
    {
        const auto r = harbour("export --db " + shared + " --run 1 --vessel boat3 --csv -", true);
        EXPECT_EQ(r.status, 2);
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
        EXPECT_NE(r.out.find("no run 1 of vessel 'boat3'"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("boat1, boat2"), std::string::npos) << r.out;
    }
    // The same run data gives the same bytes, whichever vessel logged it next to whom.
    for (const char* run : {"1", "2"}) {
        const auto alone = dir_ / (std::string("alone") + run + ".csv");
        const auto picked = dir_ / (std::string("picked") + run + ".csv");
        ASSERT_EQ(
            harbour("export --db " + db_ + " --run " + run + " --csv " + alone.string()).status, 0);
        ASSERT_EQ(harbour("export --db " + shared + " --run " + run + " --vessel boat2 --csv "
                      + picked.string())
                      .status,
            0);
        EXPECT_FALSE(slurp(alone).empty());
        EXPECT_EQ(slurp(alone), slurp(picked)) << "run " << run;
    }
    // Run 2 is boat2's alone: no --vessel needed.
    EXPECT_EQ(harbour("export --db " + shared + " --run 2 --csv -").status, 0);
    const auto boat1 = harbour("export --db " + shared + " --run 1 --vessel boat1 --csv -");
    ASSERT_EQ(boat1.status, 0);
    EXPECT_EQ(std::count(boat1.out.begin(), boat1.out.end(), '\n'), 1 + 8);
}

TEST_F(logcli_test, a_version_1_log_is_listed_and_exported)
{
    // The fixture's runs, exported from the current schema; then the same rows in a file as a
    // version-1 logger wrote it.
    const auto current = dir_ / "current.csv";
    ASSERT_EQ(harbour("export --db " + db_ + " --run 2 --csv " + current.string()).status, 0);
    const auto v1 = (dir_ / "v1.db").string();
    {
        ls::database d(v1, ls::open_mode::read_write_create);
        d.exec(ls::schema_v1_sql);
        d.exec("PRAGMA user_version = 1");
        d.exec("ATTACH DATABASE '" + db_ + "' AS v2");
        d.exec("INSERT INTO runs (run_id, vessel_id, condition, x0, y0, psi0, u0, v0, r0, "
               "commander, mode, seed, dt, substeps, wave_json, outcome, time_s, steps, reason, "
               "gaps, warp, time_limit_s, origin) SELECT run_id, vessel_id, condition, x0, y0, "
               "psi0, u0, v0, r0, commander, mode, seed, dt, substeps, wave_json, outcome, "
               "time_s, steps, reason, gaps, warp, time_limit_s, origin FROM v2.runs");
        d.exec("INSERT INTO states SELECT run_id, step, t, x, y, psi, u, v, r FROM v2.states");
        d.exec("INSERT INTO commands SELECT run_id, step, t, rudder, rpm, source "
               "FROM v2.commands");
        d.exec("INSERT INTO wave_forces SELECT run_id, step, t, x_n, y_n, n_nm, eta_surge_m, "
               "eta_sway_m, eta_yaw_rad FROM v2.wave_forces");
        d.exec("INSERT INTO events SELECT run_id, kind, step, t, x, y, psi, u, v, r, origin, "
               "reason FROM v2.events ORDER BY rowid");
        d.exec("DETACH DATABASE v2");
    }
    const auto r = harbour("runs --db " + v1 + " --json");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j.size(), 2u);
    EXPECT_EQ(j[1]["outcome"], "TIMEOUT");
    EXPECT_TRUE(j[1]["complete"].is_null()); // version 1 never decided
    const auto old = dir_ / "old.csv";
    ASSERT_EQ(harbour("export --db " + v1 + " --run 2 --csv " + old.string()).status, 0);
    EXPECT_EQ(slurp(old), slurp(current));
}

} // namespace
