#include "component.hpp"
#include "harbour/common/error.hpp"
#include "harbour/waves/models.hpp"

#include <cmath>
#include <numbers>

namespace harbour::waves {

wave_response calm_waves::evaluate(
    const ship_pose& pose, const ship_velocity& vel, common::sim_time) const
{
    detail::check_motion(pose, vel);
    return wave_response{};
}

regular_waves::regular_waves(const wave_params& p, const hull_box& h)
    : p_(p)
    , hull_(h)
    , inertia_(inertia_of(h))
    , k_(0.0)
    , omega_(0.0)
{
    wave_params as_regular = p;
    as_regular.model = "regular";
    validate(as_regular);
    k_ = 2.0 * std::numbers::pi / wavelength_of(p, h);
    omega_ = std::sqrt(h.g * k_); // deep-water dispersion ω² = g k
}

double regular_waves::elevation(double x_m, double y_m, common::sim_time t) const
{
    return p_.amplitude_m
        * std::cos(k_ * (x_m * std::cos(p_.direction_rad) + y_m * std::sin(p_.direction_rad))
            - omega_ * t.seconds() + p_.phase_rad);
}

wave_response regular_waves::evaluate(
    const ship_pose& pose, const ship_velocity& vel, common::sim_time t) const
{
    detail::check_motion(pose, vel);
    const auto e
        = detail::encounter_of(pose, vel, k_, omega_, p_.direction_rad, p_.phase_rad, t.seconds());
    wave_response out;
    out.encounter_angle_rad = e.beta_rad;
    out.encounter_frequency_radps = std::abs(e.omega_e);
    out.first_order = froude_krylov_box(hull_, p_.amplitude_m, k_, e.beta_rad, e.theta_rad);
    out.mean = mean_drift(hull_, p_.amplitude_m, p_.reflection, e.beta_rad, p_.drift_yaw_lever);
    out.eta = detail::displacement_of(
        out.first_order, inertia_, e.omega_e, p_.min_encounter_ratio * omega_);
    return out;
}

} // namespace harbour::waves
