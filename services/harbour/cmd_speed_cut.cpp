// `harbour speed-cut`: the paper's observation that "due to the wave forces, the ship's existing
// momentum and speed decrease faster compared to calm water", reproduced in-process (dynamics +
// waves, the same zero-order-hold loop as the lockstep co-simulation) and written as CSV for
// scripts/plot-speed-after-cut.py, which draws docs/speed-after-cut.png.
//
// Two experiments, each in calm water and in the scenario's waves:
//   straight — the boat runs on the berth heading (head seas) at --rpm until steady, then the
//              rpm is cut to 0 at t = 0 and it coasts with the rudder amidships;
//   docking  — the demonstrator (docs/pilot.md) docks from --heading-deg; when it cuts the rpm
//   (docked, or the
//              berth passed) the boat coasts for the rest of the record; t = 0 at the cut.
// The wave forces are evaluated at the maneuvering pose; the pilot sees the published pose (plus
// the wave-frequency displacement), as the processes do.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dynamics/model.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/waves/wave_model.hpp"

#include <cxxopts.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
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
namespace waves = harbour::waves;

constexpr double rad_per_deg = std::numbers::pi / 180.0;

struct sample {
    double t_s, u_mps, rpm;
};

// One step of the co-simulation loop: wave answer for the maneuvering state, then RK4.
struct coupled {
    dyn::plant_model plant;
    std::unique_ptr<waves::wave_model> sea; // null in calm water
    waves::displacement3 eta{};
    double dt_s;
    int substeps;
    long long k = 0;

    dyn::state published(const dyn::state& s) const
    {
        dyn::state p = s;
        p.x += eta.surge_m * std::cos(s.psi) - eta.sway_m * std::sin(s.psi);
        p.y += eta.surge_m * std::sin(s.psi) + eta.sway_m * std::cos(s.psi);
        p.psi += eta.yaw_rad;
        return p;
    }

    dyn::state step(const dyn::state& s, const dyn::command& c)
    {
        dyn::body_force f{};
        if (sea) {
            const auto r = sea->evaluate({s.x, s.y, s.psi}, {s.u, s.v, s.r},
                harbour::common::sim_time::at_step(
                    k, harbour::common::sim_duration::from_seconds(dt_s)));
            f = {r.mean.x_n, r.mean.y_n, r.mean.n_nm};
            eta = r.eta;
        }
        ++k;
        return plant.step(s, c, f, dt_s, substeps);
    }
};

std::vector<sample> straight(
    coupled& sim, double heading_rad, double rpm, double settle_s, double coast_s)
{
    dyn::state s;
    s.psi = heading_rad;
    const long long settle = std::llround(settle_s / sim.dt_s);
    const long long coast = std::llround(coast_s / sim.dt_s);
    std::vector<sample> out;
    // A heading hold keeps the boat on the berth's heading while it settles in waves.
    for (long long i = 0; i < settle; ++i) {
        const double rudder = std::clamp(
            -2.0 * harbour::guidance::wrap_pi(heading_rad - s.psi) + 8.0 * s.r, -0.6, 0.6);
        s = sim.step(s, {rudder, rpm});
        if (i >= settle - static_cast<long long>(20.0 / sim.dt_s)) {
            out.push_back({(static_cast<double>(i + 1 - settle)) * sim.dt_s, s.u, rpm});
        }
    }
    for (long long i = 0; i < coast; ++i) {
        s = sim.step(s, {0.0, 0.0});
        out.push_back({static_cast<double>(i + 1) * sim.dt_s, s.u, 0.0});
    }
    return out;
}

std::vector<sample> docking(coupled& sim, const harbour::scenario::scenario& sc, double tolerance,
    double heading_rad, double coast_s)
{
    harbour::guidance::docking_goal goal;
    goal.x_m = sc.goal.x_m;
    goal.y_m = sc.goal.y_m;
    goal.psi_rad = sc.goal.psi_rad;
    goal.tolerance = tolerance;
    const harbour::guidance::pilot_gains gains;
    dyn::state s;
    s.x = sc.x0_m;
    s.y = sc.y0_m;
    s.psi = heading_rad;
    s.u = sc.u0_mps;
    std::vector<sample> out;
    long long cut = -1;
    const long long limit = std::llround(sc.time_limit_s / sim.dt_s);
    const long long coast = std::llround(coast_s / sim.dt_s);
    bool docked = false;
    double last_rpm = 0.0;
    for (long long i = 0; i < limit && (cut < 0 || i < cut + coast); ++i) {
        const dyn::state seen = sim.published(s);
        docked = docked || harbour::guidance::is_docked(seen, goal);
        dyn::command c = docked ? dyn::command{0.0, 0.0}
                                : harbour::guidance::pilot_command(
                                    seen, goal, gains, sim.plant.params().lim.rudder_max_rad);
        if (cut >= 0) {
            c = {0.0, 0.0}; // after the cut the boat coasts, rudder amidships
        }
        if (cut < 0 && c.rpm == 0.0 && last_rpm > 0.0) {
            cut = i;
        }
        last_rpm = c.rpm;
        out.push_back({static_cast<double>(i) * sim.dt_s, s.u, c.rpm});
        s = sim.step(s, c);
    }
    if (cut < 0) {
        throw std::runtime_error("docking run from " + std::to_string(heading_rad / rad_per_deg)
            + " deg never cut the rpm within the time limit");
    }
    for (auto& x : out) {
        x.t_s -= static_cast<double>(cut) * sim.dt_s;
    }
    return out;
}

int run_speed_cut(int argc, char** argv)
{
    cxxopts::Options o("harbour speed-cut",
        "Speed after the rpm cut, calm water against waves (in-process dynamics + "
        "waves), as CSV for scripts/plot-speed-after-cut.py.");
    o.custom_help("--out CSV [options]");
    o.add_options()("out",
        "output CSV ('-' = standard output) with header experiment,condition,t_s,u_mps,"
        "rpm: experiment straight|docking, condition calm|waves, t_s (s, 0 at the rpm "
        "cut), u_mps (m/s, surge), rpm (rev/min)",
        cxxopts::value<std::string>(), "CSV")("scenario",
        "scenario file (TOML) for the berth, waves and run settings; default "
        "scenarios/paper-table3.toml under the share directory",
        cxxopts::value<std::string>(), "FILE")("ship",
        "ship file (TOML); default ships/planing-9m45.toml under the share directory",
        cxxopts::value<std::string>(),
        "FILE")("rpm", "straight run: rpm before the cut (rev/min, > 0; default 600)",
        cxxopts::value<std::string>(),
        "N")("heading-deg", "docking run: initial heading (deg; default 0, one of Table 3's)",
        cxxopts::value<std::string>(), "D")("coast", "record after the cut (s, > 0; default 60)",
        cxxopts::value<std::string>(), "S")("h,help", "print this help and exit");
    const auto parsed = harbour::cli::parse_or_help(o, argc, argv,
        "\nExample:\n  harbour speed-cut --out speed.csv && "
        "python3 scripts/plot-speed-after-cut.py speed.csv docs/speed-after-cut.png\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& r = *parsed;
    if (r.count("out") == 0) {
        throw input_error("--out is required (CSV file or -; see --help)");
    }
    const double rpm = number_flag(r, "rpm", 600.0);
    if (!(rpm > 0.0)) {
        throw input_error("--rpm: must be > 0, got " + single_flag(r, "rpm"));
    }
    const double heading = number_flag(r, "heading-deg", 0.0);
    if (heading < -180.0 || heading > 180.0) {
        throw input_error(
            "--heading-deg: must be in [-180, 180], got " + single_flag(r, "heading-deg"));
    }
    const double coast = number_flag(r, "coast", 60.0);
    if (!(coast > 0.0) || coast > 3600.0) {
        throw input_error("--coast: must be in (0, 3600] s, got " + single_flag(r, "coast"));
    }
    const auto exe = harbour::cli::executable_dir();
    const std::string scenario_path = r.count("scenario") != 0
        ? single_flag(r, "scenario")
        : harbour::config::find_share_file(harbour::scenario::default_scenario_relative, exe);
    const auto sc = harbour::scenario::load_scenario(scenario_path);
    const std::string ship_path = r.count("ship") != 0
        ? single_flag(r, "ship")
        : (sc.ship_file
                ? *sc.ship_file
                : harbour::config::find_share_file(harbour::config::default_ship_relative, exe));
    const auto ship = harbour::config::load_ship_file(ship_path);
    const auto hull = harbour::scenario::hull_from_ship(ship);
    if (sc.waves.model == "calm") {
        throw input_error(scenario_path + ": its waves are calm; nothing to compare");
    }

    struct series {
        const char* experiment;
        const char* condition;
        std::vector<sample> data;
    };
    std::vector<series> all;
    for (const bool in_waves : {false, true}) {
        auto make = [&] {
            coupled c{dyn::plant_model(ship),
                in_waves ? waves::make_wave_model(sc.waves, hull) : nullptr, {}, sc.dt_s,
                sc.substeps};
            return c;
        };
        coupled a = make();
        all.push_back({"straight", in_waves ? "waves" : "calm",
            straight(a, sc.goal.psi_rad, rpm, 120.0, coast)});
        coupled b = make();
        all.push_back({"docking", in_waves ? "waves" : "calm",
            docking(b, sc,
                sc.tolerance(in_waves ? harbour::scenario::condition::waves
                                      : harbour::scenario::condition::calm),
                heading * rad_per_deg, coast)});
    }

    const std::string out_path = single_flag(r, "out");
    const auto file = harbour::cli::open_output(out_path, "out");
    std::FILE* out = file.get();
    std::fputs("experiment,condition,t_s,u_mps,rpm\n", out);
    for (const auto& s : all) {
        for (const auto& x : s.data) {
            std::fprintf(
                out, "%s,%s,%.3f,%.6f,%.1f\n", s.experiment, s.condition, x.t_s, x.u_mps, x.rpm);
        }
    }
    // The numbers the picture shows, on stderr: speed 10 s and 30 s after the cut.
    harbour::cli::finish_output(out, out_path);
    for (const auto& s : all) {
        double u0 = 0, u10 = 0, u30 = 0;
        for (const auto& x : s.data) {
            if (std::abs(x.t_s) < 1e-6) {
                u0 = x.u_mps;
            }
            if (std::abs(x.t_s - 10.0) < 1e-6) {
                u10 = x.u_mps;
            }
            if (std::abs(x.t_s - 30.0) < 1e-6) {
                u30 = x.u_mps;
            }
        }
        std::fprintf(stderr,
            "harbour speed-cut: %-8s %-5s u at cut %.3f m/s, +10 s %.3f m/s, +30 s %.3f m/s\n",
            s.experiment, s.condition, u0, u10, u30);
    }
    return harbour::common::exit_ok;
}

const harbour::cli::registrar reg("speed-cut",
    "speed after the rpm cut, calm against waves (CSV for the "
    "docs/speed-after-cut.png picture)",
    run_speed_cut);

} // namespace
