#pragma once
// The JONSWAP spectrum and its seeded realisation as a sum of regular components.

#include <cstdint>
#include <vector>

namespace harbour::waves {

// S(ω) = α g² ω⁻⁵ exp(−1.25 (ω_p/ω)⁴) γ^{exp(−(ω−ω_p)² / (2 σ² ω_p²))}, σ = 0.07 below ω_p and
// 0.09 above, with α chosen by numerical integration so that ∫₀^∞ S dω = H_s²/16 exactly
// (no 1 − 0.287 ln γ approximation). Units: S in m²·s/rad, ω in rad/s.
class jonswap_spectrum {
public:
    // Throws common::input_error for non-finite H_s < 0, T_p ≤ 0, γ outside [1, 20].
    jonswap_spectrum(double hs_m, double tp_s, double gamma, double g = 9.81);

    double density(double omega_radps) const;
    double peak_radps() const { return omega_p_; }
    double m0() const { return hs_ * hs_ / 16.0; }
    // The frequency below which the fraction p ∈ (0, 1) of the energy lies.
    double quantile(double p) const;

private:
    double shape(double omega) const;
    double hs_, omega_p_, gamma_;
    double scale_ = 0.0; // α g²
    std::vector<double> grid_, cumulative_; // for quantile()
};

// One regular component of a long-crested sea.
struct wave_component {
    double amplitude_m = 0.0; // a_i (m)
    double omega_radps = 0.0; // ω_i (rad/s)
    double wavenumber_radpm = 0.0; // k_i = ω_i² / g (deep water, rad/m)
    double phase_rad = 0.0; // φ_i, uniform in [0, 2π)
};

// n components in equal bins Δω over the band holding 99.6 % of the energy (0.2 % cut at each
// end), each frequency drawn uniformly inside its bin (so the record never repeats) and
// a_i = √(2 S(ω_i) Δω); phases uniform. The same seed gives the same sea on every machine.
// Throws common::input_error for n outside [1, 10000].
std::vector<wave_component> realise(
    const jonswap_spectrum& s, int n, std::uint64_t seed, double g = 9.81);

} // namespace harbour::waves
