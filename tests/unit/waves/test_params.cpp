// Bad model names and parameters give clear errors; calm is zero; the factory builds each model.

#include "harbour/common/error.hpp"
#include "harbour/waves/models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace harbour::waves {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

std::string error_of(const wave_params& p, const hull_box& h = {})
{
    try {
        (void)make_wave_model(p, h);
    } catch (const common::input_error& e) {
        return e.what();
    }
    return {};
}

TEST(wave_params, factory_builds_every_model_by_name)
{
    for (const char* name : {"calm", "regular", "irregular"}) {
        wave_params p;
        p.model = name;
        EXPECT_EQ(make_wave_model(p)->name(), name);
    }
}

TEST(wave_params, unknown_model_names_are_input_errors)
{
    wave_params p;
    p.model = "tsunami";
    EXPECT_EQ(
        error_of(p), "unknown wave model 'tsunami' (expected calm, regular, table or irregular)");
    p.model = "";
    EXPECT_EQ(error_of(p), "unknown wave model '' (expected calm, regular, table or irregular)");
    p.model = "Regular";
    EXPECT_NE(error_of(p), "");
}

TEST(wave_params, non_finite_or_out_of_range_parameters_are_named)
{
    auto with = [](auto change) {
        wave_params p;
        change(p);
        return error_of(p);
    };
    EXPECT_EQ(with([](wave_params& p) { p.amplitude_m = nan; }),
        "wave parameter amplitude_m must be a finite number, got nan");
    EXPECT_EQ(with([](wave_params& p) { p.amplitude_m = -0.1; }),
        "wave parameter amplitude_m must be >= 0, got -0.1");
    EXPECT_EQ(with([](wave_params& p) { p.wavelength_over_l = inf; }),
        "wave parameter wavelength_over_l must be a finite number, got inf");
    EXPECT_EQ(with([](wave_params& p) { p.wavelength_over_l = 0; }),
        "wave parameter wavelength_over_l must be > 0 when wavelength_m is 0, got 0");
    EXPECT_EQ(with([](wave_params& p) { p.direction_rad = nan; }),
        "wave parameter direction_rad must be a finite number, got nan");
    EXPECT_EQ(with([](wave_params& p) { p.reflection = 1.5; }),
        "wave parameter reflection must be in [0, 1], got 1.5");
    EXPECT_EQ(with([](wave_params& p) { p.phase_rad = -inf; }),
        "wave parameter phase_rad must be a finite number, got -inf");
    EXPECT_EQ(with([](wave_params& p) {
        p.model = "irregular";
        p.hs_m = nan;
    }),
        "wave parameter hs_m must be a finite number, got nan");
    EXPECT_EQ(with([](wave_params& p) {
        p.model = "irregular";
        p.tp_s = 0;
    }),
        "wave parameter tp_s must be > 0, got 0");
    EXPECT_EQ(with([](wave_params& p) {
        p.model = "irregular";
        p.gamma = 0.5;
    }),
        "wave parameter gamma must be in [1, 20], got 0.5");
    EXPECT_EQ(with([](wave_params& p) {
        p.model = "irregular";
        p.components = 0;
    }),
        "wave parameter components must be in [1, 10000], got 0");
    EXPECT_EQ(with([](wave_params& p) { p.model = "table"; }),
        "wave model 'table' needs a table_path (a CSV, docs/waves.md)");
    // Calm ignores the wave fields, even broken ones.
    EXPECT_EQ(with([](wave_params& p) {
        p.model = "calm";
        p.amplitude_m = nan;
    }),
        "");
}

TEST(wave_params, bad_hull_is_named)
{
    hull_box h;
    h.draft_m = nan;
    EXPECT_EQ(error_of(wave_params{}, h), "hull draft_m must be a finite number > 0, got nan");
}

TEST(wave_params, non_finite_motion_is_a_domain_error)
{
    for (const char* name : {"calm", "regular", "irregular"}) {
        wave_params p;
        p.model = name;
        const auto m = make_wave_model(p);
        EXPECT_THROW((void)m->evaluate({nan, 0, 0}, {}, {}), common::domain_error) << name;
        EXPECT_THROW((void)m->evaluate({0, 0, 0}, {0, inf, 0}, {}), common::domain_error) << name;
    }
}

TEST(wave_params, calm_is_zero_and_regular_is_not)
{
    wave_params p;
    p.model = "calm";
    const auto calm = make_wave_model(p)->evaluate({3, 4, 1}, {1, 0, 0}, {});
    EXPECT_EQ(calm.mean.x_n, 0.0);
    EXPECT_EQ(calm.eta.sway_m, 0.0);
    p.model = "regular";
    const auto reg = make_wave_model(p)->evaluate({3, 4, 1}, {1, 0, 0}, {});
    EXPECT_NE(reg.mean.x_n, 0.0);
}

TEST(wave_params, default_added_mass_is_positive_and_documented_size)
{
    const hull_box h;
    const auto a = default_added_mass(h);
    // Söding surge ≈ 0.09 m, Clarke sway ≈ 1.4 m for this wide, light hull.
    EXPECT_GT(a.surge_kg, 0.05 * h.mass_kg);
    EXPECT_LT(a.surge_kg, 0.15 * h.mass_kg);
    EXPECT_GT(a.sway_kg, 1.0 * h.mass_kg);
    EXPECT_LT(a.sway_kg, 2.0 * h.mass_kg);
    EXPECT_NEAR(a.yaw_kgm2, a.sway_kg * h.length_m * h.length_m / 12, 1e-9);
}

} // namespace
} // namespace harbour::waves
