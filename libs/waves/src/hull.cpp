#include "harbour/waves/hull.hpp"

#include "harbour/common/error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace harbour::waves {

namespace {

void require_positive(double value, const char* name)
{
    if (!std::isfinite(value) || value <= 0.0) {
        throw common::input_error(std::string("hull ") + name + " must be a finite number > 0, got "
            + std::to_string(value));
    }
}

void require_finite(double value, const char* name)
{
    if (!std::isfinite(value)) {
        throw common::input_error(std::string("hull ") + name + " must be finite");
    }
}

double izz_cg(const hull_box& h)
{
    const double k = 0.25 * h.length_m;
    return h.izz_cg_kgm2 > 0.0 ? h.izz_cg_kgm2 : h.mass_kg * k * k;
}

} // namespace

void validate(const hull_box& h)
{
    require_positive(h.rho, "rho");
    require_positive(h.g, "g");
    require_positive(h.length_m, "length_m");
    require_positive(h.breadth_m, "breadth_m");
    require_positive(h.draft_m, "draft_m");
    require_positive(h.mass_kg, "mass_kg");
    require_finite(h.x_g_m, "x_g_m");
    require_finite(h.izz_cg_kgm2, "izz_cg_kgm2");
    require_finite(h.added_surge_kg, "added_surge_kg");
    require_finite(h.added_sway_kg, "added_sway_kg");
    require_finite(h.added_yaw_kgm2, "added_yaw_kgm2");
}

added_mass_estimate default_added_mass(const hull_box& h)
{
    const double L = h.length_m, B = h.breadth_m, T = h.draft_m;
    const double volume = h.mass_kg / h.rho;
    const double cb = volume / (L * B * T);
    added_mass_estimate a;
    a.surge_kg = std::max(0.0, 2.7 * h.rho * std::pow(volume, 5.0 / 3.0) / (L * L));
    const double y_vdot_nd = std::numbers::pi * (T / L) * (T / L)
        * (1.0 + 0.16 * cb * B / T - 5.1 * (B / L) * (B / L));
    a.sway_kg = std::max(0.0, 0.5 * h.rho * L * L * L * y_vdot_nd);
    a.yaw_kgm2 = a.sway_kg * L * L / 12.0;
    return a;
}

wave_frequency_inertia inertia_of(const hull_box& h)
{
    validate(h);
    const auto est = default_added_mass(h);
    const double a11 = h.added_surge_kg >= 0.0 ? h.added_surge_kg : est.surge_kg;
    const double a22 = h.added_sway_kg >= 0.0 ? h.added_sway_kg : est.sway_kg;
    const double a66 = h.added_yaw_kgm2 >= 0.0 ? h.added_yaw_kgm2 : est.yaw_kgm2;
    wave_frequency_inertia m;
    m.surge_kg = h.mass_kg + a11;
    m.sway_kg = h.mass_kg + a22;
    m.sway_yaw_kgm = h.mass_kg * h.x_g_m;
    m.yaw_kgm2 = izz_cg(h) + h.mass_kg * h.x_g_m * h.x_g_m + a66;
    return m;
}

} // namespace harbour::waves
