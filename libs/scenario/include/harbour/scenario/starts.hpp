#pragma once
// Random start states for a campaign: the box a scenario's [starts] table gives, the CLI spec
// "random:N[:SEED]" and the draw itself. The draw is the same on every platform and compiler
// (a standard-specified generator, our own mapping to [0, 1)), and start i does not depend on how
// many are drawn, so a campaign of 1000 starts extends one of 10 instead of replacing it.

#include "harbour/dynamics/ship.hpp"

#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string_view>
#include <vector>

namespace harbour::scenario {

// A closed interval [min, max] of one start-state component; min == max fixes it.
struct range {
    double min = 0.0;
    double max = 0.0;
};

// The box start states are drawn from, uniformly and independently per component. The defaults
// are the box used when a scenario has no [starts] table.
struct start_box {
    range x_m{-10.0, 10.0}; // north (m)
    range y_m{-10.0, 10.0}; // east (m)
    range psi_rad{-std::numbers::pi / 2.0, std::numbers::pi / 2.0}; // heading (rad), ±90°
    range u_mps{0.0, 0.0}; // surge (m/s); the default box starts at rest
    bool given = false; // the scenario file had a [starts] table
};

// "random:N[:SEED]" as typed after --starts.
struct start_spec {
    std::size_t count = 0; // N, in [1, 1'000'000]
    std::uint64_t seed = 0; // SEED; 0 and meaningless unless seed_given
    bool seed_given = false; // false: the caller uses the scenario's [run] seed
};

// Parses a --starts value. Throws common::input_error with one line starting "--starts: " on
// anything but "random:N" or "random:N:SEED" (N an integer in [1, 1'000'000], SEED an integer in
// [0, 2^64 − 1]).
start_spec parse_start_spec(std::string_view text);

// n start states drawn uniformly from `box` (x, y, psi, u; v = r = 0), from std::mt19937_64
// seeded with `seed`. Start i consumes draws 4i … 4i + 3 (x, y, psi, u, always all four), so
// the first k of n starts are the k starts of a draw of k, and a change to one range leaves the
// other components unchanged. Throws common::domain_error on a non-finite bound or min > max.
std::vector<dynamics::state> draw_starts(const start_box& box, std::size_t n, std::uint64_t seed);

} // namespace harbour::scenario
