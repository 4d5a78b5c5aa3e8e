#pragma once
// One interface for every wave model: for a pose, velocity and sim time it gives
// the second-order mean drift force that enters the equations of motion and the first-order
// wave-frequency displacement η_wf = −F₁ / (M_eff ω_e²) that the plant superposes on the pose it
// publishes. docs/waves.md has the physics, the formulas and the defaults.

#include "harbour/common/sim_time.hpp"
#include "harbour/waves/hull.hpp"
#include "harbour/waves/types.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace harbour::waves {

// The berth's heading (15°) plus 180°: the waves travel towards 195°, so a boat on the final
// approach meets them head on (β = 180°, the paper's wave direction).
inline constexpr double default_direction_rad = 3.4033920413889427; // 195° (rad)

// Everything a model is built from; the fields a model does not use are ignored (but validated
// only when that model is chosen).
struct wave_params {
    std::string model = "regular"; // "calm", "regular", "table", "irregular"
    // regular and table: a deep-water regular wave
    double amplitude_m = 0.1; // a (m), ≥ 0
    double wavelength_m = 0.0; // λ (m); when 0, λ = wavelength_over_l · L
    double wavelength_over_l = 0.5; // λ/L (–), the paper's 0.5
    double direction_rad = default_direction_rad; // earth direction the waves travel towards
    double phase_rad = 0.0; // φ: phase of ζ at the earth origin at t = 0 (rad)
    double reflection = 0.5; // C_r of the mean drift (–), in [0, 1]
    double drift_yaw_lever = 0.0; // mean_drift() yaw lever, fraction of L/2 in [0, 1] (–)
    // Floor on the encounter frequency in η_wf, as a fraction of the wave's own ω: with no
    // horizontal restoring η grows as 1/ω_e², which is not a wave-frequency motion any more when
    // a following sea nearly keeps pace with the boat.
    double min_encounter_ratio = 0.3; // (–), in (0, 1]
    // irregular: long-crested JONSWAP sea travelling towards direction_rad
    double hs_m = 0.2; // significant wave height H_s (m)
    double tp_s = 1.74; // peak period T_p (s); 1.74 s is λ_p = 0.5 L in deep water
    double gamma = 3.3; // peak enhancement γ (–)
    int components = 64; // regular components (–)
    std::uint64_t seed = 1; // phases and frequencies of the components
    // table: CSV database (docs/waves.md "Table format"); a, λ, direction, phase as regular
    std::string table_path;
};

// Throws common::input_error naming the parameter when one the chosen model uses is non-finite
// or out of range, or the model name is unknown.
void validate(const wave_params& p);

// λ (m) of a regular wave: wavelength_m if > 0, else wavelength_over_l · L.
double wavelength_of(const wave_params& p, const hull_box& h);

class wave_model {
public:
    virtual ~wave_model() = default;
    virtual std::string_view name() const = 0;
    // Forces and displacement for the ship at `pose` moving with `vel` at sim time t. Pure: the
    // same arguments give the same answer (no state between calls). Throws common::domain_error
    // when the pose or velocity is not finite.
    virtual wave_response evaluate(
        const ship_pose& pose, const ship_velocity& vel, common::sim_time t) const = 0;
    // Incident-wave elevation ζ at an earth point (m), for tests and pictures.
    virtual double elevation(double x_m, double y_m, common::sim_time t) const = 0;
};

// Builds the model p.model names for hull h. Throws common::input_error for an unknown name or a
// bad parameter, common::config_error for a malformed table file.
std::unique_ptr<wave_model> make_wave_model(const wave_params& p, const hull_box& h = {});

} // namespace harbour::waves
