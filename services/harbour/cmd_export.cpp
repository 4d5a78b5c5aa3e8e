// `harbour export --db FILE --run ID [--vessel V] --csv OUT`: one run of a log database as CSV,
// one row per step (docs/logging.md). Fixed printf formats: identical runs give byte-identical
// files. --vessel is needed only when several vessels have a run ID.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/logstore/reader.hpp"

#include <cxxopts.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

namespace {

constexpr double deg_per_rad = 180.0 / std::numbers::pi;

struct file_closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

// Writes the rows; returns how many states had no command of their own (zero-order hold used).
std::size_t write_csv(
    std::FILE* out, const std::vector<harbour::logstore::step_row>& steps, bool waves, bool geo)
{
    std::fputs("t,x,y,psi_deg,u,v,r_deg_s,rudder_deg,rpm", out);
    if (waves) {
        std::fputs(",wave_x_n,wave_y_n,wave_n_nm", out);
    }
    // After every older column, so scripts that read those by position keep working.
    std::fputs(geo ? ",valid,lat_deg,lon_deg,fix_quality,h_accuracy_m,measured_ns\n" : "\n", out);
    // Zero-order hold: what the plant holds when a step has no command (the last state of a
    // run) is the previous command; before any command, rudder 0 and rpm 0.
    double rudder = 0.0, rpm = 0.0;
    double wx = 0.0, wy = 0.0, wn = 0.0;
    std::size_t held = 0;
    for (const auto& row : steps) {
        if (row.command) {
            rudder = row.command->rudder;
            rpm = row.command->rpm;
        } else {
            ++held;
        }
        if (row.wave) {
            wx = row.wave->x_n;
            wy = row.wave->y_n;
            wn = row.wave->n_nm;
        }
        const auto& s = row.state;
        std::fprintf(out, "%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f", s.t, s.x, s.y,
            s.psi * deg_per_rad, s.u, s.v, s.r * deg_per_rad, rudder * deg_per_rad, rpm);
        if (waves) {
            std::fprintf(out, ",%.3f,%.3f,%.3f", wx, wy, wn);
        }
        if (geo) {
            // A state without a fix leaves its geo fields empty: there is nothing to hold.
            const auto& n = row.nav;
            std::fprintf(out, ",%lld", static_cast<long long>(n ? n->valid : 0));
            if (n && n->lat_deg && n->lon_deg) {
                std::fprintf(out, ",%.9f,%.9f,%lld", *n->lat_deg, *n->lon_deg,
                    static_cast<long long>(n->fix_quality.value_or(0)));
            } else {
                std::fputs(",,,", out);
            }
            if (n) {
                std::fprintf(
                    out, ",%.3f,%lld", n->h_accuracy_m, static_cast<long long>(n->measured_ns));
            } else {
                std::fputs(",,", out);
            }
        }
        std::fputc('\n', out);
    }
    return held;
}

int run_export(int argc, char** argv)
{
    cxxopts::Options opts(argv[0], "Export one run of a harbour log database as CSV.");
    opts.add_options()("db", "log database (SQLite file written by harbour-logger)",
        cxxopts::value<std::string>())(
        "run", "run_id to export (see harbour runs)", cxxopts::value<long long>())("vessel",
        "vessel of the run (needed only when several vessels have a run of that id)",
        cxxopts::value<std::string>())("csv", "output CSV file ('-' for standard output)",
        cxxopts::value<std::string>())("h,help", "this help");
    const auto parsed = harbour::cli::parse_or_help(opts, argc, argv,
        "Columns: t (s), x, y (m, north/east), psi_deg, u, v (m/s), r_deg_s, "
        "rudder_deg, rpm (per motor); plus wave_x_n, wave_y_n (N), wave_n_nm "
        "(N·m) for runs with waves; plus valid, lat_deg, lon_deg (WGS-84), "
        "fix_quality, h_accuracy_m (m), measured_ns (UTC) for runs with a "
        "geographic fix (a navigation feed). Row k is state k with command k; "
        "the last state holds the previous command (zero-order hold).\n");
    if (!parsed) {
        return harbour::common::exit_ok;
    }
    const auto& args = *parsed;
    for (const char* required : {"db", "run", "csv"}) {
        if (!args.count(required)) {
            throw harbour::common::input_error(std::string("--") + required + " is required");
        }
    }
    const auto db_path = args["db"].as<std::string>();
    const auto run_id = static_cast<std::int64_t>(args["run"].as<long long>());
    const auto csv_path = args["csv"].as<std::string>();

    const harbour::logstore::reader log(db_path);
    std::optional<harbour::logstore::run_info> run;
    if (args.count("vessel")) {
        const auto vessel = args["vessel"].as<std::string>();
        run = log.run(vessel, run_id);
        if (!run) {
            const auto vessels = log.vessels_of(run_id);
            std::string msg = "--vessel: no run " + std::to_string(run_id) + " of vessel '" + vessel
                + "' in " + db_path;
            if (vessels.empty()) {
                msg += " (see harbour runs --db " + db_path + ")";
            } else {
                msg += " (run ";
                msg += std::to_string(run_id);
                msg += vessels.size() == 1 ? " exists for vessel " : " exists for vessels ";
                for (std::size_t i = 0; i < vessels.size(); ++i) {
                    // Two appends, not ", " + v: GCC 12 warns falsely (-Wrestrict) on the latter.
                    if (i != 0) {
                        msg += ", ";
                    }
                    msg += vessels[i];
                }
                msg += ')';
            }
            throw harbour::common::input_error(msg);
        }
    } else {
        // Throws logstore::ambiguous_run (one line naming the vessels, exit 2) when several
        // vessels have a run of this id.
        run = log.run(run_id);
        if (!run) {
            throw harbour::common::input_error("--run: no run " + std::to_string(run_id) + " in "
                + db_path + " (see harbour runs --db " + db_path + ")");
        }
    }
    const auto steps = log.steps(run->vessel_id, run_id);
    const bool waves = log.has_waves(run->vessel_id, run_id);
    const bool geo = log.has_geo(run->vessel_id, run_id);

    std::unique_ptr<std::FILE, file_closer> owned;
    std::FILE* out = stdout;
    if (csv_path != "-") {
        owned.reset(std::fopen(csv_path.c_str(), "w"));
        if (!owned) {
            throw harbour::common::input_error(
                "--csv: cannot write " + csv_path + ": " + std::strerror(errno));
        }
        out = owned.get();
    }
    const std::size_t held = write_csv(out, steps, waves, geo);
    if (std::fflush(out) != 0 || std::ferror(out)) {
        throw std::runtime_error("writing " + csv_path + " failed: " + std::strerror(errno));
    }
    if (csv_path != "-") {
        std::cerr << "harbour export: run " << run_id << ": " << steps.size() << " rows → "
                  << csv_path << '\n';
    }
    if (run->gaps > 0) {
        std::cerr << "harbour export: warning: run " << run_id << " has " << run->gaps
                  << " missing steps (runs.gaps); held commands fill them\n";
    } else if (held > 1) {
        std::cerr << "harbour export: warning: " << held << " states without a command\n";
    }
    return harbour::common::exit_ok;
}

const harbour::cli::registrar reg(
    "export", "write one logged run as CSV (one row per step)", run_export);

} // namespace
