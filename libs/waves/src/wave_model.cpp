#include "harbour/waves/wave_model.hpp"

#include "harbour/common/error.hpp"
#include "harbour/waves/models.hpp"

#include <cmath>
#include <sstream>

namespace harbour::waves {

namespace {

[[noreturn]] void bad(const std::string& what, double value, const std::string& range)
{
    std::ostringstream m;
    m << "wave parameter " << what << " must be " << range << ", got " << value;
    throw common::input_error(m.str());
}

void check_finite(double v, const char* what)
{
    if (!std::isfinite(v)) {
        bad(what, v, "a finite number");
    }
}

void validate_regular(const wave_params& p)
{
    check_finite(p.amplitude_m, "amplitude_m");
    if (p.amplitude_m < 0.0) {
        bad("amplitude_m", p.amplitude_m, ">= 0");
    }
    check_finite(p.wavelength_m, "wavelength_m");
    check_finite(p.wavelength_over_l, "wavelength_over_l");
    if (p.wavelength_m < 0.0) {
        bad("wavelength_m", p.wavelength_m, "> 0 (or 0 to use wavelength_over_l)");
    }
    if (p.wavelength_m == 0.0 && p.wavelength_over_l <= 0.0) {
        bad("wavelength_over_l", p.wavelength_over_l, "> 0 when wavelength_m is 0");
    }
    check_finite(p.phase_rad, "phase_rad");
}

} // namespace

void validate(const wave_params& p)
{
    if (p.model != "calm" && p.model != "regular" && p.model != "table" && p.model != "irregular") {
        throw common::input_error(
            "unknown wave model '" + p.model + "' (expected calm, regular, table or irregular)");
    }
    if (p.model == "calm") {
        return;
    }
    check_finite(p.direction_rad, "direction_rad");
    check_finite(p.reflection, "reflection");
    if (p.reflection < 0.0 || p.reflection > 1.0) {
        bad("reflection", p.reflection, "in [0, 1]");
    }
    check_finite(p.drift_yaw_lever, "drift_yaw_lever");
    if (p.drift_yaw_lever < 0.0 || p.drift_yaw_lever > 1.0) {
        bad("drift_yaw_lever", p.drift_yaw_lever, "in [0, 1]");
    }
    check_finite(p.min_encounter_ratio, "min_encounter_ratio");
    if (p.min_encounter_ratio <= 0.0 || p.min_encounter_ratio > 1.0) {
        bad("min_encounter_ratio", p.min_encounter_ratio, "in (0, 1]");
    }
    if (p.model == "regular" || p.model == "table") {
        validate_regular(p);
    }
    if (p.model == "table" && p.table_path.empty()) {
        throw common::input_error("wave model 'table' needs a table_path (a CSV, docs/waves.md)");
    }
    if (p.model == "irregular") {
        check_finite(p.hs_m, "hs_m");
        if (p.hs_m < 0.0) {
            bad("hs_m", p.hs_m, ">= 0");
        }
        check_finite(p.tp_s, "tp_s");
        if (p.tp_s <= 0.0) {
            bad("tp_s", p.tp_s, "> 0");
        }
        check_finite(p.gamma, "gamma");
        if (p.gamma < 1.0 || p.gamma > 20.0) {
            bad("gamma", p.gamma, "in [1, 20]");
        }
        if (p.components < 1 || p.components > 10000) {
            bad("components", p.components, "in [1, 10000]");
        }
    }
}

double wavelength_of(const wave_params& p, const hull_box& h)
{
    return p.wavelength_m > 0.0 ? p.wavelength_m : p.wavelength_over_l * h.length_m;
}

std::unique_ptr<wave_model> make_wave_model(const wave_params& p, const hull_box& h)
{
    validate(p);
    validate(h);
    if (p.model == "calm") {
        return std::make_unique<calm_waves>();
    }
    if (p.model == "regular") {
        return std::make_unique<regular_waves>(p, h);
    }
    if (p.model == "table") {
        return std::make_unique<table_waves>(p, h);
    }
    return std::make_unique<irregular_waves>(p, h);
}

} // namespace harbour::waves
