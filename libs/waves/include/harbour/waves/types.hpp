#pragma once
// Value types shared by every wave model. Frames (REP-103 style, as the plant): earth x north,
// y east, heading ψ from x towards y; body x0 forward, y0 starboard, origin at midship.

namespace harbour::waves {

// Earth-frame pose of midship.
struct ship_pose {
    double x_m = 0.0; // north (m)
    double y_m = 0.0; // east (m)
    double psi_rad = 0.0; // heading from north towards east (rad)
};

// Body-frame velocity.
struct ship_velocity {
    double u_mps = 0.0; // surge, body x0 forward (m/s)
    double v_mps = 0.0; // sway, body y0 starboard (m/s)
    double r_radps = 0.0; // yaw rate, positive bow to starboard (rad/s)
};

// Force and moment in the body frame; the moment is about the vertical axis through midship,
// positive bow to starboard (the sense of r).
struct force3 {
    double x_n = 0.0; // surge (N)
    double y_n = 0.0; // sway (N)
    double n_nm = 0.0; // yaw (N·m)
};

// First-order wave-frequency displacement, body frame, superposed on the published pose.
struct displacement3 {
    double surge_m = 0.0; // along body x0 (m)
    double sway_m = 0.0; // along body y0 (m)
    double yaw_rad = 0.0; // about the vertical, positive bow to starboard (rad)
};

// What a model returns for one pose, velocity and time.
struct wave_response {
    force3 mean; // second-order mean drift: enters the equations of motion
    force3 first_order; // first-order Froude–Krylov force (diagnostic; not in the EOM)
    displacement3 eta; // η_wf = −F₁ / (M_eff ω_e²): superposed on the published pose
    double encounter_angle_rad = 0.0; // β = χ − ψ of the dominant wave, wrapped to (−π, π];
                                      // π is head seas, 0 following, +π/2 waves towards stbd
    double encounter_frequency_radps = 0.0; // |ω − k (u cosβ + v sinβ)| of the dominant wave
};

} // namespace harbour::waves
