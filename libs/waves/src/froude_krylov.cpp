#include "harbour/waves/froude_krylov.hpp"

#include "harbour/common/error.hpp"

#include <cmath>

namespace harbour::waves {

double sinc(double x)
{
    // Below 1e-4 the series 1 − x²/6 is exact to double precision; sin(x)/x loses nothing either,
    // but 0/0 at x = 0 must not happen.
    if (std::abs(x) < 1e-4) {
        return 1.0 - x * x / 6.0;
    }
    return std::sin(x) / x;
}

double first_moment_sin(double k, double h)
{
    const double kh = k * h;
    if (std::abs(kh) < 1e-3) {
        // 2 (sin x − x cos x)/k² = (2 k h³ / 3)(1 − x²/10 + x⁴/280 − …), x = kh: avoids the
        // cancellation of two nearly equal terms.
        const double x2 = kh * kh;
        return 2.0 * k * h * h * h / 3.0 * (1.0 - x2 / 10.0 + x2 * x2 / 280.0);
    }
    return 2.0 * (std::sin(kh) - kh * std::cos(kh)) / (k * k);
}

fk_unit froude_krylov_box_unit(const hull_box& h, double k, double beta)
{
    if (!std::isfinite(k) || k <= 0.0 || !std::isfinite(beta)) {
        throw common::domain_error("froude_krylov_box: wavenumber must be finite and > 0 and the "
                                   "encounter angle finite");
    }
    const double hx = 0.5 * h.length_m;
    const double hy = 0.5 * h.breadth_m;
    const double kx = k * std::cos(beta);
    const double ky = k * std::sin(beta);
    // ∫_{−T}^{0} e^{kz} dz, written with expm1 so that short waves and shallow drafts are exact.
    const double depth = -std::expm1(-k * h.draft_m) / k;
    const double c = h.rho * h.g * depth; // per metre of amplitude (N/m³ · m = N/m²)
    const double sx = std::sin(kx * hx);
    const double sy = std::sin(ky * hy);
    fk_unit f;
    // Bow minus stern pressure, integrated over the breadth: B sinc(ky B/2) · 2 sin(kx L/2).
    f.x_sin = 2.0 * c * h.breadth_m * sinc(ky * hy) * sx;
    // Port minus starboard pressure, integrated over the length.
    f.y_sin = 2.0 * c * h.length_m * sinc(kx * hx) * sy;
    // Side pressures × their lever ξ, minus bow/stern pressures × their lever η.
    f.n_cos = 2.0 * c * (sy * first_moment_sin(kx, hx) - sx * first_moment_sin(ky, hy));
    return f;
}

force3 froude_krylov_box(const hull_box& h, double amplitude_m, double k, double beta, double theta)
{
    const fk_unit u = froude_krylov_box_unit(h, k, beta);
    const double s = std::sin(theta);
    return force3{amplitude_m * u.x_sin * s, amplitude_m * u.y_sin * s,
        amplitude_m * u.n_cos * std::cos(theta)};
}

force3 mean_drift(
    const hull_box& h, double amplitude_m, double reflection, double beta, double yaw_lever)
{
    const double cb = std::cos(beta);
    const double sb = std::sin(beta);
    const double q = 0.5 * h.rho * h.g * amplitude_m * amplitude_m * reflection; // N/m
    const double end_part = q * h.breadth_m * std::abs(cb); // reflected by the bow or the stern
    const double side_part = q * h.length_m * std::abs(sb); // reflected by the weather side
    const double total = end_part + side_part;
    force3 f;
    f.x_n = total * cb;
    f.y_n = total * sb;
    // Waves from ahead (cosβ < 0) make the bow the weather end (ξ > 0), from astern the stern.
    // The shift lever · L/2 · |cosβ| vanishes in beam seas, where neither end is to weather, so
    // the moment is continuous in β.
    const double cp_shift = -yaw_lever * 0.5 * h.length_m * cb;
    f.n_nm = cp_shift * side_part * sb;
    return f;
}

} // namespace harbour::waves
