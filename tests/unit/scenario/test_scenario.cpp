// Scenario files: the shipped ones load to the paper's settings; bad ones name file, line, key.

#include "harbour/common/error.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/waves/models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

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
    for (const char* name : {"paper-table3", "paper-table4", "waves-irregular", "waves-table"}) {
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
        "headings_deg or headings_calm_deg)");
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

} // namespace
} // namespace harbour::scenario
