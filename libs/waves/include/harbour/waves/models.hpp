#pragma once
// The four wave models. Most callers use make_wave_model(); the classes are public so tests and
// tools can reach model-specific details (the components of an irregular sea, the table).

#include "harbour/waves/froude_krylov.hpp"
#include "harbour/waves/jonswap.hpp"
#include "harbour/waves/table.hpp"
#include "harbour/waves/wave_model.hpp"

#include <vector>

namespace harbour::waves {

// No waves: every force and displacement is zero.
class calm_waves final : public wave_model {
public:
    std::string_view name() const override { return "calm"; }
    wave_response evaluate(
        const ship_pose& pose, const ship_velocity& vel, common::sim_time t) const override;
    double elevation(double, double, common::sim_time) const override { return 0.0; }
};

// A deep-water regular wave: closed-form Froude–Krylov force on the box (first order) and the
// reflection drift ½ρg a² C_r (B|cosβ| + L|sinβ|) (second order).
class regular_waves final : public wave_model {
public:
    // Validates p (as the "regular" model) and h; throws common::input_error.
    regular_waves(const wave_params& p, const hull_box& h);
    std::string_view name() const override { return "regular"; }
    wave_response evaluate(
        const ship_pose& pose, const ship_velocity& vel, common::sim_time t) const override;
    double elevation(double x_m, double y_m, common::sim_time t) const override;

    double wavenumber_radpm() const { return k_; }
    double omega_radps() const { return omega_; }

private:
    wave_params p_;
    hull_box hull_;
    wave_frequency_inertia inertia_;
    double k_, omega_;
};

// A regular wave whose forces per unit amplitude come from a CSV database over (β, λ/L); the
// table is sliced at the wave's λ/L once, then interpolated in β at every call.
class table_waves final : public wave_model {
public:
    // Loads p.table_path. Throws common::config_error for a malformed file and
    // common::input_error when the wave's λ/L lies outside the table's range.
    table_waves(const wave_params& p, const hull_box& h);
    // The same with a table already in memory.
    table_waves(const wave_params& p, const hull_box& h, force_table table);
    std::string_view name() const override { return "table"; }
    wave_response evaluate(
        const ship_pose& pose, const ship_velocity& vel, common::sim_time t) const override;
    double elevation(double x_m, double y_m, common::sim_time t) const override;

private:
    wave_params p_;
    hull_box hull_;
    wave_frequency_inertia inertia_;
    force_table table_;
    double k_, omega_, lambda_over_l_;
};

// A long-crested JONSWAP sea: the sum of regular components with seeded frequencies and phases,
// each with its own encounter frequency; the drift is the sum of the components' drifts.
class irregular_waves final : public wave_model {
public:
    irregular_waves(const wave_params& p, const hull_box& h);
    std::string_view name() const override { return "irregular"; }
    wave_response evaluate(
        const ship_pose& pose, const ship_velocity& vel, common::sim_time t) const override;
    double elevation(double x_m, double y_m, common::sim_time t) const override;

    const std::vector<wave_component>& components() const { return components_; }
    const jonswap_spectrum& spectrum() const { return spectrum_; }

private:
    wave_params p_;
    hull_box hull_;
    wave_frequency_inertia inertia_;
    jonswap_spectrum spectrum_;
    std::vector<wave_component> components_;
    double amplitude_sq_sum_ = 0.0; // Σ a_i² (m²): the drift is that of one wave of this a²
};

} // namespace harbour::waves
