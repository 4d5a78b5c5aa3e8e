#pragma once
// Ship parameters and the 3-DOF state of the plant model (paper Eq. 1–4, Tables 1–2;
// docs/model.md).
// Frames: earth x north, y east, ψ from x towards y (REP-103 style); body x0 forward,
// y0 starboard, origin at midship. SI units and radians throughout.

#include <string>

namespace harbour::dynamics {

// Non-dimensional hull derivatives of Eq. (2), Table 2 with the garbled labels restored.
struct hull_coefficients {
    double x0 = -6.92e-3, xvv = -1.84e-2, xrr = -4.71e-2, xvr = 4.69e-2;
    double yv = -3.46e-2, yvv = -3.70e-2, yr = 2.27e-2, yrr = -1.05e-2, yabsvr = -1.56e-2,
           yvabsr = 2.91e-3;
    double nv = -9.70e-3, nvv = -1.04e-2, nr = -3.05e-3, nrr = -2.79e-3, nabsvr = -3.70e-2,
           nvabsr = 8.08e-3;
};

// Thrust per motor T = k_T · n (Eq. 4 calibrated, docs/model.md).
struct propulsion {
    double pitch_m = 0.4826; // P, face pitch of the propeller (m)
    double apparent_slip = 0.2; // s_A (–)
    double ship_constant = 1.0; // C (–)
    double wake_factor = 1.0; // W_f, Taylor wake factor (–)
    double x_p_m = -4.725; // x_P, longitudinal position of the outboards from midship (m)
    int motors = 2; // identical outboards, both at x_P, both at the same rpm
};

// Actuator limits; commands beyond them are clamped and counted (never silently used).
struct limits {
    double rudder_max_rad = 0.6108652381980153; // |δ| ≤ 35°
    double rpm_min = 0.0; // n ≥ 0 unless astern is enabled (rpm)
    double rpm_max = 1200.0; // (rpm)
};

// Optional added-mass terms (kg, kg·m²), default zero as the paper gives none (docs/model.md).
struct added_mass {
    double x_udot = 0.0; // −X_u̇ ≥ 0 adds to the surge mass
    double y_vdot = 0.0; // −Y_v̇ ≥ 0 adds to the sway mass
    double n_rdot = 0.0; // −N_ṙ ≥ 0 adds to the yaw inertia
};

// Where the GNSS antenna sits, from midship in the body frame (m). The plant model does not use
// it; the navigation estimator moves a fix from the antenna to midship with it
// (docs/navigation.md, "The estimator"). Zero: the antenna is at midship.
struct antenna_position {
    double x_m = 0.0; // forward of midship, body x0 (m)
    double y_m = 0.0; // to starboard of the centre line, body y0 (m)
};

struct ship_params {
    std::string name = "planing-9m45"; // for logs and reports only
    double rho = 1025.0; // water density (kg/m³)
    double g = 9.81; // gravity (m/s²)
    double length_m = 9.45; // L
    double breadth_m = 3.05; // B
    double draft_m = 0.939; // T
    double displacement_m3 = 5.172; // ∇; mass m = ρ∇
    double x_g_m = -1.77; // x_G from midship, aft negative (m)
    double izz_kgm2 = 0.0; // I_zz about the CG; ≤ 0 means m (0.25 L)² (the paper gives none)
    hull_coefficients hull{};
    propulsion prop{};
    limits lim{};
    added_mass added{};
    antenna_position antenna{};

    double mass_kg() const { return rho * displacement_m3; }
    double izz() const
    {
        return izz_kgm2 > 0.0 ? izz_kgm2 : mass_kg() * (0.25 * length_m) * (0.25 * length_m);
    }
    // k_T (N/rpm) = 13.5e−5 · P · m · (1 − s_A) / (C² W_f)
    double k_t() const
    {
        return 13.5e-5 * prop.pitch_m * mass_kg() * (1.0 - prop.apparent_slip)
            / (prop.ship_constant * prop.ship_constant * prop.wake_factor);
    }
};

// Earth-frame pose and body-frame velocity.
struct state {
    double x = 0.0; // north (m)
    double y = 0.0; // east (m)
    double psi = 0.0; // heading from north towards east (rad)
    double u = 0.0; // surge, body x0 forward (m/s)
    double v = 0.0; // sway, body y0 starboard (m/s)
    double r = 0.0; // yaw rate (rad/s)
};

// What a commander sets: thrust-vector angle δ of Eq. (3) and the rpm of every motor.
struct command {
    double rudder_rad = 0.0; // δ; positive turns the bow to port
    double rpm = 0.0; // n per motor (rev/min)
};

// External (wave) force in the body frame, held over a step.
struct body_force {
    double x_n = 0.0; // surge (N)
    double y_n = 0.0; // sway (N)
    double n_nm = 0.0; // yaw moment about midship (N·m)
};

} // namespace harbour::dynamics
