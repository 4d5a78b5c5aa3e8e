#pragma once
// What every regular component needs, whatever gives its force coefficients: where the ship is
// in the wave (phase at midship, encounter angle and frequency) and the linear wave-frequency
// response to a first-order force. Private to libs/waves.

#include "harbour/waves/hull.hpp"
#include "harbour/waves/types.hpp"

namespace harbour::waves::detail {

// Throws common::domain_error when any pose or velocity component is not finite.
void check_motion(const ship_pose& pose, const ship_velocity& vel);

double wrap_pi(double a);

struct encounter {
    double beta_rad = 0; // χ − ψ wrapped to (−π, π]
    double theta_rad = 0; // phase of ζ at midship: k (x cosχ + y sinχ) − ω t + φ
    double omega_e = 0; // ω − k (u cosβ + v sinβ), signed (rad/s)
};

encounter encounter_of(const ship_pose& pose, const ship_velocity& vel, double k, double omega,
    double direction_rad, double phase_rad, double t_s);

// η = −M⁻¹ F / ω², ω = max(|ω_e|, floor): surge alone, sway and yaw through the 2×2 rigid-body
// coupling m x_G about midship.
displacement3 displacement_of(
    const force3& f, const wave_frequency_inertia& m, double omega_e, double omega_floor);

} // namespace harbour::waves::detail
