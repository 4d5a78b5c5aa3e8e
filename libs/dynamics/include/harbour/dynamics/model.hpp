#pragma once
// The 3-DOF maneuvering model (docs/model.md) and its fixed-step RK4 integrator.

#include "harbour/dynamics/ship.hpp"

#include <cstdint>

namespace harbour::dynamics {

// Time derivative of the state: (ẋ, ẏ, ψ̇, u̇, v̇, ṙ) in the same units as state per second.
struct state_rate {
    double x = 0, y = 0, psi = 0, u = 0, v = 0, r = 0;
};

// What the limits did to a command: the command actually applied and whether it was clamped.
struct applied_command {
    command cmd{};
    bool rudder_clamped = false;
    bool rpm_clamped = false;
};

// Counts of clamped commands since construction (or reset_counters()).
struct clamp_counters {
    std::uint64_t rudder = 0;
    std::uint64_t rpm = 0;
    std::uint64_t commands = 0; // every command seen
};

class plant_model {
public:
    // Throws common::input_error if the parameters are not physical (mass ≤ 0, L ≤ 0, …).
    // Added mass (ship_params::added, default zero) enters in the MMG way: m + m_x, m + m_y
    // and I_zz + m x_G² + J_z on the diagonal, and (m + m_y) v r, (m + m_x) u r in the
    // Coriolis terms (docs/model.md). Copyable; holds no resources.
    explicit plant_model(ship_params params);

    const ship_params& params() const { return params_; }

    // Clamps a command to the ship's limits. Throws common::domain_error if it is not finite.
    applied_command limit(const command& c) const;

    // Right-hand side of Eq. (1) solved for the accelerations; no limits applied.
    state_rate derivative(const state& s, const command& c, const body_force& f) const;

    // Integrates [t, t+dt] with `substeps` RK4 steps holding c and f constant (zero-order hold).
    // The command is clamped first and the clamp counted. Throws common::domain_error on a
    // non-finite state, command or force, and on a non-finite result.
    state step(const state& s, const command& c, const body_force& f, double dt_s, int substeps);

    const clamp_counters& counters() const { return counters_; }
    void reset_counters() { counters_ = {}; }

private:
    // Propulsion plus external force in the body frame, constant over a step (zero-order hold).
    struct held_force {
        double x = 0.0; // surge (N)
        double y = 0.0; // sway (N)
        double n = 0.0; // yaw moment about midship (N·m)
    };
    held_force hold(const command& applied, const body_force& f) const;
    // The right-hand side without checks: the RK4 hot path.
    state_rate derivative_(const state& s, const held_force& h) const;

    ship_params params_;
    clamp_counters counters_{};
    // Precomputed constants of the inverse mass matrix and force scales.
    double length_ = 0.0; // L (m)
    double force_scale_ = 0.0; // ½ρL² (kg/m)
    double moment_scale_ = 0.0; // ½ρL³ (kg)
    double mass_surge_ = 0.0; // m + m_x (kg)
    double mass_sway_ = 0.0; // m + m_y (kg)
    double m_xg_ = 0.0; // m x_G (kg·m)
    double inv_mass_surge_ = 0.0; // 1 / (m + m_x) (1/kg)
    double inv_aa_ = 0.0, inv_ab_ = 0.0, inv_bb_ = 0.0; // inverse of the sway-yaw mass block
    double k_t_total_ = 0.0; // k_T times the number of motors (N/rpm)
    double x_p_ = 0.0; // x_P (m)
};

} // namespace harbour::dynamics
