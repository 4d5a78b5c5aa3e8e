#pragma once
// The "seakeeping database" of the table model: a CSV of forces per unit wave amplitude and
// mean drift per amplitude squared over encounter angle β and λ/L (docs/waves.md, "Table format").
//
//   # comment lines start with '#'
//   beta_deg,lambda_over_l,x_amp,x_phase_deg,y_amp,y_phase_deg,n_amp,n_phase_deg,drift_x,drift_y,drift_n
//
// x_amp, y_amp (N/m), n_amp (N·m/m) ≥ 0 and their phases (deg): F(t) = a · amp · cos(θ + phase),
// θ the phase of the incident elevation at midship (ζ_midship = a cos θ). drift_* (N/m², N·m/m²)
// are the body-frame mean drift per a². β in [0, 360) deg (180 = head seas), periodic; the grid
// must be rectangular (every β with every λ/L exactly once), columns in any order.

#include "harbour/waves/hull.hpp"

#include <complex>
#include <iosfwd>
#include <string>
#include <vector>

namespace harbour::waves {

// One grid point, the force amplitudes as complex numbers amp · e^{i·phase}.
struct table_entry {
    std::complex<double> x, y, n; // N/m, N/m, N·m/m
    double drift_x = 0, drift_y = 0, drift_n = 0; // N/m², N/m², N·m/m²
};

class force_table {
public:
    // Parses a CSV; `source` names it in errors. Throws common::config_error(source, line,
    // column, problem) for a missing/extra column, a non-numeric or non-finite value, a negative
    // amplitude, β outside [0, 360), a duplicate or missing grid point, or fewer than 2 β values.
    static force_table parse(std::istream& in, const std::string& source);
    // Opens and parses a file; throws common::input_error when it cannot be read.
    static force_table load(const std::string& path);

    // Bilinear in (β, λ/L) on the complex amplitudes and the drifts, periodic in β.
    // Throws common::input_error when λ/L is outside the table's range.
    table_entry at(double beta_rad, double lambda_over_l) const;

    double lambda_min() const { return lambdas_.front(); }
    double lambda_max() const { return lambdas_.back(); }
    const std::vector<double>& betas_deg() const { return betas_; }
    const std::vector<double>& lambdas() const { return lambdas_; }
    const std::string& source() const { return source_; }

    // The table sliced at one λ/L (a one-row table in λ/L), for per-call interpolation in β only.
    force_table slice(double lambda_over_l) const;

private:
    std::string source_;
    std::vector<double> betas_; // sorted, in [0, 360)
    std::vector<double> lambdas_; // sorted
    std::vector<table_entry> grid_; // [lambda index * betas + beta index]
    const table_entry& node(std::size_t ib, std::size_t il) const
    {
        return grid_[il * betas_.size() + ib];
    }
};

// Writes the table of the regular model (closed-form Froude–Krylov box and reflection drift)
// for hull h over the given β (deg, in [0, 360)) and λ/L values, with 12 significant digits.
void write_regular_table(std::ostream& out, const hull_box& h, double reflection,
    double drift_yaw_lever, const std::vector<double>& betas_deg,
    const std::vector<double>& lambdas_over_l);

} // namespace harbour::waves
