// Runs the real `harbour` executable: a run's CSV checked row by row against the library, the
// zero-order hold of a command schedule, the default and environment-chosen ship files, clamps
// reported, --help, and every bad input refused with one line on stderr and exit status 2.

#include "cli_run.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dynamics/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
constexpr double deg = std::numbers::pi / 180.0;

using harbour::test::cli_result;
using harbour::test::slurp;

// A scratch directory per test, removed at the end even when the test fails.
class SimulateCli : public ::testing::Test {
protected:
    void SetUp() override
    {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path()
            / ("harbour_simulate_cli_" + std::string(info->name()) + "_"
                + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    fs::path path(const std::string& name) const { return dir_ / name; }

    // Runs harbour with `args` (no shell: argv as given), capturing stdout/stderr into files;
    // `env` entries ("NAME=value") are added to the child's environment. The child is always
    // waited for, so no process outlives the test.
    cli_result run(const std::vector<std::string>& args, const std::vector<std::string>& env = {})
    {
        return harbour::test::run_argv(
            HARBOUR_BIN, args, path("stdout.txt"), path("stderr.txt"), env);
    }

    fs::path dir_;
};

std::vector<std::vector<double>> read_csv(const std::string& text, std::string& header)
{
    std::istringstream in(text);
    std::getline(in, header);
    std::vector<std::vector<double>> rows;
    std::string line;
    while (std::getline(in, line)) {
        std::vector<double> row;
        std::istringstream cells(line);
        std::string cell;
        while (std::getline(cells, cell, ',')) {
            row.push_back(std::stod(cell));
        }
        rows.push_back(row);
    }
    return rows;
}

const char* expected_header = "t,x,y,psi_deg,u,v,r_deg_s,rudder_deg,rpm";

// Compares a CSV row with a state and command at the CSV's 10 significant digits.
void expect_row(const std::vector<double>& row, double t, const harbour::dynamics::state& s,
    double rudder_deg, double rpm)
{
    ASSERT_EQ(row.size(), 9u);
    const auto near = [](double got, double want) {
        EXPECT_NEAR(got, want, 1e-9 * std::max(1.0, std::fabs(want))) << "at " << want;
    };
    near(row[0], t);
    near(row[1], s.x);
    near(row[2], s.y);
    near(row[3], s.psi / deg);
    near(row[4], s.u);
    near(row[5], s.v);
    near(row[6], s.r / deg);
    near(row[7], rudder_deg);
    near(row[8], rpm);
}

TEST_F(SimulateCli, ConstantCommandRunMatchesTheLibraryRowByRow)
{
    const auto r = run({"simulate", "--initial", "5,-3,30,1.0,0.1,2", "--rudder-deg", "20", "--rpm",
        "600", "--duration", "60", "--out", path("turn.csv")});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err, "");
    std::string header;
    const auto rows = read_csv(slurp(path("turn.csv")), header);
    EXPECT_EQ(header, expected_header);
    ASSERT_EQ(rows.size(), 601u); // t = 0, 0.1, ..., 60

    harbour::dynamics::plant_model model{harbour::config::load_ship_file(HARBOUR_TEST_SHIP_FILE)};
    harbour::dynamics::state s{5.0, -3.0, 30.0 * deg, 1.0, 0.1, 2.0 * deg};
    for (std::size_t k = 0; k < rows.size(); ++k) {
        expect_row(rows[k], 0.1 * static_cast<double>(k), s, 20.0, 600.0);
        s = model.step(s, {20.0 * deg, 600.0}, {}, 0.1, 10);
    }
    // Positive rudder turns the bow to port: the heading falls, the yaw rate nears −1.56 °/s.
    EXPECT_LT(rows.back()[3], 30.0 - 60.0);
    EXPECT_NEAR(rows.back()[6], -1.56, 0.03);
}

TEST_F(SimulateCli, CommandScheduleIsHeldUntilTheNextRow)
{
    std::ofstream(path("cmds.csv")) << "t,rudder_deg,rpm\n"
                                       "0,0,600\n"
                                       "\n"
                                       "# a comment line\n"
                                       "10,20,600\r\n"
                                       "20.05,-20,900\n"; // between two steps: applies at 20.1
    const auto r = run({"simulate", "--initial", "0,0,0", "--commands", path("cmds.csv"),
        "--duration", "30", "--dt", "0.05", "--substeps", "5", "--out", path("out.csv")});
    ASSERT_EQ(r.status, 0) << r.err;
    std::string header;
    const auto rows = read_csv(slurp(path("out.csv")), header);
    ASSERT_EQ(rows.size(), 601u);
    harbour::dynamics::plant_model model{harbour::config::load_ship_file(HARBOUR_TEST_SHIP_FILE)};
    harbour::dynamics::state s{};
    for (std::size_t k = 0; k < rows.size(); ++k) {
        const double t = 0.05 * static_cast<double>(k);
        const double rudder = k < 200 ? 0.0 : (k < 401 ? 20.0 : -20.0);
        const double rpm = k < 401 ? 600.0 : 900.0;
        expect_row(rows[k], t, s, rudder, rpm);
        s = model.step(s, {rudder * deg, rpm}, {}, 0.05, 5);
    }
}

TEST_F(SimulateCli, DefaultShipIsTheShippedFileAndTheEnvironmentCanOverrideIt)
{
    const auto base = run({"simulate", "--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "1200",
        "--duration", "20", "--out", path("default.csv")});
    ASSERT_EQ(base.status, 0) << base.err;
    const auto explicit_ship
        = run({"simulate", "--ship", HARBOUR_TEST_SHIP_FILE, "--initial", "0,0,0", "--rudder-deg",
            "0", "--rpm", "1200", "--duration", "20", "--out", path("explicit.csv")});
    ASSERT_EQ(explicit_ship.status, 0) << explicit_ship.err;
    EXPECT_EQ(slurp(path("default.csv")), slurp(path("explicit.csv")));

    // A share dir whose ship allows only 600 rpm: the 1200 rpm command is clamped and reported.
    fs::create_directories(path("share/ships"));
    std::string ship = slurp(HARBOUR_TEST_SHIP_FILE);
    const auto at = ship.find("rpm_max = 1200.0");
    ASSERT_NE(at, std::string::npos);
    ship.replace(at, 16, "rpm_max = 600.0");
    std::ofstream(path("share/ships/planing-9m45.toml")) << ship;
    const auto clamped = run({"simulate", "--initial", "0,0,0", "--rudder-deg", "0", "--rpm",
                                 "1200", "--duration", "20", "--out", path("clamped.csv")},
        {"HARBOUR_SHARE_DIR=" + path("share").string()});
    ASSERT_EQ(clamped.status, 0) << clamped.err;
    EXPECT_NE(clamped.err.find("clamped"), std::string::npos) << clamped.err;
    EXPECT_NE(clamped.err.find("200 of 200 steps (rpm)"), std::string::npos) << clamped.err;
    std::string header;
    const auto rows = read_csv(slurp(path("clamped.csv")), header);
    ASSERT_EQ(rows.size(), 201u);
    EXPECT_EQ(rows.back()[8], 600.0);
    const auto full = read_csv(slurp(path("default.csv")), header);
    EXPECT_LT(rows.back()[4], full.back()[4]); // slower than at 1200 rpm
}

TEST_F(SimulateCli, OutDashWritesStandardOutput)
{
    const auto r = run({"simulate", "--initial", "0,0,90", "--rudder-deg=-10", "--rpm", "300",
        "--duration", "1", "--out", "-"});
    ASSERT_EQ(r.status, 0) << r.err;
    std::string header;
    const auto rows = read_csv(r.out, header);
    EXPECT_EQ(header, expected_header);
    ASSERT_EQ(rows.size(), 11u);
    EXPECT_EQ(rows[0][3], 90.0);
    EXPECT_EQ(rows[0][7], -10.0);
}

TEST_F(SimulateCli, HelpExplainsEveryFlagWithItsUnit)
{
    const auto top = run({"--help"});
    EXPECT_EQ(top.status, 0);
    EXPECT_NE(top.out.find("simulate"), std::string::npos) << top.out;
    const auto r = run({"simulate", "--help"});
    ASSERT_EQ(r.status, 0);
    for (const char* needle : {"--ship", "--initial", "--commands", "--rudder-deg", "--rpm",
             "--duration", "--dt", "--substeps", "--out", "(deg", "(m/s", "(s,", "(rev/min",
             "deg/s", "t,rudder_deg,rpm", expected_header}) {
        EXPECT_NE(r.out.find(needle), std::string::npos) << "help lacks " << needle;
    }
}

struct bad_case {
    std::vector<std::string> args;
    std::string must_contain;
};

TEST_F(SimulateCli, BadInputIsOneLineAndExitStatus2)
{
    std::ofstream(path("noheader.csv")) << "0,0,600\n";
    std::ofstream(path("badcell.csv")) << "t,rudder_deg,rpm\n0,0,600\n5,nan,600\n";
    std::ofstream(path("late.csv")) << "t,rudder_deg,rpm\n1,0,600\n";
    std::ofstream(path("backwards.csv")) << "t,rudder_deg,rpm\n0,0,600\n5,0,600\n5,1,600\n";
    std::ofstream(path("empty.csv")) << "";
    std::ofstream(path("headeronly.csv")) << "t,rudder_deg,rpm\n";
    const std::string out = path("never.csv");
    const std::vector<std::string> ok_tail = {"--duration", "10", "--out", out};
    const auto with = [&](std::vector<std::string> head) {
        head.insert(head.begin(), "simulate");
        head.insert(head.end(), ok_tail.begin(), ok_tail.end());
        return head;
    };
    const std::vector<bad_case> cases = {
        {with({"--initial", "0,0", "--rudder-deg", "0", "--rpm", "600"}), "--initial"},
        {with({"--initial", "0,0,inf", "--rudder-deg", "0", "--rpm", "600"}), "--initial"},
        {with({"--initial", "0,0,0,1,2", "--rudder-deg", "0", "--rpm", "600"}), "--initial"},
        {with({"--rudder-deg", "0", "--rpm", "600"}), "--initial"},
        {with({"--initial", "0,0,0", "--rudder-deg", "abc", "--rpm", "600"}), "--rudder-deg"},
        {with({"--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "nan"}), "--rpm"},
        {with({"--initial", "0,0,0", "--rudder-deg", "0"}), "--rpm"},
        {with({"--initial", "0,0,0"}), "--commands"},
        {with({"--initial", "0,0,0", "--commands", path("late.csv"), "--rpm", "3"}), "exclude"},
        {with({"--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "6", "--dt", "0"}), "--dt"},
        {with({"--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "6", "--dt", "0.3"}),
            "--duration"},
        {with({"--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "6", "--substeps", "-1"}),
            "--substeps"},
        {with({"--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "6", "--frobnicate"}),
            "frobnicate"},
        {with({"--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "6", "stray"}), "stray"},
        {with({"--initial", "0,0,0", "--commands", path("missing.csv")}), "missing.csv"},
        {with({"--initial", "0,0,0", "--commands", path("noheader.csv")}), "noheader.csv:1"},
        {with({"--initial", "0,0,0", "--commands", path("badcell.csv")}),
            "badcell.csv:3: rudder_deg"},
        {with({"--initial", "0,0,0", "--commands", path("late.csv")}), "late.csv:2: t"},
        {with({"--initial", "0,0,0", "--commands", path("backwards.csv")}), "backwards.csv:4: t"},
        {with({"--initial", "0,0,0", "--commands", path("empty.csv")}), "empty.csv"},
        {with({"--initial", "0,0,0", "--commands", path("headeronly.csv")}), "headeronly.csv"},
        {with({"--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "6", "--ship",
             path("nope.toml")}),
            "nope.toml"},
        {{"simulate", "--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "6", "--duration", "10",
             "--out", path("no/such/dir/x.csv")},
            "--out"},
        {{"simulate", "--initial", "0,0,0", "--rudder-deg", "0", "--rpm", "6", "--duration", "10"},
            "--out"},
    };
    for (const auto& c : cases) {
        std::string joined;
        for (const auto& a : c.args) {
            joined += a + " ";
        }
        const auto r = run(c.args);
        EXPECT_EQ(r.status, 2) << joined;
        EXPECT_EQ(r.out, "") << joined;
        EXPECT_EQ(r.err.rfind("harbour simulate: ", 0), 0u) << joined << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << joined << "\n" << r.err;
        EXPECT_NE(r.err.find(c.must_contain), std::string::npos) << joined << "\n" << r.err;
        EXPECT_FALSE(fs::exists(out)) << "output written despite bad input: " << joined;
    }
}

TEST_F(SimulateCli, BadShipFilesNameFileLineAndKey)
{
    const std::string good = slurp(HARBOUR_TEST_SHIP_FILE);
    struct edit {
        std::string from, to, key;
    };
    const std::vector<edit> edits = {
        {"xvr = 4.69e-2", "", "hull.xvr"}, // missing key
        {"length_m = 9.45", "length_m = \"long\"", "ship.length_m"}, // wrong type
        {"displacement_m3 = 5.172", "displacement_m3 = -5.172", "ship.displacement_m3"}, // mass
        {"rpm_max = 1200.0", "rpm_max = 1200.0\nrpm_mux = 3", "limits.rpm_mux"}, // unknown key
    };
    for (const auto& e : edits) {
        std::string text = good;
        const auto at = text.find(e.from);
        ASSERT_NE(at, std::string::npos) << e.from;
        text.replace(at, e.from.size(), e.to);
        const fs::path ship = path("bad.toml");
        std::ofstream(ship) << text;
        const auto r = run({"simulate", "--ship", ship, "--initial", "0,0,0", "--rudder-deg", "0",
            "--rpm", "600", "--duration", "1", "--out", path("x.csv")});
        EXPECT_EQ(r.status, 2) << e.key << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        // "harbour simulate: FILE:LINE: KEY: problem", with the line the key is (or belongs) on.
        const std::string prefix = "harbour simulate: " + ship.string() + ":";
        ASSERT_EQ(r.err.rfind(prefix, 0), 0u) << r.err;
        const int line = std::atoi(r.err.c_str() + prefix.size());
        EXPECT_GT(line, 0) << r.err;
        EXPECT_NE(r.err.find(": " + e.key + ": "), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(path("x.csv")));
    }
}

} // namespace
