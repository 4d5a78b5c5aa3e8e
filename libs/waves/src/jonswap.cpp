#include "harbour/waves/jonswap.hpp"

#include "harbour/common/error.hpp"
#include "harbour/waves/random.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace harbour::waves {

namespace {
constexpr double two_pi = 2.0 * std::numbers::pi;
// The integration grid spans [0.3, 12] ω_p; below 0.3 ω_p the exponential is < e^{−150}, above
// 12 ω_p the ω⁻⁵ tail is added in closed form.
constexpr double grid_lo = 0.3;
constexpr double grid_hi = 12.0;
constexpr int grid_intervals = 8000; // even, for Simpson
} // namespace

jonswap_spectrum::jonswap_spectrum(double hs_m, double tp_s, double gamma, double g)
    : hs_(hs_m)
    , omega_p_(0.0)
    , gamma_(gamma)
{
    if (!std::isfinite(hs_m) || hs_m < 0.0) {
        throw common::input_error(
            "irregular waves: hs_m must be a finite number >= 0, got " + std::to_string(hs_m));
    }
    if (!std::isfinite(tp_s) || tp_s <= 0.0) {
        throw common::input_error(
            "irregular waves: tp_s must be a finite number > 0, got " + std::to_string(tp_s));
    }
    if (!std::isfinite(gamma) || gamma < 1.0 || gamma > 20.0) {
        throw common::input_error(
            "irregular waves: gamma must be in [1, 20], got " + std::to_string(gamma));
    }
    (void)g; // the shape is normalised numerically, so α absorbs g
    omega_p_ = two_pi / tp_s;
    const double lo = grid_lo * omega_p_;
    const double hi = grid_hi * omega_p_;
    const double h = (hi - lo) / grid_intervals;
    grid_.resize(grid_intervals + 1);
    cumulative_.assign(grid_intervals + 1, 0.0);
    for (int i = 0; i <= grid_intervals; ++i) {
        grid_[i] = lo + h * i;
    }
    // Cumulative integral by Simpson on pairs of intervals (trapezoid for the odd midpoints, only
    // used by quantile()).
    for (int i = 2; i <= grid_intervals; i += 2) {
        const double pair
            = h / 3.0 * (shape(grid_[i - 2]) + 4.0 * shape(grid_[i - 1]) + shape(grid_[i]));
        cumulative_[i] = cumulative_[i - 2] + pair;
        cumulative_[i - 1]
            = cumulative_[i - 2] + 0.5 * h * (shape(grid_[i - 2]) + shape(grid_[i - 1]));
    }
    const double tail = std::pow(hi, -4.0) / 4.0; // ∫_hi^∞ ω⁻⁵ dω, exp(…) and γ^r are 1 there
    const double total = cumulative_.back() + tail;
    scale_ = m0() / total;
    for (auto& c : cumulative_) {
        c /= total; // fraction of the energy below grid_[i]
    }
}

double jonswap_spectrum::shape(double omega) const
{
    if (omega <= 0.0) {
        return 0.0;
    }
    const double ratio = omega_p_ / omega;
    const double sigma = omega <= omega_p_ ? 0.07 : 0.09;
    const double d = (omega - omega_p_) / (sigma * omega_p_);
    const double peak = std::pow(gamma_, std::exp(-0.5 * d * d));
    return std::pow(omega, -5.0) * std::exp(-1.25 * ratio * ratio * ratio * ratio) * peak;
}

double jonswap_spectrum::density(double omega) const
{
    return scale_ * shape(omega);
}

double jonswap_spectrum::quantile(double p) const
{
    if (!(p > 0.0 && p < 1.0)) {
        throw common::domain_error("jonswap quantile: p must be in (0, 1)");
    }
    const auto it = std::lower_bound(cumulative_.begin(), cumulative_.end(), p);
    if (it == cumulative_.end()) {
        return grid_.back();
    }
    const auto i = static_cast<std::size_t>(it - cumulative_.begin());
    if (i == 0) {
        return grid_.front();
    }
    const double f = (p - cumulative_[i - 1]) / (cumulative_[i] - cumulative_[i - 1]);
    return grid_[i - 1] + f * (grid_[i] - grid_[i - 1]);
}

std::vector<wave_component> realise(const jonswap_spectrum& s, int n, std::uint64_t seed, double g)
{
    if (n < 1 || n > 10000) {
        throw common::input_error(
            "irregular waves: components must be in [1, 10000], got " + std::to_string(n));
    }
    const double lo = s.quantile(0.002);
    const double hi = s.quantile(0.998);
    const double dw = (hi - lo) / n;
    random_source rng(seed);
    std::vector<wave_component> out;
    out.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        wave_component c;
        c.omega_radps = lo + (i + rng.uniform01()) * dw;
        c.phase_rad = two_pi * rng.uniform01();
        c.wavenumber_radpm = c.omega_radps * c.omega_radps / g;
        c.amplitude_m = std::sqrt(2.0 * s.density(c.omega_radps) * dw);
        out.push_back(c);
    }
    return out;
}

} // namespace harbour::waves
