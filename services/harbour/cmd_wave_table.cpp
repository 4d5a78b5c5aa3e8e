// `harbour wave-table`: writes the wave-force database of the regular model (closed-form
// Froude–Krylov force on the ship's box L×B×T and the reflection drift) as the CSV the `table`
// wave model reads (docs/waves.md, "Table format"). The shipped deploy/waves/box-9m45.csv is
//   harbour wave-table --out deploy/waves/box-9m45.csv

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/waves/table.hpp"

#include <cxxopts.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

using harbour::cli::number_flag;
using harbour::cli::single_flag;

using harbour::common::input_error;

// from, from + step, … up to `to` inclusive, rounded to 1e-9 so that the text is clean.
std::vector<double> range(double from, double to, double step, std::size_t max_count)
{
    std::vector<double> v;
    for (long long i = 0; from + static_cast<double>(i) * step <= to + 1e-9 * step; ++i) {
        v.push_back(std::round((from + static_cast<double>(i) * step) * 1e9) / 1e9);
        if (v.size() > max_count) {
            throw input_error("the grid would have more than " + std::to_string(max_count)
                + " points; use a larger step");
        }
    }
    return v;
}

int run_wave_table(int argc, char** argv)
{
    cxxopts::Options o("harbour wave-table",
        "Writes the regular wave model's forces per unit amplitude as the CSV "
        "database of the 'table' model (docs/waves.md).");
    o.custom_help("--out CSV [options]");
    o.add_options()(
        "out", "output CSV ('-' = standard output)", cxxopts::value<std::string>(), "CSV")("ship",
        "ship file (TOML) giving the box L×B×T, mass and inertia; default: "
        "ships/planing-9m45.toml under the share directory",
        cxxopts::value<std::string>(),
        "FILE")("reflection", "mean-drift reflection coefficient C_r (–, in [0, 1]; default 0.5)",
        cxxopts::value<std::string>(),
        "C")("drift-yaw-lever", "drift yaw-moment lever, fraction of L/2 (–, in [0, 1]; default 0)",
        cxxopts::value<std::string>(), "F")("beta-step-deg",
        "encounter-angle step (deg, dividing 360; default 5)", cxxopts::value<std::string>(),
        "D")("lambda-min", "smallest λ/L (–, > 0; default 0.25)", cxxopts::value<std::string>(),
        "R")("lambda-max", "largest λ/L (–; default 2.0)", cxxopts::value<std::string>(), "R")(
        "lambda-step", "λ/L step (–, > 0; default 0.05)", cxxopts::value<std::string>(), "R")(
        "h,help", "print this help and exit");
    const auto parsed = harbour::cli::parse_or_help(o, argc, argv,
        "\nExample:\n  harbour wave-table --out deploy/waves/box-9m45.csv\n"
        "Exit status: 0 written, 2 bad flag or file (one line on stderr).\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& r = *parsed;
    if (r.count("out") == 0) {
        throw input_error("--out is required (CSV file or -; see --help)");
    }
    const double reflection = number_flag(r, "reflection", 0.5);
    if (reflection < 0.0 || reflection > 1.0) {
        throw input_error("--reflection: must be in [0, 1], got " + single_flag(r, "reflection"));
    }
    const double lever = number_flag(r, "drift-yaw-lever", 0.0);
    if (lever < 0.0 || lever > 1.0) {
        throw input_error(
            "--drift-yaw-lever: must be in [0, 1], got " + single_flag(r, "drift-yaw-lever"));
    }
    const double beta_step = number_flag(r, "beta-step-deg", 5.0);
    const double turns = 360.0 / beta_step;
    if (!(beta_step > 0.0) || beta_step > 180.0 || std::abs(turns - std::round(turns)) > 1e-9) {
        throw input_error("--beta-step-deg: must divide 360 into at least 2 steps, got "
            + single_flag(r, "beta-step-deg"));
    }
    const double lmin = number_flag(r, "lambda-min", 0.25);
    const double lmax = number_flag(r, "lambda-max", 2.0);
    const double lstep = number_flag(r, "lambda-step", 0.05);
    if (!(lmin > 0.0) || !(lmax >= lmin) || !(lstep > 0.0)) {
        throw input_error(
            "--lambda-min/--lambda-max/--lambda-step: need 0 < min <= max and step > 0");
    }
    const std::string ship_path = r.count("ship") != 0
        ? single_flag(r, "ship")
        : harbour::config::find_share_file(
            harbour::config::default_ship_relative, harbour::cli::executable_dir());
    const auto hull = harbour::scenario::hull_from_ship(harbour::config::load_ship_file(ship_path));
    const auto betas = range(0.0, 360.0 - beta_step, beta_step, 100000);
    const auto lambdas = range(lmin, lmax, lstep, 100000);

    const std::string out_path = single_flag(r, "out");
    if (out_path == "-") {
        harbour::waves::write_regular_table(std::cout, hull, reflection, lever, betas, lambdas);
        return std::cout ? harbour::common::exit_ok : harbour::common::exit_failure;
    }
    std::ofstream out(out_path);
    if (!out) {
        throw input_error(
            "--out: cannot open '" + out_path + "' for writing: " + std::strerror(errno));
    }
    harbour::waves::write_regular_table(out, hull, reflection, lever, betas, lambdas);
    out.close();
    if (!out) {
        throw std::runtime_error("writing '" + out_path + "' failed");
    }
    std::cerr << "harbour wave-table: wrote " << betas.size() * lambdas.size() << " rows ("
              << betas.size() << " angles x " << lambdas.size() << " wavelengths) to " << out_path
              << '\n';
    return harbour::common::exit_ok;
}

const harbour::cli::registrar reg("wave-table",
    "write the regular wave model's force table (CSV) for the "
    "'table' model",
    run_wave_table);

} // namespace
