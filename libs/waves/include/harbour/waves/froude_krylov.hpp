#pragma once
// Closed forms of the regular-wave forces on the box hull (docs/waves.md has the derivation).
//
// Incident deep-water wave travelling towards earth direction χ, wavenumber k, ω² = g k:
//   ζ(x, y, t) = a cos(k (x cosχ + y sinχ) − ω t + φ),   p_dyn = ρ g a e^{kz} cos(…), z ≤ 0 up.
// θ is the phase of ζ at midship; β = χ − ψ the encounter angle (π = head seas).

#include "harbour/waves/hull.hpp"
#include "harbour/waves/types.hpp"

namespace harbour::waves {

// First-order Froude–Krylov force on the box per metre of wave amplitude, split by phase:
//   X(θ) = a · x_sin · sin θ,  Y(θ) = a · y_sin · sin θ,  N(θ) = a · n_cos · cos θ
// (integral of −p n over the four vertical sides of the mean wetted box; the bottom only
// contributes a vertical force). Units N/m, N/m, N·m/m. Requires k > 0 and finite β.
struct fk_unit {
    double x_sin = 0.0;
    double y_sin = 0.0;
    double n_cos = 0.0;
};
fk_unit froude_krylov_box_unit(const hull_box& h, double wavenumber_radpm, double beta_rad);

// The force for amplitude a (m) at midship phase θ (rad).
force3 froude_krylov_box(const hull_box& h, double amplitude_m, double wavenumber_radpm,
    double beta_rad, double theta_rad);

// Second-order mean drift: ½ ρ g a² C_r (B|cosβ| + L|sinβ|) along the wave direction, in the
// body frame (X = F cosβ, Y = F sinβ). Its yaw moment about midship is zero when each face's
// reflection acts at the face centre (the bow/stern and side contributions cancel exactly for a
// box); yaw_lever shifts the centre of pressure of the side part by lever · L/2 · |cosβ| towards
// the weather end (shadowing of the lee end), which turns the bow away from the waves.
force3 mean_drift(const hull_box& h, double amplitude_m, double reflection, double beta_rad,
    double yaw_lever = 0.0);

// Helpers of the closed form, exposed for the tests: sin(x)/x, and
// ∫_{−h}^{h} ξ sin(k ξ) dξ = 2 (sin kh − kh cos kh) / k², both stable near zero.
double sinc(double x);
double first_moment_sin(double k, double h);

} // namespace harbour::waves
