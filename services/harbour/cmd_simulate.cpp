// `harbour simulate`: open-loop simulation of the plant model in-process (no DDS).
//
// The command schedule is held constant over each step Δt (zero-order hold at the co-simulation
// step, as the lockstep plant does): the command for [t_k, t_k + Δt] is the last schedule row with
// t ≤ t_k. Output: one CSV row per step from t = 0 to t = duration, each with the state at t_k and
// the command applied (after the limits) from t_k on.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dynamics/model.hpp"
#include "harbour/dynamics/parse_state.hpp"

#include <cxxopts.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace {

using harbour::cli::number_flag;
using harbour::cli::single_flag;

using harbour::common::input_error;
namespace dyn = harbour::dynamics;

constexpr double rad_per_deg = std::numbers::pi / 180.0;

// One row of the commands CSV, in the units of the file.
struct schedule_row {
    double t_s = 0.0;
    double rudder_deg = 0.0;
    double rpm = 0.0;
};

// Reads "t,rudder_deg,rpm" rows. Blank lines and lines starting with '#' are skipped. Throws
// input_error "FILE:LINE: COLUMN: PROBLEM".
std::vector<schedule_row> read_commands_csv(const std::string& path)
{
    std::ifstream in(path);
    if (!in) {
        throw input_error("--commands: cannot open '" + path + "': " + std::strerror(errno));
    }
    std::vector<schedule_row> rows;
    std::string line;
    bool header_seen = false;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        const std::string where = path + ":" + std::to_string(number);
        const std::string_view text = harbour::common::trim(line);
        if (text.empty() || text.front() == '#') {
            continue;
        }
        const auto fields = harbour::common::split(text, ',');
        if (!header_seen) {
            const bool ok = fields.size() == 3 && harbour::common::trim(fields[0]) == "t"
                && harbour::common::trim(fields[1]) == "rudder_deg"
                && harbour::common::trim(fields[2]) == "rpm";
            if (!ok) {
                throw input_error(where + ": expected the header 't,rudder_deg,rpm', got '"
                    + std::string(text) + "'");
            }
            header_seen = true;
            continue;
        }
        if (fields.size() != 3) {
            throw input_error(where + ": expected 3 fields t,rudder_deg,rpm, got "
                + std::to_string(fields.size()));
        }
        schedule_row row;
        row.t_s = harbour::common::parse_number(fields[0], where + ": t");
        row.rudder_deg = harbour::common::parse_number(fields[1], where + ": rudder_deg");
        row.rpm = harbour::common::parse_number(fields[2], where + ": rpm");
        if (rows.empty() && row.t_s > 0.0) {
            throw input_error(where
                + ": t: the first command must start at t <= 0 s (nothing "
                  "would be commanded before it), got "
                + std::string(harbour::common::trim(fields[0])));
        }
        if (!rows.empty() && !(row.t_s > rows.back().t_s)) {
            throw input_error(where + ": t: times must increase strictly, got "
                + std::string(harbour::common::trim(fields[0])) + " after "
                + std::to_string(rows.back().t_s));
        }
        rows.push_back(row);
    }
    if (in.bad()) {
        throw input_error("--commands: read error on '" + path + "'");
    }
    if (!header_seen) {
        throw input_error(path + ": empty; expected the header 't,rudder_deg,rpm' and rows");
    }
    if (rows.empty()) {
        throw input_error(path + ": no command rows after the header");
    }
    return rows;
}

std::string required(const cxxopts::ParseResult& r, const std::string& name, const char* form)
{
    if (r.count(name) == 0) {
        throw input_error("--" + name + " is required (" + form + "; see --help)");
    }
    return single_flag(r, name);
}

cxxopts::Options make_options()
{
    cxxopts::Options o("harbour simulate",
        "Open-loop simulation of the 3-DOF plant model (docs/model.md), in-process.");
    o.custom_help("--initial X,Y,PSI_DEG[,U,V,R_DEG_S] (--commands CSV | --rudder-deg D --rpm N) "
                  "--duration S --out CSV [options]");
    // Values are read as strings and parsed by common::parse_*, so every error names its flag.
    o.add_options()("ship",
        "ship file (TOML); default: ships/planing-9m45.toml under $HARBOUR_SHARE_DIR, "
        "the install's share/harbour or the source tree's deploy/",
        cxxopts::value<std::string>(), "FILE")("initial",
        "initial state: X, Y (m, earth frame, x north, y east), PSI_DEG (deg, heading from north "
        "towards east), optionally U, V (m/s, body frame, surge forward, sway to starboard) and "
        "R_DEG_S (deg/s, yaw rate); 3 values = at rest",
        cxxopts::value<std::string>(), "X,Y,PSI_DEG[,U,V,R_DEG_S]")("commands",
        "command schedule CSV with header t,rudder_deg,rpm: t (s, the first row at t <= 0, "
        "increasing), rudder_deg (deg, thrust-vector angle δ, positive turns the bow to port), "
        "rpm (rev/min per motor); each row holds from its t until the next row, applied at the "
        "first step boundary at or after its t",
        cxxopts::value<std::string>(), "CSV")("rudder-deg",
        "constant rudder angle δ (deg, positive turns the bow to port); with --rpm",
        cxxopts::value<std::string>(),
        "D")("rpm", "constant propeller revolution per motor (rev/min); with --rudder-deg",
        cxxopts::value<std::string>(), "N")("duration",
        "simulated time (s, > 0, a whole number of steps --dt)", cxxopts::value<std::string>(),
        "S")("dt", "output and command step Δt (s, > 0; default 0.1)",
        cxxopts::value<std::string>(),
        "S")("substeps", "RK4 substeps per step (1..100000; default 10, i.e. h = Δt/10)",
        cxxopts::value<std::string>(), "N")("out",
        "output CSV ('-' = standard output) with header t,x,y,psi_deg,u,v,r_deg_s,rudder_deg,rpm: "
        "t (s), x, y (m, earth frame), psi_deg (deg, continuous, not wrapped), u, v (m/s, body "
        "frame), r_deg_s (deg/s), rudder_deg (deg) and rpm (rev/min) as applied after the ship's "
        "limits from t on; one row per step from t = 0 to t = duration",
        cxxopts::value<std::string>(), "CSV")("h,help", "print this help and exit");
    return o;
}

// Writes one CSV row; %.10g keeps 1e-6 m resolution on a few km and is exact for t = k Δt text.
void write_row(std::FILE* out, double t, const dyn::state& s, const dyn::command& c)
{
    std::fprintf(out, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", t, s.x, s.y,
        s.psi / rad_per_deg, s.u, s.v, s.r / rad_per_deg, c.rudder_rad / rad_per_deg, c.rpm);
}

int run_simulate(int argc, char** argv)
{
    cxxopts::Options options = make_options();
    const auto parsed = harbour::cli::parse_or_help(options, argc, argv,
        "\n"
        "Example:\n  harbour simulate --initial 0,0,0 --rudder-deg 20 --rpm 600 "
        "--duration 60 --out turn.csv\n"
        "Exit status: 0 done, 2 bad flag or file (one line on stderr), 1 model "
        "failure.\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& r = *parsed;

    // Everything is checked before the output file is touched.
    const dyn::state initial = dyn::parse_initial_state(
        required(r, "initial", "X,Y,PSI_DEG[,U,V,R_DEG_S]"), "--initial");
    const double duration
        = harbour::common::parse_number(required(r, "duration", "seconds"), "--duration");
    if (!(duration > 0.0)) {
        throw input_error("--duration: must be > 0 s, got " + single_flag(r, "duration"));
    }
    const double dt
        = r.count("dt") != 0 ? harbour::common::parse_number(single_flag(r, "dt"), "--dt") : 0.1;
    if (!(dt > 0.0)) {
        throw input_error("--dt: must be > 0 s, got " + single_flag(r, "dt"));
    }
    const int substeps = r.count("substeps") != 0 ? static_cast<int>(harbour::common::parse_integer(
                             single_flag(r, "substeps"), "--substeps", 1, 100000))
                                                  : 10;
    const double steps_real = duration / dt;
    const long long steps = std::llround(steps_real);
    if (std::fabs(steps_real - static_cast<double>(steps)) > 1e-6 || steps < 1) {
        const std::string dt_text = r.count("dt") != 0 ? single_flag(r, "dt") : std::string("0.1");
        throw input_error("--duration: must be a whole number of steps of --dt " + dt_text
            + " s, got " + single_flag(r, "duration") + " s");
    }
    if (steps > 100'000'000) {
        throw input_error("--duration: at most 1e8 steps of --dt, got " + std::to_string(steps));
    }

    const bool has_schedule = r.count("commands") != 0;
    const bool has_rudder = r.count("rudder-deg") != 0;
    const bool has_rpm = r.count("rpm") != 0;
    std::vector<schedule_row> schedule;
    if (has_schedule && (has_rudder || has_rpm)) {
        throw input_error("--commands and --rudder-deg/--rpm exclude each other; give one");
    }
    if (has_schedule) {
        schedule = read_commands_csv(single_flag(r, "commands"));
    } else if (has_rudder && has_rpm) {
        schedule.push_back(
            {0.0, harbour::common::parse_number(single_flag(r, "rudder-deg"), "--rudder-deg"),
                harbour::common::parse_number(single_flag(r, "rpm"), "--rpm")});
    } else if (has_rudder || has_rpm) {
        throw input_error(std::string(has_rudder ? "--rpm" : "--rudder-deg") + " is required with "
            + (has_rudder ? "--rudder-deg" : "--rpm"));
    } else {
        throw input_error("give --commands CSV or both --rudder-deg D and --rpm N (see --help)");
    }

    const std::string ship_path = r.count("ship") != 0
        ? single_flag(r, "ship")
        : harbour::config::find_share_file(
            harbour::config::default_ship_relative, harbour::cli::executable_dir());
    dyn::plant_model model{harbour::config::load_ship_file(ship_path)};

    const std::string out_path = required(r, "out", "CSV file or -");
    const auto file = harbour::cli::open_output(out_path, "out");
    std::FILE* out = file.get();
    std::fputs("t,x,y,psi_deg,u,v,r_deg_s,rudder_deg,rpm\n", out);

    dyn::state s = initial;
    std::size_t row = 0;
    // A row at t applies from the first step boundary t_k >= t; the slack absorbs k·Δt rounding.
    const double slack = 1e-9 * dt;
    for (long long k = 0; k <= steps; ++k) {
        const double t = static_cast<double>(k) * dt;
        while (row + 1 < schedule.size() && schedule[row + 1].t_s <= t + slack) {
            ++row;
        }
        const dyn::command wanted{schedule[row].rudder_deg * rad_per_deg, schedule[row].rpm};
        const dyn::applied_command applied = model.limit(wanted);
        write_row(out, t, s, applied.cmd);
        if (k < steps) {
            s = model.step(s, wanted, dyn::body_force{}, dt, substeps);
        }
    }
    harbour::cli::finish_output(out, out_path);
    const auto& counts = model.counters();
    if (counts.rudder + counts.rpm > 0) {
        std::cerr << "harbour simulate: warning: commands beyond the ship's limits were clamped in "
                  << counts.rudder << " of " << counts.commands << " steps (rudder) and "
                  << counts.rpm << " of " << counts.commands << " steps (rpm)\n";
    }
    return harbour::common::exit_ok;
}

const harbour::cli::registrar simulate_registrar{
    "simulate", "open-loop simulation of the ship model to a CSV (no DDS)", run_simulate};

} // namespace
