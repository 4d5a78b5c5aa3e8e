#pragma once
// The berth, the docking criterion every commander shares, and the known-good demonstrator
// (LOS + PD + rpm schedule); docs/pilot.md. Pure functions: no messaging, tested directly.

#include "harbour/dynamics/ship.hpp"

namespace harbour::guidance {

// Target berth pose and tolerances as fractions of each target component (paper: 5 % calm,
// 10 % waves). The heading tolerance is tolerance·|ψ_T|, as the paper reads it.
//
// A component's absolute tolerance, when > 0, replaces its fraction: a berth other than the
// paper's is judged by a box of its own size (e.g. the paper's 3.75 m, 1.75 m, 0.75° at any
// berth) rather than by a fraction of where it happens to lie (0° would allow no heading error).
// 0 (the default) keeps the paper's fraction for that component.
struct docking_goal {
    double x_m = 75.0;
    double y_m = 35.0;
    double psi_rad = 0.2617993877991494; // 15°
    double tolerance = 0.05; // fraction (0.05 = 5 %)
    double tolerance_x_m = 0.0; // absolute (m); 0: tolerance·|x_T|
    double tolerance_y_m = 0.0; // absolute (m); 0: tolerance·|y_T|
    double tolerance_psi_rad = 0.0; // absolute (rad); 0: tolerance·|ψ_T|
};

// The half-widths of the docking box of `g` (m, m, rad), whichever way each is given.
struct docking_bounds {
    double x_m = 0, y_m = 0, psi_rad = 0;
};
docking_bounds bounds_of(const docking_goal& g);

struct docking_error {
    double x_m = 0, y_m = 0, psi_rad = 0; // state − goal; ψ wrapped to (−π, π]
};

docking_error error_to(const dynamics::state& s, const docking_goal& g);

// True when |x−x_T| ≤ tol·|x_T|, |y−y_T| ≤ tol·|y_T| and |ψ−ψ_T| ≤ tol·|ψ_T| (ψ wrapped), each
// bound replaced by its absolute tolerance where that is > 0 (bounds_of).
bool is_docked(const dynamics::state& s, const docking_goal& g);

// Wraps an angle to (−π, π].
double wrap_pi(double a);

struct pilot_gains {
    double lookahead_m = 12.0; // LOS look-ahead Δ (m)
    double k_psi = 2.0; // rudder per heading error (rad/rad)
    double k_r = 8.0; // rudder per yaw rate (rad per rad/s, i.e. s)
    double rpm_cruise = 600.0; // rpm far from the berth
    double rpm_min = 250.0; // rpm floor while the berth is ahead
    double slow_down_m = 40.0; // rpm = cruise · d / slow_down_m inside this distance
};

// The demonstrator's law: ψ_d = ψ_T − atan2(cross-track, Δ);
// δ = clamp(−k_ψ(ψ_d − ψ) + k_r r, ±δ_max);
// rpm = clamp(cruise · d / slow_down, min, cruise) while the berth is ahead (d > 0), else 0.
// Cross-track e is the signed distance from the line through the berth at ψ_T (positive to
// starboard of it), d the along-track distance still to go.
dynamics::command pilot_command(
    const dynamics::state& s, const docking_goal& g, const pilot_gains& k, double rudder_max_rad);

} // namespace harbour::guidance
