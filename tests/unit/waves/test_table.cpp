// The table model against the regular model it was generated from, and malformed tables.

#include "harbour/common/error.hpp"
#include "harbour/waves/models.hpp"
#include "harbour/waves/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <unistd.h>

namespace harbour::waves {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

common::sim_time at_seconds(double s)
{
    return common::sim_time(common::sim_duration::from_seconds(s));
}

std::vector<double> range(double from, double to, double step)
{
    std::vector<double> v;
    for (int i = 0; from + i * step <= to + 1e-9; ++i) {
        v.push_back(std::round((from + i * step) * 1e9) / 1e9);
    }
    return v;
}

force_table generated(
    const hull_box& h, double beta_step, const std::vector<double>& lambdas, double lever = 0.0)
{
    std::stringstream s;
    write_regular_table(s, h, 0.5, lever, range(0, 360 - beta_step, beta_step), lambdas);
    return force_table::parse(s, "generated");
}

void expect_close(const wave_response& a, const wave_response& b, double f_tol, double eta_tol)
{
    EXPECT_NEAR(a.first_order.x_n, b.first_order.x_n, f_tol);
    EXPECT_NEAR(a.first_order.y_n, b.first_order.y_n, f_tol);
    EXPECT_NEAR(a.first_order.n_nm, b.first_order.n_nm, f_tol * 10);
    EXPECT_NEAR(a.mean.x_n, b.mean.x_n, f_tol);
    EXPECT_NEAR(a.mean.y_n, b.mean.y_n, f_tol);
    EXPECT_NEAR(a.mean.n_nm, b.mean.n_nm, f_tol * 10);
    EXPECT_NEAR(a.eta.surge_m, b.eta.surge_m, eta_tol);
    EXPECT_NEAR(a.eta.sway_m, b.eta.sway_m, eta_tol);
    EXPECT_NEAR(a.eta.yaw_rad, b.eta.yaw_rad, eta_tol);
}

TEST(wave_table, reproduces_the_regular_model_at_grid_angles)
{
    const hull_box h;
    wave_params p;
    p.drift_yaw_lever = 0.3;
    const regular_waves regular(p, h);
    const table_waves table(p, h, generated(h, 5.0, range(0.25, 2.0, 0.05), 0.3));
    random_source rng(11);
    for (int i = 0; i < 40; ++i) {
        // Headings that put β on a 5° node: β = χ − ψ.
        const double beta = 5.0 * std::floor(rng.uniform(0, 72));
        const ship_pose pose{
            rng.uniform(-80, 80), rng.uniform(-80, 80), p.direction_rad - beta * deg};
        const ship_velocity vel{rng.uniform(0, 2), rng.uniform(-0.2, 0.2), 0};
        const auto t = at_seconds(rng.uniform(0, 200));
        expect_close(table.evaluate(pose, vel, t), regular.evaluate(pose, vel, t), 1e-6, 1e-10);
    }
}

TEST(wave_table, interpolates_the_regular_model_between_grid_points)
{
    const hull_box h;
    wave_params p;
    p.wavelength_over_l = 0.537; // between λ/L nodes
    const regular_waves regular(p, h);
    const table_waves table(p, h, generated(h, 1.0, range(0.45, 0.6, 0.01)));
    random_source rng(12);
    // Bilinear on a 1° × 0.01 grid: within 1 % of the beam-sea force amplitude (~9 kN).
    const double f_scale
        = std::abs(froude_krylov_box_unit(h, 2 * pi / wavelength_of(p, h), pi / 2).y_sin)
        * p.amplitude_m;
    for (int i = 0; i < 40; ++i) {
        const ship_pose pose{rng.uniform(-80, 80), rng.uniform(-80, 80), rng.uniform(-pi, pi)};
        const auto t = at_seconds(rng.uniform(0, 200));
        const auto a = table.evaluate(pose, {}, t);
        const auto b = regular.evaluate(pose, {}, t);
        EXPECT_NEAR(a.first_order.x_n, b.first_order.x_n, 0.01 * f_scale);
        EXPECT_NEAR(a.first_order.y_n, b.first_order.y_n, 0.01 * f_scale);
        EXPECT_NEAR(a.first_order.n_nm, b.first_order.n_nm, 0.01 * f_scale * h.length_m);
        EXPECT_NEAR(a.mean.x_n, b.mean.x_n, 0.01 * std::abs(b.mean.x_n) + 1.0);
        EXPECT_NEAR(a.mean.y_n, b.mean.y_n, 0.01 * std::abs(b.mean.y_n) + 1.0);
    }
}

TEST(wave_table, wraps_around_360_degrees)
{
    const hull_box h;
    // A grid 10°..350°: angles in (350°, 370°) interpolate between the last and the first node.
    std::stringstream s;
    write_regular_table(s, h, 0.5, 0.0, range(10, 350, 20), {0.5});
    const auto t = force_table::parse(s, "wrap");
    const auto first = t.at(10 * deg, 0.5), last = t.at(350 * deg, 0.5);
    const auto mid = t.at(0.0, 0.5);
    EXPECT_NEAR(mid.drift_x, 0.5 * (first.drift_x + last.drift_x), 1e-9);
    EXPECT_NEAR(t.at(-10 * deg, 0.5).drift_y, last.drift_y, 1e-9);
    EXPECT_NEAR(t.at(365 * deg, 0.5).drift_y, 0.75 * first.drift_y + 0.25 * last.drift_y, 1e-9);
}

// Parses text and returns the error message (empty if it parsed).
std::string parse_error(const std::string& text)
{
    std::istringstream in(text);
    try {
        (void)force_table::parse(in, "bad.csv");
    } catch (const common::config_error& e) {
        return e.what();
    }
    return {};
}

const std::string header
    = "beta_deg,lambda_over_l,x_amp,x_phase_deg,y_amp,y_phase_deg,n_amp,n_phase_deg,drift_x,"
      "drift_y,drift_n\n";

TEST(wave_table, malformed_tables_are_rejected_with_file_line_and_column)
{
    const std::string ok_rows = "0,0.5,1,0,1,0,1,0,1,0,0\n180,0.5,1,0,1,0,1,0,-1,0,0\n";
    EXPECT_EQ(parse_error(header + ok_rows), "");
    EXPECT_EQ(parse_error(""), "bad.csv: no header line (empty or truncated file)");
    EXPECT_EQ(
        parse_error("# only a comment\n"), "bad.csv:1: no header line (empty or truncated file)");
    EXPECT_EQ(parse_error(header), "bad.csv:1: no data rows");
    EXPECT_EQ(parse_error("beta_deg,lambda_over_l,x_amp\n0,0.5,1\n"),
        "bad.csv:1: x_phase_deg: missing column");
    EXPECT_EQ(parse_error("beta_deg,lambda,x_amp\n"),
        "bad.csv:1: lambda: unknown column (expected "
        "beta_deg, lambda_over_l, x_amp, x_phase_deg, "
        "y_amp, y_phase_deg, n_amp, n_phase_deg, "
        "drift_x, drift_y, drift_n)");
    EXPECT_EQ(
        parse_error(header + "0,0.5,1,0,1,0,1,0,1,0\n"), "bad.csv:2: expected 11 values, got 10");
    EXPECT_EQ(parse_error(header + "0,0.5,1,0,abc,0,1,0,1,0,0\n"),
        "bad.csv:2: y_amp: not a number: 'abc'");
    EXPECT_EQ(parse_error(header + "0,0.5,1,0,1,0,nan,0,1,0,0\n"),
        "bad.csv:2: n_amp: must be finite, got 'nan'");
    EXPECT_EQ(parse_error(header + "0,0.5,-1,0,1,0,1,0,1,0,0\n"),
        "bad.csv:2: x_amp: amplitude must be >= 0");
    EXPECT_EQ(parse_error(header + "360,0.5,1,0,1,0,1,0,1,0,0\n"),
        "bad.csv:2: beta_deg: must be in [0, 360)");
    EXPECT_EQ(
        parse_error(header + "0,0,1,0,1,0,1,0,1,0,0\n"), "bad.csv:2: lambda_over_l: must be > 0");
    EXPECT_EQ(parse_error(header + ok_rows + "0,0.5,1,0,1,0,1,0,1,0,0\n"),
        "bad.csv:4: beta_deg: duplicate grid point (also on line 2)");
    EXPECT_EQ(parse_error(header + ok_rows + "0,1.0,1,0,1,0,1,0,1,0,0\n"),
        "bad.csv:4: grid is not rectangular: no row for beta_deg 180 with lambda_over_l 1");
    EXPECT_EQ(parse_error(header + "0,0.5,1,0,1,0,1,0,1,0,0\n"),
        "bad.csv:2: beta_deg: need at least 2 distinct encounter angles");
    EXPECT_EQ(parse_error(header + "0,0.5,1,0,1,0,1,0,1,0,0 0\n"),
        "bad.csv:2: drift_n: not a number: '0 0'");
}

TEST(wave_table, wavelength_outside_the_table_and_missing_files_are_input_errors)
{
    const hull_box h;
    wave_params p;
    p.model = "table";
    p.wavelength_over_l = 3.0;
    try {
        table_waves t(p, h, generated(h, 30.0, {0.25, 0.5, 1.0}));
        FAIL() << "accepted lambda_over_l outside the table";
    } catch (const common::input_error& e) {
        EXPECT_STREQ(e.what(),
            "wave table 'generated': lambda_over_l 3 is outside the table's "
            "range [0.25, 1]");
    }
    p.table_path = "/nonexistent/waves.csv";
    p.wavelength_over_l = 0.5;
    EXPECT_THROW((void)make_wave_model(p, h), common::input_error);
}

TEST(wave_table, factory_loads_a_table_file)
{
    const hull_box h;
    const auto dir
        = std::filesystem::temp_directory_path() / ("harbour-waves-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = dir / "box.csv";
    {
        std::ofstream out(path);
        write_regular_table(out, h, 0.5, 0.0, range(0, 350, 10), {0.4, 0.5, 0.6});
    }
    wave_params p;
    p.model = "table";
    p.table_path = path.string();
    const auto model = make_wave_model(p, h);
    EXPECT_EQ(model->name(), "table");
    const auto r = model->evaluate({10, 5, 15 * deg}, {1, 0, 0}, at_seconds(3));
    const auto reference
        = regular_waves(p, h).evaluate({10, 5, 15 * deg}, {1, 0, 0}, at_seconds(3));
    EXPECT_NEAR(r.mean.x_n, reference.mean.x_n, 1e-6);
    EXPECT_LT(r.mean.x_n, -50.0); // head seas push the boat back
    // A truncated copy (half a line) is reported with its path and line.
    {
        std::ifstream in(path);
        std::stringstream all;
        all << in.rdbuf();
        const std::string text = all.str();
        std::ofstream out(path);
        out << text.substr(0, text.size() / 2 + 7);
    }
    try {
        (void)make_wave_model(p, h);
        FAIL() << "accepted a truncated table";
    } catch (const common::config_error& e) {
        EXPECT_EQ(e.file(), path.string());
        EXPECT_GT(e.line(), 6);
    }
    std::filesystem::remove_all(dir);
}

} // namespace
} // namespace harbour::waves
