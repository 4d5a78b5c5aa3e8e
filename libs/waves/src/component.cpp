#include "component.hpp"

#include "harbour/common/error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace harbour::waves::detail {

void check_motion(const ship_pose& pose, const ship_velocity& vel)
{
    if (!std::isfinite(pose.x_m) || !std::isfinite(pose.y_m) || !std::isfinite(pose.psi_rad)
        || !std::isfinite(vel.u_mps) || !std::isfinite(vel.v_mps) || !std::isfinite(vel.r_radps)) {
        throw common::domain_error("wave model: non-finite ship pose or velocity");
    }
}

double wrap_pi(double a)
{
    constexpr double two_pi = 2.0 * std::numbers::pi;
    a = std::remainder(a, two_pi); // [−π, π]
    return a <= -std::numbers::pi ? a + two_pi : a;
}

encounter encounter_of(const ship_pose& pose, const ship_velocity& vel, double k, double omega,
    double direction_rad, double phase_rad, double t_s)
{
    encounter e;
    e.beta_rad = wrap_pi(direction_rad - pose.psi_rad);
    e.theta_rad = k * (pose.x_m * std::cos(direction_rad) + pose.y_m * std::sin(direction_rad))
        - omega * t_s + phase_rad;
    // The ship's velocity component along the wave direction, from the body frame.
    const double along = vel.u_mps * std::cos(e.beta_rad) + vel.v_mps * std::sin(e.beta_rad);
    e.omega_e = omega - k * along;
    return e;
}

displacement3 displacement_of(
    const force3& f, const wave_frequency_inertia& m, double omega_e, double omega_floor)
{
    const double w = std::max(std::abs(omega_e), omega_floor);
    const double w2 = w * w;
    displacement3 d;
    d.surge_m = -f.x_n / (m.surge_kg * w2);
    // [M22 m x_G; m x_G I66] [η2; η6] = −[Y; N] / ω²; the determinant is > 0 because I66 includes
    // m x_G² plus the positive I_zz(CG) and added inertia.
    const double det = m.sway_kg * m.yaw_kgm2 - m.sway_yaw_kgm * m.sway_yaw_kgm;
    d.sway_m = -(m.yaw_kgm2 * f.y_n - m.sway_yaw_kgm * f.n_nm) / (det * w2);
    d.yaw_rad = -(m.sway_kg * f.n_nm - m.sway_yaw_kgm * f.y_n) / (det * w2);
    return d;
}

} // namespace harbour::waves::detail
