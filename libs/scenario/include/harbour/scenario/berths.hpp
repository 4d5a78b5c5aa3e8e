#pragma once
// Berths: the one a scenario docks at ([berth]), the box random berths are drawn from
// ([berths]), the CLI spec "random[:SEED]", the draw itself, and the absolute tolerance a drawn
// berth is judged by. The draw has the properties of draw_starts (starts.hpp): the same bits on
// every platform, berth i independent of how many are drawn; it uses a generator stream of its
// own, so the same SEED given to --starts and --berths does not tie a berth to its start.
//
// Why absolute tolerances for drawn berths: the paper's criterion is a fraction of each target
// component (5 % of 75 m, 35 m, 15°), which for another berth is another box — 0.25° at a 5°
// berth, nothing at all at 0°. A drawn berth is instead judged by the box the scenario's own
// berth is judged by: fraction × |scenario berth component| (paper, calm: 3.75 m, 1.75 m, 0.75°),
// unless [berths] gives its own.

#include "harbour/scenario/starts.hpp"

#include <cstddef>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

namespace harbour::scenario {

struct berth {
    double x_m = 75.0; // north (m)
    double y_m = 35.0; // east (m)
    double psi_rad = 0.2617993877991494; // heading (rad), 15°
};

// Half-widths of the docking box around a berth: docked when |x − x_T| ≤ x_m, |y − y_T| ≤ y_m
// and |wrap(ψ − ψ_T)| ≤ psi_rad.
struct absolute_tolerance {
    double x_m = 0.0; // (m)
    double y_m = 0.0; // (m)
    double psi_rad = 0.0; // (rad)
};

// The box berths are drawn from, uniformly and independently per component. The defaults, used
// when a scenario has no [berths] table, surround the paper's berth (75 m, 35 m, 15°): ±20 m in
// x and y, ±30° in heading. (With ±45° the demonstrator itself overshoots some berths whose
// heading is far from the bearing it arrives on; docs/usage.md.)
struct berth_box {
    range x_m{55.0, 95.0}; // north (m)
    range y_m{15.0, 55.0}; // east (m)
    range psi_rad{-std::numbers::pi / 12.0, std::numbers::pi / 4.0}; // heading (rad), −15°…45°
    // [berths] tolerance_calm / tolerance_waves; absent: derived from the scenario's own berth.
    std::optional<absolute_tolerance> tolerance_calm;
    std::optional<absolute_tolerance> tolerance_waves;
    bool given = false; // the scenario file had a [berths] table
};

// "random[:SEED]" as typed after --berths.
struct berth_spec {
    std::uint64_t seed = 0; // SEED; 0 and meaningless unless seed_given
    bool seed_given = false; // false: the caller picks the seed (and documents which)
};

// Parses a --berths value. Throws common::input_error with one line starting "--berths: " on
// anything but "random" or "random:SEED" (SEED an integer in [0, 2^64 − 1]).
berth_spec parse_berth_spec(std::string_view text);

// n berths drawn uniformly from `box`, from std::mt19937_64 seeded with a fixed mix of `seed`
// (not `seed` itself: see the header comment). Berth i consumes draws 3i … 3i + 2 (x, y, psi),
// so the first k of n berths are the k berths of a draw of k. Throws common::domain_error on a
// non-finite bound or min > max.
std::vector<berth> draw_berths(const berth_box& box, std::size_t n, std::uint64_t seed);

// The absolute tolerance of a berth that is `fraction` of each component of `reference`
// (fraction × |x|, |y|, |ψ|): the paper's criterion at the paper's berth.
absolute_tolerance fraction_of(const berth& reference, double fraction);

} // namespace harbour::scenario
