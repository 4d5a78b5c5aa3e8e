#include "harbour/scenario/scenario.hpp"

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/toml_reader.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>

namespace harbour::scenario {

namespace {

constexpr double rad_per_deg = std::numbers::pi / 180.0;

std::string resolve(const std::string& base_dir, const std::string& path)
{
    const std::filesystem::path p(path);
    if (p.is_absolute()) {
        return p.lexically_normal().string();
    }
    return (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

std::vector<double> headings(const config::table_view& t, std::string_view key)
{
    auto deg = t.number_array(key, 1, 1000);
    for (double& d : deg) {
        if (d < -180.0 || d > 180.0) {
            std::ostringstream m;
            m << "every heading must be in [-180, 180] deg, got " << d;
            t.fail(key, m.str());
        }
        d *= rad_per_deg;
    }
    return deg;
}

// One [min, max] key of [starts]: two finite numbers, min <= max, both within ±limit (`unit`,
// the file's, for the message). `fallback` when the key is absent.
range read_range(const config::table_view& t, std::string_view key, range fallback, double limit,
    std::string_view unit)
{
    if (!t.has(key)) {
        return fallback;
    }
    const auto v = t.number_array(key, 2, 2);
    std::ostringstream got;
    got << "[" << v[0] << ", " << v[1] << "]";
    if (v[0] > v[1]) {
        t.fail(key, "expected [min, max] with min <= max, got " + got.str());
    }
    if (std::abs(v[0]) > limit || std::abs(v[1]) > limit) {
        std::ostringstream m;
        m << "must lie within [" << -limit << ", " << limit << "] " << unit << ", got "
          << got.str();
        t.fail(key, m.str());
    }
    return {v[0], v[1]};
}

start_box read_starts(const config::table_view& t)
{
    constexpr double inf = std::numeric_limits<double>::infinity(); // positions: any finite
    start_box b; // a missing key keeps the default box's range
    b.given = true;
    b.x_m = read_range(t, "x", b.x_m, inf, "m");
    b.y_m = read_range(t, "y", b.y_m, inf, "m");
    if (t.has("psi_deg")) {
        const range deg = read_range(t, "psi_deg", {}, 360.0, "deg");
        b.psi_rad = {deg.min * rad_per_deg, deg.max * rad_per_deg};
    }
    b.u_mps = read_range(t, "u", b.u_mps, 10.0, "m/s");
    return b;
}

// [berths] tolerance_<condition>: [x_m, y_m, psi_deg], each > 0 (a zero would never dock).
std::optional<absolute_tolerance> read_tolerance(const config::table_view& t, std::string_view key)
{
    if (!t.has(key)) {
        return std::nullopt;
    }
    const auto v = t.number_array(key, 3, 3);
    if (!(v[0] > 0.0 && v[1] > 0.0 && v[2] > 0.0)) {
        t.fail(key, "expected [x_m, y_m, psi_deg], each > 0");
    }
    if (v[2] > 180.0) {
        t.fail(key, "psi_deg must be at most 180 deg");
    }
    return absolute_tolerance{v[0], v[1], v[2] * rad_per_deg};
}

berth_box read_berths(const config::table_view& t)
{
    constexpr double inf = std::numeric_limits<double>::infinity(); // positions: any finite
    berth_box b; // a missing key keeps the default box's range
    b.given = true;
    b.x_m = read_range(t, "x", b.x_m, inf, "m");
    b.y_m = read_range(t, "y", b.y_m, inf, "m");
    if (t.has("psi_deg")) {
        const range deg = read_range(t, "psi_deg", {}, 360.0, "deg");
        b.psi_rad = {deg.min * rad_per_deg, deg.max * rad_per_deg};
    }
    b.tolerance_calm = read_tolerance(t, "tolerance_calm");
    b.tolerance_waves = read_tolerance(t, "tolerance_waves");
    return b;
}

double fraction(const config::table_view& t, std::string_view key, double fallback)
{
    const auto v = t.optional_number(key, config::bound::positive);
    if (v && *v >= 1.0) {
        t.fail(key, "must be a fraction in (0, 1), e.g. 0.05 for 5 %");
    }
    return v.value_or(fallback);
}

void read_waves(const config::table_view& w, const std::string& base_dir, scenario& s)
{
    auto& p = s.waves;
    p.model = w.optional_string("model").value_or(p.model);
    if (p.model != "calm" && p.model != "regular" && p.model != "table" && p.model != "irregular") {
        w.fail("model",
            "unknown wave model '" + p.model + "' (expected calm, regular, table or irregular)");
    }
    p.amplitude_m
        = w.optional_number("amplitude_m", config::bound::non_negative).value_or(p.amplitude_m);
    const auto lambda_m = w.optional_number("wavelength_m", config::bound::positive);
    const auto lambda_l = w.optional_number("lambda_over_l", config::bound::positive);
    if (lambda_m && lambda_l) {
        w.fail("wavelength_m", "give either wavelength_m or lambda_over_l, not both");
    }
    if (lambda_m) {
        p.wavelength_m = *lambda_m;
    }
    if (lambda_l) {
        p.wavelength_over_l = *lambda_l;
        p.wavelength_m = 0.0;
    }
    // Default: the waves travel against the berth's heading, so the final approach is head seas.
    p.direction_rad
        = w.optional_number("direction_deg").value_or(s.goal.psi_rad / rad_per_deg + 180.0)
        * rad_per_deg;
    p.phase_rad = w.optional_number("phase_deg").value_or(0.0) * rad_per_deg;
    p.reflection
        = w.optional_number("reflection", config::bound::non_negative).value_or(p.reflection);
    if (p.reflection > 1.0) {
        w.fail("reflection", "must be in [0, 1]");
    }
    p.drift_yaw_lever = w.optional_number("drift_yaw_lever", config::bound::non_negative)
                            .value_or(p.drift_yaw_lever);
    if (p.drift_yaw_lever > 1.0) {
        w.fail("drift_yaw_lever", "must be in [0, 1] (a fraction of L/2)");
    }
    p.min_encounter_ratio = w.optional_number("min_encounter_ratio", config::bound::positive)
                                .value_or(p.min_encounter_ratio);
    if (p.min_encounter_ratio > 1.0) {
        w.fail("min_encounter_ratio", "must be in (0, 1]");
    }
    p.hs_m = w.optional_number("hs_m", config::bound::non_negative).value_or(p.hs_m);
    p.tp_s = w.optional_number("tp_s", config::bound::positive).value_or(p.tp_s);
    p.gamma = w.optional_number("gamma", config::bound::positive).value_or(p.gamma);
    if (p.gamma < 1.0 || p.gamma > 20.0) {
        w.fail("gamma", "must be in [1, 20]");
    }
    p.components
        = static_cast<int>(w.optional_integer("components", 1, 10000).value_or(p.components));
    if (const auto table = w.optional_string("table")) {
        p.table_path = resolve(base_dir, *table);
    }
    if (p.model == "table" && p.table_path.empty()) {
        w.fail("table", "missing: the table model needs a CSV file (relative to this file)");
    }
    if (p.model == "table" && !std::filesystem::is_regular_file(p.table_path)) {
        w.fail("table", "no such file: " + p.table_path);
    }
    try {
        waves::validate(p);
    } catch (const common::input_error& e) {
        w.fail("", e.what()); // anything the checks above did not already name
    }
}

scenario read(const config::toml_document& doc, const std::string& base_dir)
{
    scenario s;
    s.file = doc.file();
    const auto root = doc.root();

    const auto head = root.table("scenario");
    s.name = head.string("name");
    s.description = head.optional_string("description").value_or("");
    if (const auto ship = head.optional_string("ship")) {
        s.ship_file = resolve(base_dir, *ship);
    }
    if (const auto conds = head.optional_string("conditions")) {
        s.conditions.clear();
        for (const auto part : common::split(*conds, ',')) {
            const auto name = common::trim(part);
            const condition c = name == "calm" ? condition::calm : condition::waves;
            if (name != "calm" && name != "waves") {
                head.fail("conditions",
                    "expected a comma-separated list of calm and waves, got '" + std::string(name)
                        + "'");
            }
            for (const auto seen : s.conditions) {
                if (seen == c) {
                    // Appends, not "'" + std::string: GCC 12 warns falsely (-Wrestrict) there.
                    std::string what(1, '\'');
                    what.append(name).append("' is listed twice");
                    head.fail("conditions", what);
                }
            }
            s.conditions.push_back(c);
        }
    }

    const auto berth_t = root.table("berth");
    s.goal.x_m = berth_t.number("x_m");
    s.goal.y_m = berth_t.number("y_m");
    s.goal.psi_rad = berth_t.number("psi_deg") * rad_per_deg;
    if (const auto box = root.optional_table("berths")) {
        s.berths = read_berths(*box);
    }

    // [start] (one point, a list of headings) and [starts] (a box to draw from) may both be
    // given; either one suffices. Without [start] the heading lists stay empty.
    const auto box = root.optional_table("starts");
    if (box) {
        s.starts = read_starts(*box);
    }
    const auto start = box ? root.optional_table("start") : root.table("start");
    if (start) {
        s.x0_m = start->number("x_m");
        s.y0_m = start->number("y_m");
        s.u0_mps = start->optional_number("u_mps").value_or(0.0);
        const bool common_list = start->has("headings_deg");
        const auto all = common_list ? headings(*start, "headings_deg") : std::vector<double>{};
        s.headings_calm_rad
            = start->has("headings_calm_deg") ? headings(*start, "headings_calm_deg") : all;
        s.headings_waves_rad
            = start->has("headings_waves_deg") ? headings(*start, "headings_waves_deg") : all;
        for (const auto c : s.conditions) {
            if (!box && s.headings(c).empty()) {
                start->fail("headings_deg",
                    std::string("missing: no start headings for ") + std::string(name_of(c))
                        + " runs (give headings_deg or headings_" + std::string(name_of(c))
                        + "_deg, or a [starts] box)");
            }
        }
    }

    if (const auto tol = root.optional_table("tolerance")) {
        s.tolerance_calm = fraction(*tol, "calm", s.tolerance_calm);
        s.tolerance_waves = fraction(*tol, "waves", s.tolerance_waves);
    }

    if (const auto run = root.optional_table("run")) {
        s.dt_s = run->optional_number("dt_s", config::bound::positive).value_or(s.dt_s);
        if (s.dt_s > 10.0) {
            run->fail("dt_s", "must be at most 10 s");
        }
        s.substeps
            = static_cast<int>(run->optional_integer("substeps", 1, 1000).value_or(s.substeps));
        s.time_limit_s = run->optional_number("time_limit_s", config::bound::positive)
                             .value_or(s.time_limit_s);
        s.step_timeout_s = run->optional_number("step_timeout_s", config::bound::positive)
                               .value_or(s.step_timeout_s);
        s.seed = static_cast<std::uint64_t>(
            run->optional_integer("seed", 0, std::numeric_limits<std::int64_t>::max()).value_or(1));
    }

    // The default wave direction depends on the berth, so waves are read after it.
    s.waves.direction_rad = s.goal.psi_rad + std::numbers::pi;
    if (const auto w = root.optional_table("waves")) {
        read_waves(*w, base_dir, s);
    }
    s.waves.seed = s.seed;
    doc.finish();
    return s;
}

} // namespace

std::string_view name_of(condition c)
{
    return c == condition::calm ? "calm" : "waves";
}

scenario load_scenario(const std::string& path)
{
    const auto doc = config::toml_document::from_file(path);
    const auto dir = std::filesystem::path(path).parent_path().string();
    return read(doc, dir.empty() ? "." : dir);
}

scenario parse_scenario(std::string_view text, const std::string& name, const std::string& base_dir)
{
    const auto doc = config::toml_document::from_string(text, name);
    return read(doc, base_dir);
}

waves::hull_box hull_from_ship(const dynamics::ship_params& s)
{
    waves::hull_box h;
    h.rho = s.rho;
    h.g = s.g;
    h.length_m = s.length_m;
    h.breadth_m = s.breadth_m;
    h.draft_m = s.draft_m;
    h.mass_kg = s.mass_kg();
    h.x_g_m = s.x_g_m;
    h.izz_cg_kgm2 = s.izz();
    // The ship file's added mass enters the manoeuvring equations; where it is given, the
    // wave-frequency motion uses the same numbers, otherwise the wave library's estimates.
    h.added_surge_kg = s.added.x_udot > 0.0 ? s.added.x_udot : -1.0;
    h.added_sway_kg = s.added.y_vdot > 0.0 ? s.added.y_vdot : -1.0;
    h.added_yaw_kgm2 = s.added.n_rdot > 0.0 ? s.added.n_rdot : -1.0;
    return h;
}

} // namespace harbour::scenario
