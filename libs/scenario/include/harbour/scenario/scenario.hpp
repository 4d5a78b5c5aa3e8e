#pragma once
// A campaign scenario (deploy/scenarios/*.toml, documented in deploy/scenarios/paper-table3.toml
// and docs/waves.md): which conditions to run, from which start headings (or from which box of
// random start states, starts.hpp), to which berth (or to berths drawn from which box,
// berths.hpp) with which tolerance per condition, with which run settings and waves.

#include "harbour/dynamics/ship.hpp"
#include "harbour/scenario/berths.hpp"
#include "harbour/scenario/starts.hpp"
#include "harbour/waves/hull.hpp"
#include "harbour/waves/wave_model.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::scenario {

enum class condition { calm, waves };

std::string_view name_of(condition c); // "calm", "waves"

struct scenario {
    std::string file; // where it was read from ("" if built in code)
    std::string name; // [scenario] name
    std::string description; // [scenario] description (may be empty)
    std::vector<condition> conditions{condition::calm, condition::waves};
    // Start pose of every run; the headings differ per condition when the file says so.
    double x0_m = 0.0, y0_m = 0.0;
    double u0_mps = 0.0; // initial surge (m/s); the paper starts at rest
    std::vector<double> headings_calm_rad; // empty when a [starts] box replaces [start]
    std::vector<double> headings_waves_rad;
    // [starts]: the box random starts are drawn from (draw_starts); the default box, with
    // given = false, when the file has none.
    start_box starts{};
    berth goal{};
    // [berths]: the box random berths are drawn from (draw_berths); the default box, with
    // given = false, when the file has none.
    berth_box berths{};
    double tolerance_calm = 0.05; // fraction of each berth component (paper: 5 %)
    double tolerance_waves = 0.10; // (paper: 10 %)
    // Run settings carried in RunControl.
    double dt_s = 0.1;
    int substeps = 10;
    double time_limit_s = 600.0;
    double step_timeout_s = 2.0;
    std::uint64_t seed = 1;
    waves::wave_params waves{}; // direction defaults to the berth heading + 180°
    std::optional<std::string> ship_file; // absolute, when the scenario names one

    double tolerance(condition c) const
    {
        return c == condition::calm ? tolerance_calm : tolerance_waves;
    }
    // The absolute tolerance a drawn berth is judged by (berths.hpp): [berths]
    // tolerance_<condition> when given, else tolerance(c) of each component of `goal`.
    absolute_tolerance drawn_berth_tolerance(condition c) const
    {
        const auto& given = c == condition::calm ? berths.tolerance_calm : berths.tolerance_waves;
        return given ? *given : fraction_of(goal, tolerance(c));
    }
    const std::vector<double>& headings(condition c) const
    {
        return c == condition::calm ? headings_calm_rad : headings_waves_rad;
    }
};

// Loads and checks a scenario file. Throws common::config_error "FILE:LINE: KEY: PROBLEM" on a
// syntax error, a missing or unknown key, a wrong type, a non-finite or out-of-range value, or a
// wave parameter the wave models refuse. Relative paths in it (waves.table, scenario.ship) are
// resolved against the file's directory.
scenario load_scenario(const std::string& path);

// The same from text; `name` stands for the file in messages, `base_dir` resolves relative paths.
scenario parse_scenario(
    std::string_view text, const std::string& name, const std::string& base_dir = ".");

// The default scenario file under the share directory (the paper's Table 3).
inline constexpr std::string_view default_scenario_relative = "scenarios/paper-table3.toml";

// The wave models' view of a ship: its box L×B×T, mass, x_G, I_zz, and its added mass where the
// ship file gives one (otherwise the wave library's documented estimates).
waves::hull_box hull_from_ship(const dynamics::ship_params& s);

} // namespace harbour::scenario
