// Scenario files: the shipped ones load to the paper's settings; bad ones name file, line, key.
// Random starts: the [starts] box, the --starts spec, and a draw that is reproducible, extends
// by prefix and stays inside its box. Random berths likewise: the [berths] box with its
// tolerances, the --berths spec, and their draw.

#include "harbour/common/error.hpp"
#include "harbour/scenario/berths.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/scenario/starts.hpp"
#include "harbour/waves/models.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace harbour::scenario {
namespace {

constexpr double deg = std::numbers::pi / 180.0;
const std::string deploy = HARBOUR_DEPLOY_DIR;

TEST(scenario, paper_table3_is_thirteen_headings_in_calm_and_head_seas)
{
    const auto s = load_scenario(deploy + "/scenarios/paper-table3.toml");
    EXPECT_EQ(s.name, "paper-table3");
    ASSERT_EQ(s.conditions.size(), 2u);
    EXPECT_EQ(s.conditions[0], condition::calm);
    EXPECT_EQ(s.conditions[1], condition::waves);
    ASSERT_EQ(s.headings(condition::calm).size(), 13u);
    ASSERT_EQ(s.headings(condition::waves).size(), 13u);
    for (int i = 0; i < 13; ++i) {
        EXPECT_NEAR(s.headings(condition::calm)[i], (-90.0 + 15.0 * i) * deg, 1e-12);
    }
    EXPECT_DOUBLE_EQ(s.goal.x_m, 75.0);
    EXPECT_DOUBLE_EQ(s.goal.y_m, 35.0);
    EXPECT_NEAR(s.goal.psi_rad, 15 * deg, 1e-12);
    EXPECT_DOUBLE_EQ(s.tolerance(condition::calm), 0.05);
    EXPECT_DOUBLE_EQ(s.tolerance(condition::waves), 0.10);
    EXPECT_EQ(s.waves.model, "regular");
    EXPECT_DOUBLE_EQ(s.waves.amplitude_m, 0.1);
    EXPECT_DOUBLE_EQ(s.waves.wavelength_over_l, 0.5);
    // The boat on the berth's heading meets the waves head on.
    const auto model = waves::make_wave_model(s.waves);
    const auto r = model->evaluate({70, 33, s.goal.psi_rad}, {1, 0, 0}, {});
    EXPECT_NEAR(std::abs(r.encounter_angle_rad), std::numbers::pi, 1e-12);
    EXPECT_LT(r.mean.x_n, 0.0);
}

TEST(scenario, every_shipped_scenario_loads_and_builds_its_wave_model)
{
    for (const char* name : {"paper-table3", "paper-table4", "random-starts", "random-berths",
             "waves-irregular", "waves-table"}) {
        const auto s = load_scenario(deploy + "/scenarios/" + name + ".toml");
        EXPECT_EQ(s.name, name);
        EXPECT_NO_THROW((void)waves::make_wave_model(s.waves)) << name;
    }
    const auto t4 = load_scenario(deploy + "/scenarios/paper-table4.toml");
    ASSERT_EQ(t4.headings(condition::calm).size(), 2u);
    EXPECT_NEAR(t4.headings(condition::calm)[0], 23.3 * deg, 1e-12);
    EXPECT_NEAR(t4.headings(condition::waves)[1], -10.4 * deg, 1e-12);
    const auto table = load_scenario(deploy + "/scenarios/waves-table.toml");
    EXPECT_EQ(table.waves.table_path, deploy + "/waves/box-9m45.csv");
}

TEST(scenario, table_scenario_forces_match_the_regular_scenario)
{
    // The shipped table was generated from the regular model: same sea, same forces.
    const auto reg
        = waves::make_wave_model(load_scenario(deploy + "/scenarios/paper-table3.toml").waves);
    const auto tab
        = waves::make_wave_model(load_scenario(deploy + "/scenarios/waves-table.toml").waves);
    for (int i = 0; i < 20; ++i) {
        const waves::ship_pose pose{3.0 * i, 1.5 * i, (195.0 - 5.0 * i) * deg}; // β on 5° nodes
        const auto t = common::sim_time(common::sim_duration::from_seconds(0.7 * i));
        const auto a = reg->evaluate(pose, {1, 0, 0}, t), b = tab->evaluate(pose, {1, 0, 0}, t);
        EXPECT_NEAR(a.first_order.y_n, b.first_order.y_n, 1e-6);
        EXPECT_NEAR(a.mean.x_n, b.mean.x_n, 1e-6);
        EXPECT_NEAR(a.eta.surge_m, b.eta.surge_m, 1e-9);
    }
}

const std::string minimal = R"([scenario]
name = "t"
[berth]
x_m = 75.0
y_m = 35.0
psi_deg = 15.0
[start]
x_m = 0.0
y_m = 0.0
headings_deg = [0, 30]
)";

std::string error_of(const std::string& text)
{
    try {
        (void)parse_scenario(text, "s.toml");
    } catch (const common::config_error& e) {
        return e.what();
    }
    return {};
}

TEST(scenario, defaults_put_the_waves_against_the_berth)
{
    const auto s = parse_scenario(minimal, "s.toml");
    EXPECT_NEAR(s.waves.direction_rad, 195 * deg, 1e-12);
    EXPECT_EQ(s.waves.model, "regular");
    EXPECT_EQ(s.conditions.size(), 2u);
    EXPECT_DOUBLE_EQ(s.dt_s, 0.1);
    EXPECT_EQ(s.substeps, 10);
}

TEST(scenario, bad_files_name_file_line_and_key)
{
    EXPECT_EQ(error_of(minimal), "");
    EXPECT_EQ(error_of(minimal + "[waves]\nmodel = \"tsunami\"\n"),
        "s.toml:12: waves.model: unknown wave model 'tsunami' (expected calm, regular, table "
        "or irregular)");
    EXPECT_EQ(error_of(minimal + "[waves]\namplitude_m = nan\n"),
        "s.toml:12: waves.amplitude_m: must be a finite number, got nan");
    EXPECT_EQ(error_of(minimal + "[waves]\namplitude_m = -0.1\n"),
        "s.toml:12: waves.amplitude_m: must be >= 0, got -0.1");
    EXPECT_EQ(error_of(minimal + "[waves]\nwavelength_m = 4.0\nlambda_over_l = 0.5\n"),
        "s.toml:12: waves.wavelength_m: give either wavelength_m or lambda_over_l, not both");
    EXPECT_EQ(error_of(minimal + "[waves]\nreflection = 2\n"),
        "s.toml:12: waves.reflection: must be in [0, 1]");
    EXPECT_EQ(error_of(minimal + "[waves]\nmodel = \"table\"\n"),
        "s.toml:11: waves.table: missing: the table model needs a CSV file (relative to this "
        "file)");
    EXPECT_EQ(error_of(minimal + "[waves]\namplitude = 0.1\n"),
        "s.toml:12: waves.amplitude: unknown key (misspelt, or not part of this file's schema)");
    EXPECT_EQ(error_of(minimal + "[waves]\nhs_m = \"big\"\n"),
        "s.toml:12: waves.hs_m: expected a number, got a string");
    EXPECT_EQ(error_of(minimal + "[tolerance]\nwaves = 10\n"),
        "s.toml:12: tolerance.waves: must be a fraction in (0, 1), e.g. 0.05 for 5 %");
    EXPECT_EQ(error_of(minimal + "[run]\nsubsteps = 0\n"),
        "s.toml:12: run.substeps: must be in [1, 1000], got 0");
    EXPECT_NE(error_of("[scenario]\nname = \"t\"\n"), "");
    std::string no_headings = minimal;
    no_headings.replace(no_headings.find("headings_deg = [0, 30]\n"), 23, "");
    EXPECT_EQ(error_of(no_headings),
        "s.toml:7: start.headings_deg: missing: no start headings for calm runs (give "
        "headings_deg or headings_calm_deg, or a [starts] box)");
    std::string bad_conditions = minimal;
    bad_conditions.insert(bad_conditions.find("[berth]"), "conditions = \"calm,storm\"\n");
    EXPECT_EQ(error_of(bad_conditions),
        "s.toml:3: scenario.conditions: expected a comma-separated list of calm and waves, "
        "got 'storm'");
    std::string bad_heading = minimal;
    bad_heading.replace(bad_heading.find("[0, 30]"), 7, "[0, 300]");
    EXPECT_EQ(error_of(bad_heading),
        "s.toml:10: start.headings_deg: every heading must be in [-180, 180] deg, got 300");
    EXPECT_NE(error_of("this is = not toml ["), "");
}

TEST(scenario, missing_file_is_a_config_error)
{
    EXPECT_THROW((void)load_scenario("/nonexistent/scenario.toml"), common::config_error);
}

TEST(scenario, hull_from_ship_uses_the_ship_dimensions)
{
    dynamics::ship_params s;
    s.length_m = 12.0;
    s.added.y_vdot = 1234.0;
    const auto h = hull_from_ship(s);
    EXPECT_DOUBLE_EQ(h.length_m, 12.0);
    EXPECT_DOUBLE_EQ(h.mass_kg, s.mass_kg());
    EXPECT_DOUBLE_EQ(waves::inertia_of(h).sway_kg, s.mass_kg() + 1234.0);
    EXPECT_DOUBLE_EQ(h.added_surge_kg, -1.0); // none given: the wave library's estimate
}

// ---- [starts]: the box of random start states ----

void expect_range(const range& r, double min, double max, const char* what)
{
    EXPECT_DOUBLE_EQ(r.min, min) << what;
    EXPECT_DOUBLE_EQ(r.max, max) << what;
}

void expect_default_box(const start_box& b)
{
    expect_range(b.x_m, -10.0, 10.0, "x");
    expect_range(b.y_m, -10.0, 10.0, "y");
    expect_range(b.psi_rad, -90.0 * deg, 90.0 * deg, "psi");
    expect_range(b.u_mps, 0.0, 0.0, "u");
}

TEST(scenario_starts, absent_table_gives_the_default_box_not_marked_given)
{
    const auto s = parse_scenario(minimal, "s.toml");
    EXPECT_FALSE(s.starts.given);
    expect_default_box(s.starts);
    EXPECT_FALSE(load_scenario(deploy + "/scenarios/paper-table3.toml").starts.given);
}

TEST(scenario_starts, full_table_is_read_in_the_files_units)
{
    const auto s = parse_scenario(
        minimal + "[starts]\nx = [-20, 5.5]\ny = [3, 3]\npsi_deg = [-180, 45]\nu = [-1, 2.5]\n",
        "s.toml");
    EXPECT_TRUE(s.starts.given);
    expect_range(s.starts.x_m, -20.0, 5.5, "x");
    expect_range(s.starts.y_m, 3.0, 3.0, "y");
    expect_range(s.starts.psi_rad, -180.0 * deg, 45.0 * deg, "psi");
    expect_range(s.starts.u_mps, -1.0, 2.5, "u");
    ASSERT_EQ(s.headings(condition::calm).size(), 2u); // besides the heading list
}

TEST(scenario_starts, partial_table_keeps_the_default_for_missing_keys)
{
    const auto s = parse_scenario(minimal + "[starts]\npsi_deg = [0, 30]\n", "s.toml");
    EXPECT_TRUE(s.starts.given);
    expect_range(s.starts.x_m, -10.0, 10.0, "x");
    expect_range(s.starts.y_m, -10.0, 10.0, "y");
    expect_range(s.starts.psi_rad, 0.0, 30.0 * deg, "psi");
    expect_range(s.starts.u_mps, 0.0, 0.0, "u");

    const auto empty = parse_scenario(minimal + "[starts]\n", "s.toml");
    EXPECT_TRUE(empty.starts.given);
    expect_default_box(empty.starts);
}

TEST(scenario_starts, a_box_replaces_start_and_headings)
{
    const std::string box_only = R"([scenario]
name = "t"
[berth]
x_m = 75.0
y_m = 35.0
psi_deg = 15.0
[starts]
x = [0, 1]
)";
    const auto s = parse_scenario(box_only, "s.toml");
    EXPECT_TRUE(s.starts.given);
    EXPECT_TRUE(s.headings(condition::calm).empty());
    EXPECT_TRUE(s.headings(condition::waves).empty());
    // A [start] beside the box may leave out its headings.
    std::string no_headings = minimal;
    no_headings.replace(no_headings.find("headings_deg = [0, 30]\n"), 23, "");
    EXPECT_EQ(error_of(no_headings + "[starts]\n"), "");
    // Neither table: the [start] table is what is missing.
    std::string neither = box_only;
    neither.erase(neither.find("[starts]"));
    EXPECT_EQ(error_of(neither), "s.toml:1: start: missing table [start]");
}

TEST(scenario_starts, shipped_random_starts_scenario_writes_out_the_default_box)
{
    const auto s = load_scenario(deploy + "/scenarios/random-starts.toml");
    EXPECT_TRUE(s.starts.given);
    expect_default_box(s.starts);
    const auto paper = load_scenario(deploy + "/scenarios/paper-table3.toml");
    EXPECT_EQ(s.headings(condition::calm), paper.headings(condition::calm));
    EXPECT_DOUBLE_EQ(s.goal.x_m, paper.goal.x_m);
    EXPECT_EQ(s.seed, paper.seed);
}

TEST(scenario_starts, bad_box_names_file_line_and_key)
{
    const auto bad
        = [](const std::string& lines) { return error_of(minimal + "[starts]\n" + lines); };
    // minimal has 10 lines, [starts] is line 11, its first key line 12.
    EXPECT_EQ(bad("x = [1, 2, 3]\n"), "s.toml:12: starts.x: expected 2 numbers, got 3");
    EXPECT_EQ(bad("x = [1]\n"), "s.toml:12: starts.x: expected 2 numbers, got 1");
    EXPECT_EQ(bad("y = 4.0\n"),
        "s.toml:12: starts.y: expected an array of numbers, got a floating-point number");
    EXPECT_EQ(bad("x = [0, 1]\ny = [0, nan]\n"),
        "s.toml:13: starts.y: element 2: must be a finite number");
    EXPECT_EQ(bad("u = [0, inf]\n"), "s.toml:12: starts.u: element 2: must be a finite number");
    EXPECT_EQ(
        bad("x = [\"a\", 1]\n"), "s.toml:12: starts.x: element 1: expected a number, got a string");
    EXPECT_EQ(bad("x = [5, -5]\n"),
        "s.toml:12: starts.x: expected [min, max] with min <= max, got [5, -5]");
    EXPECT_EQ(bad("psi_deg = [10, -10]\n"),
        "s.toml:12: starts.psi_deg: expected [min, max] with min <= max, got [10, -10]");
    EXPECT_EQ(bad("psi_deg = [-400, 0]\n"),
        "s.toml:12: starts.psi_deg: must lie within [-360, 360] deg, got [-400, 0]");
    EXPECT_EQ(bad("psi_deg = [-360, 360]\n"), ""); // the bounds themselves are allowed
    EXPECT_EQ(
        bad("u = [0, 12]\n"), "s.toml:12: starts.u: must lie within [-10, 10] m/s, got [0, 12]");
    EXPECT_EQ(bad("u = [-10.5, 0]\n"),
        "s.toml:12: starts.u: must lie within [-10, 10] m/s, got [-10.5, 0]");
    EXPECT_EQ(bad("u = [-10, 10]\n"), "");
    EXPECT_EQ(bad("psi = [0, 1]\n"),
        "s.toml:12: starts.psi: unknown key (misspelt, or not part of this file's schema)");
}

// ---- --starts random:N[:SEED] ----

TEST(scenario_start_spec, count_and_optional_seed)
{
    const auto a = parse_start_spec("random:10");
    EXPECT_EQ(a.count, 10u);
    EXPECT_FALSE(a.seed_given);
    const auto b = parse_start_spec("random:250:42");
    EXPECT_EQ(b.count, 250u);
    EXPECT_TRUE(b.seed_given);
    EXPECT_EQ(b.seed, 42u);
    const auto c = parse_start_spec(" random:1000000:0 ");
    EXPECT_EQ(c.count, 1'000'000u);
    EXPECT_TRUE(c.seed_given);
    EXPECT_EQ(c.seed, 0u);
    EXPECT_EQ(parse_start_spec("random:1:18446744073709551615").seed, UINT64_MAX);
}

std::string spec_error(const std::string& text)
{
    try {
        (void)parse_start_spec(text);
    } catch (const common::input_error& e) {
        return e.what();
    }
    return {};
}

TEST(scenario_start_spec, bad_specs_are_one_line_naming_the_flag)
{
    for (const char* text : {"", "random", "random:", "grid:10", "RANDOM:10", "random:1:2:3",
             "random:0", "random:1000001", "random:-1", "random:+5", "random:1.5", "random: 5",
             "random:10:", "random:10:-1", "random:10:x", "random:10:18446744073709551616"}) {
        const auto e = spec_error(text);
        EXPECT_EQ(e.rfind("--starts: ", 0), 0u) << text << " -> " << e;
        EXPECT_EQ(e.find('\n'), std::string::npos) << text;
    }
    EXPECT_EQ(spec_error("grid:10"),
        "--starts: expected random:N[:SEED] (N starts from the scenario's [starts] box, SEED "
        "default the scenario's seed), got 'grid:10'");
    EXPECT_EQ(spec_error("random:0"), "--starts: N must be an integer in [1, 1000000], got '0'");
    EXPECT_EQ(spec_error("random:5:-1"),
        "--starts: SEED must be an integer in [0, 18446744073709551615], got '-1'");
}

// ---- draw_starts ----

bool same(const dynamics::state& a, const dynamics::state& b)
{
    return a.x == b.x && a.y == b.y && a.psi == b.psi && a.u == b.u && a.v == b.v && a.r == b.r;
}

TEST(scenario_draw_starts, same_seed_same_starts_and_a_longer_draw_extends_a_shorter_one)
{
    start_box box;
    box.u_mps = {0.0, 2.0};
    const auto a = draw_starts(box, 1000, 7);
    const auto b = draw_starts(box, 1000, 7);
    const auto first = draw_starts(box, 10, 7);
    ASSERT_EQ(a.size(), 1000u);
    ASSERT_EQ(first.size(), 10u);
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_TRUE(same(a[i], b[i])) << i;
    }
    for (std::size_t i = 0; i < first.size(); ++i) {
        EXPECT_TRUE(same(first[i], a[i])) << i;
    }
    const auto other = draw_starts(box, 10, 8);
    EXPECT_FALSE(same(other[0], a[0]));
    EXPECT_TRUE(draw_starts(box, 0, 7).empty());
}

TEST(scenario_draw_starts, a_changed_range_leaves_the_other_components_alone)
{
    start_box narrow;
    start_box wide = narrow;
    wide.u_mps = {-3.0, 3.0};
    const auto a = draw_starts(narrow, 50, 3), b = draw_starts(wide, 50, 3);
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].x, b[i].x);
        EXPECT_EQ(a[i].y, b[i].y);
        EXPECT_EQ(a[i].psi, b[i].psi);
    }
}

TEST(scenario_draw_starts, the_same_bits_on_every_platform)
{
    // std::mt19937_64 is specified to the bit (its 10000th output from the default seed is
    // fixed by the standard) and the mapping to the box uses only exact or single-rounding
    // operations, so these values hold for every compiler and library.
    std::mt19937_64 g;
    g.discard(9999);
    EXPECT_EQ(g(), 9981545732273789042ull);
    const auto s = draw_starts(start_box{}, 2, 1);
    const std::vector<double> got{s[0].x, s[0].y, s[0].psi, s[0].u, s[1].x, s[1].y, s[1].psi};
    // Seed 1, default box: x, y, psi, u of start 0, then x, y, psi of start 1 (checked against
    // an independent implementation of the generator and of the exact arithmetic).
    const std::vector<double> want{-0x1.d4a34d2156f6p+2, -0x1.d166246f50832p+2,
        -0x1.39e1e62ec14a1p-3, 0.0, -0x1.7db36982be244p+1, 0x1.0744e70ecff08p+3,
        -0x1.785c493160e8p-4};
    EXPECT_EQ(got, want);
}

TEST(scenario_draw_starts, every_draw_is_inside_its_box_with_no_sway_or_yaw_rate)
{
    start_box box;
    box.x_m = {2.0, 3.0};
    box.y_m = {-1.0, -1.0}; // a fixed component
    box.psi_rad = {-2.0 * std::numbers::pi, 2.0 * std::numbers::pi};
    box.u_mps = {-10.0, 10.0};
    for (const auto& s : draw_starts(box, 10'000, 11)) {
        EXPECT_GE(s.x, 2.0);
        EXPECT_LE(s.x, 3.0);
        EXPECT_EQ(s.y, -1.0);
        EXPECT_GE(s.psi, box.psi_rad.min);
        EXPECT_LE(s.psi, box.psi_rad.max);
        EXPECT_GE(s.u, -10.0);
        EXPECT_LE(s.u, 10.0);
        EXPECT_EQ(s.v, 0.0);
        EXPECT_EQ(s.r, 0.0);
    }
    // A range at the largest finite magnitudes does not overflow.
    start_box huge;
    huge.x_m = {-1.7e308, 1.7e308};
    for (const auto& s : draw_starts(huge, 100, 1)) {
        EXPECT_TRUE(std::isfinite(s.x));
    }
}

TEST(scenario_draw_starts, ten_thousand_draws_are_centred_and_spread_like_a_uniform_box)
{
    start_box box;
    box.x_m = {10.0, 30.0};
    box.u_mps = {0.0, 4.0};
    const auto starts = draw_starts(box, 10'000, 2024);
    const auto check = [&](auto component, const range& r, const char* what) {
        double sum = 0.0, sum_sq = 0.0;
        for (const auto& s : starts) {
            sum += component(s);
            sum_sq += component(s) * component(s);
        }
        const double n = static_cast<double>(starts.size());
        const double mean = sum / n;
        const double var = sum_sq / n - mean * mean;
        const double width = r.max - r.min;
        // The mean of n uniform draws has a standard deviation width / sqrt(12 n): within 4 of
        // them (0.0116 width for n = 10 000); the variance width² / 12 within 5 %.
        EXPECT_NEAR(mean, 0.5 * (r.min + r.max), 4.0 * width / std::sqrt(12.0 * n)) << what;
        EXPECT_NEAR(var, width * width / 12.0, 0.05 * width * width / 12.0) << what;
    };
    check([](const dynamics::state& s) { return s.x; }, box.x_m, "x");
    check([](const dynamics::state& s) { return s.y; }, box.y_m, "y");
    check([](const dynamics::state& s) { return s.psi; }, box.psi_rad, "psi");
    check([](const dynamics::state& s) { return s.u; }, box.u_mps, "u");
}

TEST(scenario_draw_starts, an_inverted_or_non_finite_box_is_refused)
{
    start_box inverted;
    inverted.x_m = {1.0, -1.0};
    EXPECT_THROW((void)draw_starts(inverted, 1, 1), common::domain_error);
    start_box nan_box;
    nan_box.u_mps = {0.0, std::nan("")};
    EXPECT_THROW((void)draw_starts(nan_box, 1, 1), common::domain_error);
}

// ---- [berths]: the box of random berths ----

TEST(scenario_berths, absent_table_gives_the_default_box_around_the_paper_berth)
{
    const auto s = parse_scenario(minimal, "s.toml");
    EXPECT_FALSE(s.berths.given);
    expect_range(s.berths.x_m, 55.0, 95.0, "x");
    expect_range(s.berths.y_m, 15.0, 55.0, "y");
    expect_range(s.berths.psi_rad, -15.0 * deg, 45.0 * deg, "psi");
    EXPECT_FALSE(s.berths.tolerance_calm.has_value());
    EXPECT_FALSE(s.berths.tolerance_waves.has_value());
    // Without tolerances of its own a drawn berth gets the scenario berth's box: 5 % and 10 %
    // of (75 m, 35 m, 15°).
    const auto calm = s.drawn_berth_tolerance(condition::calm);
    EXPECT_DOUBLE_EQ(calm.x_m, 3.75);
    EXPECT_DOUBLE_EQ(calm.y_m, 1.75);
    EXPECT_NEAR(calm.psi_rad, 0.75 * deg, 1e-15);
    const auto waves = s.drawn_berth_tolerance(condition::waves);
    EXPECT_DOUBLE_EQ(waves.x_m, 7.5);
    EXPECT_DOUBLE_EQ(waves.y_m, 3.5);
    EXPECT_NEAR(waves.psi_rad, 1.5 * deg, 1e-15);
}

TEST(scenario_berths, table_is_read_in_the_files_units_and_its_tolerances_win)
{
    const auto s = parse_scenario(minimal
            + "[berths]\nx = [40, 60]\ny = [-5, -5]\npsi_deg = [-90, 0]\n"
              "tolerance_calm = [2, 1, 0.5]\n",
        "s.toml");
    EXPECT_TRUE(s.berths.given);
    expect_range(s.berths.x_m, 40.0, 60.0, "x");
    expect_range(s.berths.y_m, -5.0, -5.0, "y");
    expect_range(s.berths.psi_rad, -90.0 * deg, 0.0, "psi");
    const auto calm = s.drawn_berth_tolerance(condition::calm);
    EXPECT_DOUBLE_EQ(calm.x_m, 2.0);
    EXPECT_DOUBLE_EQ(calm.y_m, 1.0);
    EXPECT_DOUBLE_EQ(calm.psi_rad, 0.5 * deg);
    // tolerance_waves not given: derived from [berth] and [tolerance] as before.
    EXPECT_DOUBLE_EQ(s.drawn_berth_tolerance(condition::waves).x_m, 7.5);
    // A partial table keeps the default ranges.
    const auto partial = parse_scenario(minimal + "[berths]\npsi_deg = [10, 20]\n", "s.toml");
    expect_range(partial.berths.x_m, 55.0, 95.0, "x");
    expect_range(partial.berths.psi_rad, 10.0 * deg, 20.0 * deg, "psi");
}

TEST(scenario_berths, bad_box_names_file_line_and_key)
{
    const auto bad
        = [](const std::string& lines) { return error_of(minimal + "[berths]\n" + lines); };
    EXPECT_EQ(bad("x = [60, 40]\n"),
        "s.toml:12: berths.x: expected [min, max] with min <= max, got [60, 40]");
    EXPECT_EQ(bad("psi_deg = [0, 400]\n"),
        "s.toml:12: berths.psi_deg: must lie within [-360, 360] deg, got [0, 400]");
    EXPECT_EQ(bad("y = [0, nan]\n"), "s.toml:12: berths.y: element 2: must be a finite number");
    EXPECT_EQ(bad("tolerance_calm = [1, 1]\n"),
        "s.toml:12: berths.tolerance_calm: expected 3 numbers, got 2");
    EXPECT_EQ(bad("tolerance_waves = [1, 0, 1]\n"),
        "s.toml:12: berths.tolerance_waves: expected [x_m, y_m, psi_deg], each > 0");
    EXPECT_EQ(bad("tolerance_calm = [1, 1, 200]\n"),
        "s.toml:12: berths.tolerance_calm: psi_deg must be at most 180 deg");
    EXPECT_EQ(bad("u = [0, 1]\n"),
        "s.toml:12: berths.u: unknown key (misspelt, or not part of this file's schema)");
}

TEST(scenario_berths, shipped_random_berths_scenario_writes_out_the_default_box)
{
    const auto s = load_scenario(deploy + "/scenarios/random-berths.toml");
    EXPECT_TRUE(s.berths.given);
    EXPECT_TRUE(s.starts.given);
    const berth_box defaults;
    expect_range(s.berths.x_m, defaults.x_m.min, defaults.x_m.max, "x");
    expect_range(s.berths.y_m, defaults.y_m.min, defaults.y_m.max, "y");
    expect_range(s.berths.psi_rad, defaults.psi_rad.min, defaults.psi_rad.max, "psi");
    // Written out, the derived tolerances: the paper's box at its berth.
    ASSERT_TRUE(s.berths.tolerance_calm.has_value());
    ASSERT_TRUE(s.berths.tolerance_waves.has_value());
    const auto derived = parse_scenario(minimal, "s.toml");
    for (const auto c : {condition::calm, condition::waves}) {
        EXPECT_DOUBLE_EQ(s.drawn_berth_tolerance(c).x_m, derived.drawn_berth_tolerance(c).x_m);
        EXPECT_DOUBLE_EQ(s.drawn_berth_tolerance(c).y_m, derived.drawn_berth_tolerance(c).y_m);
        EXPECT_NEAR(
            s.drawn_berth_tolerance(c).psi_rad, derived.drawn_berth_tolerance(c).psi_rad, 1e-15);
    }
}

// ---- --berths random[:SEED] ----

TEST(scenario_berth_spec, optional_seed_and_one_line_errors_naming_the_flag)
{
    EXPECT_FALSE(parse_berth_spec("random").seed_given);
    const auto s = parse_berth_spec(" random:18446744073709551615 ");
    EXPECT_TRUE(s.seed_given);
    EXPECT_EQ(s.seed, 18446744073709551615ull);
    EXPECT_EQ(parse_berth_spec("random:0").seed, 0u);
    const auto error = [](const std::string& text) {
        try {
            (void)parse_berth_spec(text);
        } catch (const common::input_error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    for (const char* text : {"", "fixed", "random:", "random:1:2", "random:-1", "random:1e3",
             "random:18446744073709551616", "Random:1"}) {
        const auto e = error(text);
        EXPECT_EQ(e.rfind("--berths: ", 0), 0u) << text << " -> " << e;
        EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    }
    EXPECT_EQ(error("fixed"),
        "--berths: expected random[:SEED] (berths from the scenario's [berths] box), got 'fixed'");
    EXPECT_EQ(error("random:x"),
        "--berths: SEED must be an integer in [0, 18446744073709551615], got 'x'");
}

// ---- draw_berths ----

bool same(const berth& a, const berth& b)
{
    return a.x_m == b.x_m && a.y_m == b.y_m && a.psi_rad == b.psi_rad;
}

TEST(scenario_draw_berths, same_seed_same_berths_a_longer_draw_extends_and_another_seed_differs)
{
    const berth_box box;
    const auto a = draw_berths(box, 500, 9);
    const auto b = draw_berths(box, 500, 9);
    const auto first = draw_berths(box, 7, 9);
    ASSERT_EQ(a.size(), 500u);
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_TRUE(same(a[i], b[i])) << i;
    }
    for (std::size_t i = 0; i < first.size(); ++i) {
        EXPECT_TRUE(same(first[i], a[i])) << i;
    }
    const auto other = draw_berths(box, 500, 10);
    std::size_t equal = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        equal += same(a[i], other[i]) ? 1 : 0;
    }
    EXPECT_EQ(equal, 0u);
    EXPECT_TRUE(draw_berths(box, 0, 9).empty());
}

TEST(scenario_draw_berths, the_same_bits_on_every_platform)
{
    // Seed 1, default box: x, y, psi of berths 0 and 1, from an independent implementation of
    // the 64-bit Mersenne Twister, the seed mix and the exact arithmetic (which reproduces the
    // start draw's pinned values above as well).
    const auto b = draw_berths(berth_box{}, 2, 1);
    const std::vector<double> got{
        b[0].x_m, b[0].y_m, b[0].psi_rad, b[1].x_m, b[1].y_m, b[1].psi_rad};
    const std::vector<double> want{0x1.f0fe9352bbddbp+5, 0x1.6c726f283a126p+4,
        -0x1.2021ab13af849p-3, 0x1.d62da2d19d15dp+5, 0x1.83f3a1db9a9d0p+5, 0x1.839154b68a13dp-2};
    EXPECT_EQ(got, want);
}

TEST(scenario_draw_berths, berths_and_starts_of_one_seed_are_unrelated)
{
    // Both boxes on [0, 1] in x: the start draw uses the generator seeded with SEED itself, the
    // berth draw a mixed seed, so their x components agree nowhere and are uncorrelated.
    start_box sb;
    sb.x_m = {0.0, 1.0};
    berth_box bb;
    bb.x_m = {0.0, 1.0};
    const std::size_t n = 10'000;
    const auto starts = draw_starts(sb, n, 5);
    const auto berths = draw_berths(bb, n, 5);
    double sxy = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0;
    std::size_t equal = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double x = starts[i].x, y = berths[i].x_m;
        equal += x == y ? 1 : 0;
        sx += x;
        sy += y;
        sxy += x * y;
        sxx += x * x;
        syy += y * y;
    }
    const double dn = static_cast<double>(n);
    const double corr = (sxy / dn - sx / dn * sy / dn)
        / std::sqrt((sxx / dn - sx * sx / dn / dn) * (syy / dn - sy * sy / dn / dn));
    EXPECT_EQ(equal, 0u);
    // The sample correlation of independent draws has a standard deviation 1/sqrt(n) = 0.01.
    EXPECT_LT(std::abs(corr), 0.04);
}

TEST(scenario_draw_berths, every_berth_is_inside_its_box_and_bad_boxes_are_refused)
{
    berth_box box;
    box.y_m = {-3.0, -3.0};
    for (const auto& b : draw_berths(box, 10'000, 4)) {
        EXPECT_GE(b.x_m, 55.0);
        EXPECT_LE(b.x_m, 95.0);
        EXPECT_EQ(b.y_m, -3.0);
        EXPECT_GE(b.psi_rad, box.psi_rad.min);
        EXPECT_LE(b.psi_rad, box.psi_rad.max);
    }
    berth_box inverted;
    inverted.psi_rad = {1.0, -1.0};
    EXPECT_THROW((void)draw_berths(inverted, 1, 1), common::domain_error);
    berth_box inf_box;
    inf_box.x_m = {0.0, std::numeric_limits<double>::infinity()};
    EXPECT_THROW((void)draw_berths(inf_box, 1, 1), common::domain_error);
}

TEST(scenario_draw_berths, fraction_of_a_berth_is_the_papers_box_at_the_papers_berth)
{
    const auto t = fraction_of(berth{-75.0, 35.0, -15.0 * deg}, 0.05);
    EXPECT_DOUBLE_EQ(t.x_m, 3.75);
    EXPECT_DOUBLE_EQ(t.y_m, 1.75);
    EXPECT_NEAR(t.psi_rad, 0.75 * deg, 1e-15);
}

} // namespace
TEST(scenario_files, every_shipped_scenario_loads_and_under_way_starts_moving)
{
    std::size_t loaded = 0;
    for (const auto& f : std::filesystem::directory_iterator(deploy + "/scenarios")) {
        if (f.path().extension() == ".toml") {
            EXPECT_NO_THROW((void)load_scenario(f.path().string())) << f.path();
            ++loaded;
        }
    }
    EXPECT_GE(loaded, 7u);
    const auto s = load_scenario(deploy + "/scenarios/under-way.toml");
    EXPECT_TRUE(s.starts.given);
    expect_range(s.starts.u_mps, 0.0, 1.0, "u");
    const start_box at_rest;
    expect_range(s.starts.x_m, at_rest.x_m.min, at_rest.x_m.max, "x");
    expect_range(s.starts.psi_rad, at_rest.psi_rad.min, at_rest.psi_rad.max, "psi");
}

} // namespace harbour::scenario
