// Drawn batches of runs, flown and summarised (evaluation.hpp).

#include "evaluation.hpp"

#include "harbour/common/error.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace harbour::cli {

namespace {

constexpr double deg = std::numbers::pi / 180.0;

// A number JSON can hold, else null (NaN: a time that does not exist).
nlohmann::json number_or_null(double v)
{
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

} // namespace

std::uint64_t held_out_seed(const scenario::scenario& sc)
{
    return sc.seed + held_out_seed_offset;
}

guidance::docking_goal scenario_goal(const scenario::scenario& sc, scenario::condition c)
{
    guidance::docking_goal g;
    g.x_m = sc.goal.x_m;
    g.y_m = sc.goal.y_m;
    g.psi_rad = sc.goal.psi_rad;
    g.tolerance = sc.tolerance(c);
    return g;
}

guidance::docking_goal drawn_goal(
    const scenario::scenario& sc, scenario::condition c, const scenario::berth& b)
{
    const auto tol = sc.drawn_berth_tolerance(c);
    if (!(tol.x_m > 0.0 && tol.y_m > 0.0 && tol.psi_rad > 0.0)) {
        const std::string cond(scenario::name_of(c));
        throw common::input_error((sc.file.empty() ? std::string("scenario") : sc.file)
            + ": [berths]: the tolerance for drawn berths in " + cond
            + " derived from [berth] is 0 in a component (a berth on an axis or at 0°): give "
              "[berths] tolerance_"
            + cond + " = [x_m, y_m, psi_deg]");
    }
    guidance::docking_goal g;
    g.x_m = b.x_m;
    g.y_m = b.y_m;
    g.psi_rad = b.psi_rad;
    // The fraction stays in the goal for the log's `tolerance` column; every bound is absolute.
    g.tolerance = sc.tolerance(c);
    g.tolerance_x_m = tol.x_m;
    g.tolerance_y_m = tol.y_m;
    g.tolerance_psi_rad = tol.psi_rad;
    return g;
}

std::vector<drawn_run> draw_runs(const scenario::scenario& sc, const draw_request& r)
{
    const auto starts = scenario::draw_starts(sc.starts, r.count, r.start_seed);
    std::vector<scenario::berth> berths;
    if (r.berth_seed) {
        berths = scenario::draw_berths(sc.berths, r.count, *r.berth_seed);
    }
    std::vector<drawn_run> out;
    out.reserve(r.count);
    for (std::size_t i = 0; i < r.count; ++i) {
        drawn_run d;
        d.condition = r.condition;
        d.initial = starts[i];
        d.drawn_berth = r.berth_seed.has_value();
        d.goal = d.drawn_berth ? drawn_goal(sc, r.condition, berths[i])
                               : scenario_goal(sc, r.condition);
        out.push_back(d);
    }
    return out;
}

std::vector<run_spec> make_specs(const scenario::scenario& sc, const std::vector<drawn_run>& runs,
    std::uint32_t first_run_id, const batch_settings& b)
{
    std::vector<run_spec> specs;
    specs.reserve(runs.size());
    for (std::size_t i = 0; i < runs.size(); ++i) {
        run_spec s;
        s.run_id = first_run_id + static_cast<std::uint32_t>(i);
        s.condition = runs[i].condition;
        s.initial = runs[i].initial;
        s.goal = runs[i].goal;
        s.waves = sc.waves;
        s.seed = b.run_seed;
        s.dt_s = sc.dt_s;
        s.substeps = sc.substeps;
        s.time_limit_s = b.time_limit_s;
        s.step_timeout_s = b.step_timeout_s;
        s.run_timeout_s = b.run_timeout_s;
        specs.push_back(s);
    }
    return specs;
}

batch_result fly_batch(session_options so, const std::vector<run_spec>& specs,
    const std::function<void(const cosim_session&)>& ready,
    const std::function<void(std::size_t, const run_result&)>& progress)
{
    so.with_waves = so.with_waves || std::any_of(specs.begin(), specs.end(), [](const run_spec& s) {
        return s.condition == scenario::condition::waves;
    });
    batch_result out;
    cosim_session session(so);
    out.discovery_s = session.discovery_seconds();
    if (ready) {
        ready(session);
    }
    const auto t0 = std::chrono::steady_clock::now();
    out.results = session.run_all(specs, progress);
    out.runs_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.stop_reason = session.stop_reason();
    out.logger_ok = session.stop();
    return out;
}

double quantile_sorted(const std::vector<double>& sorted, double p)
{
    const double pos = p * static_cast<double>(sorted.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
    const double frac = pos - static_cast<double>(lo);
    return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

quantiles quantiles_of(std::vector<double> values)
{
    values.erase(
        std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
        values.end());
    quantiles q;
    q.count = values.size();
    if (values.empty()) {
        return q;
    }
    std::sort(values.begin(), values.end());
    q.min = values.front();
    q.p10 = quantile_sorted(values, 0.10);
    q.p50 = quantile_sorted(values, 0.50);
    q.p90 = quantile_sorted(values, 0.90);
    q.max = values.back();
    return q;
}

evaluation_summary summarise(const std::vector<run_result>& results)
{
    evaluation_summary s;
    s.total = results.size();
    std::vector<double> times, position, heading;
    for (std::size_t i = 0; i < results.size(); ++i) {
        const auto& r = results[i];
        ++s.outcomes[r.outcome];
        if (r.outcome == "DOCKED") {
            ++s.docked;
            times.push_back(r.t_s);
        } else {
            s.failures.push_back(i);
        }
        if (r.outcome != "-") {
            ++s.flown;
            position.push_back(std::hypot(r.err.x_m, r.err.y_m));
            heading.push_back(std::abs(r.err.psi_rad) / deg);
        }
    }
    s.time_s = quantiles_of(std::move(times));
    s.position_error_m = quantiles_of(std::move(position));
    s.heading_error_deg = quantiles_of(std::move(heading));
    return s;
}

nlohmann::json quantiles_json(const quantiles& q)
{
    return {{"count", q.count}, {"min", number_or_null(q.min)}, {"p10", number_or_null(q.p10)},
        {"p50", number_or_null(q.p50)}, {"p90", number_or_null(q.p90)},
        {"max", number_or_null(q.max)}};
}

nlohmann::json run_json(const drawn_run& run, const run_result& r)
{
    const auto b = guidance::bounds_of(run.goal);
    const bool flown = r.outcome != "-";
    nlohmann::json j{{"run_id", r.run_id}, {"vessel", r.vessel},
        {"condition", scenario::name_of(run.condition)},
        {"initial",
            {{"x", run.initial.x}, {"y", run.initial.y}, {"psi_deg", run.initial.psi / deg},
                {"u", run.initial.u}}},
        {"berth", {{"x", run.goal.x_m}, {"y", run.goal.y_m}, {"psi_deg", run.goal.psi_rad / deg}}},
        {"drawn_berth", run.drawn_berth},
        {"tolerance", {{"x_m", b.x_m}, {"y_m", b.y_m}, {"psi_deg", b.psi_rad / deg}}},
        {"outcome", r.outcome}, {"reason", r.reason}, {"time_s", number_or_null(r.t_s)}};
    if (flown && std::isfinite(r.t_s)) {
        j["final"] = {{"x", r.final_state.x}, {"y", r.final_state.y},
            {"psi_deg", r.final_state.psi / deg}, {"u", r.final_state.u}};
        j["error"] = {{"x", r.err.x_m}, {"y", r.err.y_m}, {"psi_deg", r.err.psi_rad / deg}};
    } else {
        j["final"] = nullptr;
        j["error"] = nullptr;
    }
    return j;
}

nlohmann::json summary_json(const evaluation_summary& s, const std::vector<drawn_run>& runs,
    const std::vector<run_result>& results)
{
    nlohmann::json failures = nlohmann::json::array();
    for (const auto i : s.failures) {
        failures.push_back(run_json(runs[i], results[i]));
    }
    nlohmann::json all = nlohmann::json::array();
    for (std::size_t i = 0; i < runs.size() && i < results.size(); ++i) {
        all.push_back(run_json(runs[i], results[i]));
    }
    nlohmann::json outcomes = nlohmann::json::object();
    for (const auto& [name, n] : s.outcomes) {
        outcomes[name] = n;
    }
    return {{"docked", s.docked}, {"total", s.total}, {"flown", s.flown}, {"outcomes", outcomes},
        {"time_s", quantiles_json(s.time_s)},
        {"position_error_m", quantiles_json(s.position_error_m)},
        {"heading_error_deg", quantiles_json(s.heading_error_deg)}, {"failures", failures},
        {"runs", all}};
}

} // namespace harbour::cli
