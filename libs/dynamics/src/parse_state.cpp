#include "harbour/dynamics/parse_state.hpp"

#include "harbour/common/parse.hpp"

#include <numbers>

namespace harbour::dynamics {

state parse_initial_state(std::string_view text, std::string_view what)
{
    const auto f
        = common::parse_number_list(text, what, {3, 6}, "X_M,Y_M,PSI_DEG[,U_M_S,V_M_S,R_DEG_S]");
    constexpr double rad_per_deg = std::numbers::pi / 180.0;
    state s;
    s.x = f[0];
    s.y = f[1];
    s.psi = f[2] * rad_per_deg;
    if (f.size() == 6) {
        s.u = f[3];
        s.v = f[4];
        s.r = f[5] * rad_per_deg;
    }
    return s;
}

} // namespace harbour::dynamics
