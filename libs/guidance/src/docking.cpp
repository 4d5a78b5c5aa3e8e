// The docking criterion and the LOS + PD demonstrator (docs/pilot.md). Frames as in ship.hpp:
// earth x north, y east, ψ from north towards east, so "starboard of a line at ψ_T" is the
// direction ψ_T + 90°, i.e. (−sin ψ_T, cos ψ_T) in (x, y).

#include "harbour/guidance/docking.hpp"

#include "harbour/common/error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace harbour::guidance {

double wrap_pi(double a)
{
    constexpr double two_pi = 2.0 * std::numbers::pi;
    // remainder() is exact and lands in [−π, π]; move −π to +π for the half-open (−π, π].
    double r = std::remainder(a, two_pi);
    if (r <= -std::numbers::pi) {
        r += two_pi;
    }
    return r;
}

docking_error error_to(const dynamics::state& s, const docking_goal& g)
{
    return docking_error{s.x - g.x_m, s.y - g.y_m, wrap_pi(s.psi - g.psi_rad)};
}

docking_bounds bounds_of(const docking_goal& g)
{
    // `> 0` rather than `!= 0`: a negative or NaN absolute tolerance (refused by the commanders'
    // goal check) never widens the box.
    return docking_bounds{g.tolerance_x_m > 0.0 ? g.tolerance_x_m : g.tolerance * std::abs(g.x_m),
        g.tolerance_y_m > 0.0 ? g.tolerance_y_m : g.tolerance * std::abs(g.y_m),
        g.tolerance_psi_rad > 0.0 ? g.tolerance_psi_rad : g.tolerance * std::abs(g.psi_rad)};
}

bool is_docked(const dynamics::state& s, const docking_goal& g)
{
    const docking_error e = error_to(s, g);
    const docking_bounds b = bounds_of(g);
    // Inclusive bounds: a boat exactly on the boundary is docked. A NaN error compares false,
    // so a non-finite state never docks.
    return std::abs(e.x_m) <= b.x_m && std::abs(e.y_m) <= b.y_m && std::abs(e.psi_rad) <= b.psi_rad;
}

dynamics::command pilot_command(
    const dynamics::state& s, const docking_goal& g, const pilot_gains& k, double rudder_max_rad)
{
    if (!(std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.psi) && std::isfinite(s.r))) {
        throw common::domain_error("pilot_command: state is not finite (x " + std::to_string(s.x)
            + " m, y " + std::to_string(s.y) + " m, psi " + std::to_string(s.psi) + " rad, r "
            + std::to_string(s.r) + " rad/s)");
    }
    const double c = std::cos(g.psi_rad);
    const double sn = std::sin(g.psi_rad);
    const double dx = s.x - g.x_m; // (m) from the berth, earth frame
    const double dy = s.y - g.y_m;
    const double along_m = dx * c + dy * sn; // along the berth line; < 0 before the berth
    const double cross_m = -dx * sn + dy * c; // > 0 starboard of the line
    const double to_go_m = -along_m;

    // LOS: aim at the point `lookahead` ahead on the line; a boat to starboard steers to port.
    const double psi_d = g.psi_rad - std::atan2(cross_m, k.lookahead_m);
    // Positive δ turns the bow to port (ψ decreasing): a heading error to starboard (ψ_d > ψ)
    // needs negative δ; the k_r term damps the yaw rate.
    const double delta = -k.k_psi * wrap_pi(psi_d - s.psi) + k.k_r * s.r;

    dynamics::command cmd;
    cmd.rudder_rad = std::clamp(delta, -rudder_max_rad, rudder_max_rad);
    cmd.rpm = to_go_m > 0.0
        ? std::clamp(k.rpm_cruise * to_go_m / k.slow_down_m, k.rpm_min, k.rpm_cruise)
        : 0.0;
    return cmd;
}

} // namespace harbour::guidance
