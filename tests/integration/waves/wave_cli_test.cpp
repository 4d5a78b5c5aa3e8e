// The waves parts of the `harbour` CLI as a user runs them: `harbour wave-table` writes a table
// the table model reads back as the regular model, `harbour speed-cut` shows the faster speed
// loss in waves, and `harbour campaign --conditions waves` (domain 56) docks with the provider as
// its own process, logs wave forces that `harbour export` writes as columns; bad input exits 2.

#include "cli_run.hpp"
#include "harbour/waves/models.hpp"
#include "test_process.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
namespace waves = harbour::waves;
using harbour::test::child_process;
using namespace std::chrono_literals;

namespace {

constexpr double deg = std::numbers::pi / 180.0;

using harbour::test::cli_result;

std::string out_dir()
{
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path d = fs::path(HARBOUR_TEST_OUT_DIR) / (std::string("cli_") + info->name());
    fs::remove_all(d);
    fs::create_directories(d);
    return d.string();
}

cli_result harbour_cli(const std::vector<std::string>& args, const std::string& dir,
    std::chrono::milliseconds timeout = 120s)
{
    std::vector<std::string> argv{HARBOUR_CLI_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    child_process p(argv, dir + "/" + args.front() + ".log");
    const auto status = p.wait_exit(timeout);
    cli_result r;
    r.status = status.value_or(-1);
    r.out = p.output(); // stdout and stderr, merged
    return r;
}

TEST(wave_cli, wave_table_writes_what_the_table_model_reads_back_as_the_regular_model)
{
    const auto dir = out_dir();
    const auto csv = dir + "/box.csv";
    const auto r = harbour_cli({"wave-table", "--out", csv, "--beta-step-deg", "10", "--lambda-min",
                                   "0.4", "--lambda-max", "0.6", "--lambda-step", "0.1"},
        dir);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("wrote 108 rows (36 angles x 3 wavelengths)"), std::string::npos) << r.out;
    waves::wave_params p;
    p.model = "table";
    p.table_path = csv;
    const auto table = waves::make_wave_model(p);
    const waves::regular_waves regular(p, {});
    for (int i = 0; i < 36; ++i) {
        const waves::ship_pose pose{2.0 * i, -1.0 * i, p.direction_rad - 10.0 * i * deg};
        const auto t
            = harbour::common::sim_time(harbour::common::sim_duration::from_seconds(0.3 * i));
        const auto a = table->evaluate(pose, {1, 0, 0}, t),
                   b = regular.evaluate(pose, {1, 0, 0}, t);
        EXPECT_NEAR(a.first_order.x_n, b.first_order.x_n, 1e-6);
        EXPECT_NEAR(a.first_order.y_n, b.first_order.y_n, 1e-6);
        EXPECT_NEAR(a.first_order.n_nm, b.first_order.n_nm, 1e-5);
        EXPECT_NEAR(a.mean.x_n, b.mean.x_n, 1e-6);
    }
}

TEST(wave_cli, bad_flags_exit_2_with_one_line)
{
    const auto dir = out_dir();
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"wave-table"},
             {"wave-table", "--out", dir + "/x.csv", "--reflection", "nan"},
             {"wave-table", "--out", dir + "/x.csv", "--beta-step-deg", "7"},
             {"wave-table", "--out", "/nonexistent/dir/x.csv"},
             {"speed-cut", "--out", dir + "/s.csv", "--rpm", "-5"},
             {"speed-cut", "--out", dir + "/s.csv", "--scenario", "/nonexistent.toml"},
             {"campaign", "--db", dir + "/c.db", "--conditions", "storm"},
             {"campaign", "--db", dir + "/c.db", "--scenario", dir + "/missing.toml"},
         }) {
        const auto r = harbour_cli(args, dir, 20s);
        EXPECT_EQ(r.status, 2) << args[0] << " " << args.back() << ": " << r.out;
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
        EXPECT_EQ(r.out.rfind("harbour " + args[0] + ": ", 0), 0u) << r.out;
    }
    // A scenario whose waves are broken is refused before anything starts, naming file and key.
    const auto bad = dir + "/bad.toml";
    std::ofstream(bad) << "[scenario]\nname = \"b\"\n[berth]\nx_m = 75.0\ny_m = 35.0\npsi_deg = "
                          "15.0\n[start]\nx_m = 0.0\ny_m = 0.0\nheadings_deg = [0]\n[waves]\n"
                          "amplitude_m = -1.0\n";
    const auto r = harbour_cli({"campaign", "--db", dir + "/c.db", "--scenario", bad}, dir, 20s);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(bad + ":12: waves.amplitude_m: must be >= 0"), std::string::npos) << r.out;
}

TEST(wave_cli, speed_cut_loses_speed_faster_in_waves)
{
    const auto dir = out_dir();
    const auto csv = dir + "/speed.csv";
    const auto r = harbour_cli({"speed-cut", "--out", csv}, dir);
    ASSERT_EQ(r.status, 0) << r.out;
    // u at the cut and 30 s later per experiment and condition, read from the CSV.
    std::map<std::string, std::pair<double, double>> u;
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    ASSERT_EQ(line, "experiment,condition,t_s,u_mps,rpm");
    while (std::getline(in, line)) {
        std::stringstream s(line);
        std::string exp, cond, t, speed;
        std::getline(s, exp, ',');
        std::getline(s, cond, ',');
        std::getline(s, t, ',');
        std::getline(s, speed, ',');
        const double ts = std::stod(t);
        if (std::abs(ts) < 1e-6) {
            u[exp + "/" + cond].first = std::stod(speed);
        }
        if (std::abs(ts - 30.0) < 1e-6) {
            u[exp + "/" + cond].second = std::stod(speed);
        }
    }
    for (const char* exp : {"straight", "docking"}) {
        const auto calm = u[std::string(exp) + "/calm"];
        const auto sea = u[std::string(exp) + "/waves"];
        ASSERT_GT(calm.first, 0.3) << exp;
        ASSERT_GT(sea.first, 0.3) << exp;
        // The fraction of the speed lost in 30 s is larger in waves.
        EXPECT_GT(1.0 - sea.second / sea.first, 1.0 - calm.second / calm.first + 0.2) << exp;
    }
}

TEST(wave_cli, waves_campaign_docks_logs_wave_forces_and_exports_them)
{
    const auto dir = out_dir();
    const auto db = dir + "/waves.db";
    const auto r = harbour_cli({"campaign", "--db", db, "--conditions", "waves", "--headings",
                                   "-45,30", "--domain", "56", "--quiet"},
        dir);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("wave pid"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("2 of 2 docked"), std::string::npos) << r.out;
    // The 10 % tolerance: the berth error is larger than the calm 5 % would allow on x.
    EXPECT_NE(r.out.find("waves     -45.0  DOCKED"), std::string::npos) << r.out;
    const auto e
        = harbour_cli({"export", "--db", db, "--run", "1", "--csv", dir + "/run1.csv"}, dir);
    ASSERT_EQ(e.status, 0) << e.out;
    std::ifstream in(dir + "/run1.csv");
    std::string header, row;
    std::getline(in, header);
    EXPECT_NE(header.find(",wave_x_n,wave_y_n,wave_n_nm"), std::string::npos) << header;
    // On the final approach (last rows) the drift pushes the bow back: wave_x_n ≈ −77 N.
    std::string last_full;
    while (std::getline(in, row)) {
        if (!row.empty()) {
            last_full = row;
        }
    }
    const auto cut = last_full.find_last_of(',');
    const auto cut2 = last_full.find_last_of(',', cut - 1);
    const auto cut3 = last_full.find_last_of(',', cut2 - 1);
    const double wave_x = std::stod(last_full.substr(cut3 + 1, cut2 - cut3 - 1));
    EXPECT_NEAR(wave_x, -0.5 * 1025 * 9.81 * 0.01 * 0.5 * 3.05, 15.0) << last_full;
}

} // namespace
