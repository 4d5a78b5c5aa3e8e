#include "component.hpp"
#include "harbour/common/error.hpp"
#include "harbour/waves/models.hpp"

#include <cmath>

namespace harbour::waves {

irregular_waves::irregular_waves(const wave_params& p, const hull_box& h)
    : p_(p)
    , hull_(h)
    , inertia_(inertia_of(h))
    , spectrum_(p.hs_m, p.tp_s, p.gamma, h.g)
{
    wave_params as_irregular = p;
    as_irregular.model = "irregular";
    validate(as_irregular);
    components_ = realise(spectrum_, p.components, p.seed, h.g);
    for (const auto& c : components_) {
        amplitude_sq_sum_ += c.amplitude_m * c.amplitude_m;
    }
}

double irregular_waves::elevation(double x_m, double y_m, common::sim_time t) const
{
    const double along = x_m * std::cos(p_.direction_rad) + y_m * std::sin(p_.direction_rad);
    const double ts = t.seconds();
    double zeta = 0.0;
    for (const auto& c : components_) {
        zeta += c.amplitude_m
            * std::cos(c.wavenumber_radpm * along - c.omega_radps * ts + c.phase_rad);
    }
    return zeta;
}

wave_response irregular_waves::evaluate(
    const ship_pose& pose, const ship_velocity& vel, common::sim_time t) const
{
    detail::check_motion(pose, vel);
    wave_response out;
    const double ts = t.seconds();
    for (const auto& c : components_) {
        const auto e = detail::encounter_of(
            pose, vel, c.wavenumber_radpm, c.omega_radps, p_.direction_rad, c.phase_rad, ts);
        const force3 f
            = froude_krylov_box(hull_, c.amplitude_m, c.wavenumber_radpm, e.beta_rad, e.theta_rad);
        const displacement3 d = detail::displacement_of(
            f, inertia_, e.omega_e, p_.min_encounter_ratio * c.omega_radps);
        out.first_order.x_n += f.x_n;
        out.first_order.y_n += f.y_n;
        out.first_order.n_nm += f.n_nm;
        out.eta.surge_m += d.surge_m;
        out.eta.sway_m += d.sway_m;
        out.eta.yaw_rad += d.yaw_rad;
        out.encounter_angle_rad = e.beta_rad; // one direction: the same for every component
    }
    // Report the encounter frequency of the spectral peak (the dominant wave).
    const double kp = spectrum_.peak_radps() * spectrum_.peak_radps() / hull_.g;
    const double along = vel.u_mps * std::cos(out.encounter_angle_rad)
        + vel.v_mps * std::sin(out.encounter_angle_rad);
    out.encounter_frequency_radps = std::abs(spectrum_.peak_radps() - kp * along);
    if (components_.empty()) {
        out.encounter_angle_rad = detail::wrap_pi(p_.direction_rad - pose.psi_rad);
    }
    // Mean drift of each component is ½ρg a_i² C_r (…) with the same β: their sum is the drift of
    // one wave with a² = Σ a_i².
    out.mean = mean_drift(hull_, std::sqrt(amplitude_sq_sum_), p_.reflection,
        out.encounter_angle_rad, p_.drift_yaw_lever);
    return out;
}

} // namespace harbour::waves
