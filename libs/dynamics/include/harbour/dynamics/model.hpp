#pragma once
// The 3-DOF maneuvering model (DESIGN.md §5) and its fixed-step RK4 integrator.

#include "harbour/dynamics/ship.hpp"

#include <cstdint>

namespace harbour::dynamics {

// Time derivative of the state: (ẋ, ẏ, ψ̇, u̇, v̇, ṙ) in the same units as state per second.
struct state_rate {
    double x = 0, y = 0, psi = 0, u = 0, v = 0, r = 0;
};

// What the limits did to a command: the command actually applied and whether it was clamped.
struct applied_command {
    command cmd {};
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
    ship_params params_;
    clamp_counters counters_ {};
    // Precomputed constants of the inverse mass matrix and force scales.
};

} // namespace harbour::dynamics
