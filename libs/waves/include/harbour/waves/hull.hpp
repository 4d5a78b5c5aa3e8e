#pragma once
// The hull as the wave models see it: a box L×B×T (for the first-order Froude–Krylov force and
// the drift's projected areas) plus the rigid-body and added inertia of the wave-frequency motion.
// Frames: body x0 forward, y0 starboard, origin at midship on the still waterline.

namespace harbour::waves {

struct hull_box {
    double rho = 1025.0; // water density (kg/m³)
    double g = 9.81; // gravity (m/s²)
    double length_m = 9.45; // L of the box (m)
    double breadth_m = 3.05; // B of the box (m)
    double draft_m = 0.939; // T of the box (m)
    double mass_kg = 1025.0 * 5.172; // ship mass m = ρ∇ (kg), NOT the box's ρLBT
    double x_g_m = -1.77; // centre of gravity from midship, aft negative (m)
    double izz_cg_kgm2 = 0.0; // I_zz about the CG; ≤ 0 means m (0.25 L)² as the plant does
    // Added mass of the wave-frequency motion (kg, kg·m² about midship). Negative means "use the
    // default estimate" of default_added_mass() (docs/waves.md, "Added mass").
    double added_surge_kg = -1.0;
    double added_sway_kg = -1.0;
    double added_yaw_kgm2 = -1.0;
};

// Effective inertia of the linear wave-frequency motion (mass plus added mass), about midship.
struct wave_frequency_inertia {
    double surge_kg = 0; // m + A11
    double sway_kg = 0; // m + A22
    double sway_yaw_kgm = 0; // m x_G: sway–yaw coupling of the rigid body about midship
    double yaw_kgm2 = 0; // I_zz(CG) + m x_G² + A66
};

// The default added-mass estimates used when a hull gives none (all ≥ 0):
//   A11 = 2.7 ρ ∇^{5/3} / L²                       (Söding's surge estimate)
//   A22 = ½ρL³ · π (T/L)² (1 + 0.16 C_B B/T − 5.1 (B/L)²)   (Clarke 1983, −Y'_v̇), C_B = ∇/(LBT)
//   A66 = A22 L² / 12                              (strip theory, uniform sections along L)
// Each is floored at zero so an out-of-range hull cannot produce negative inertia.
struct added_mass_estimate {
    double surge_kg = 0, sway_kg = 0, yaw_kgm2 = 0;
};
added_mass_estimate default_added_mass(const hull_box& h);

// Throws common::input_error naming the field when a hull value is non-finite or not physical.
void validate(const hull_box& h);

// Mass plus added mass about midship (validates h first).
wave_frequency_inertia inertia_of(const hull_box& h);

} // namespace harbour::waves
