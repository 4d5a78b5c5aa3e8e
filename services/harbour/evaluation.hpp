#pragma once
// Flying a batch of drawn runs and summarising what came of them: the pieces `harbour evaluate`
// is made of, kept apart from its flags so that another command (rounds of fly → label →
// retrain) can draw held-out runs, fly them with any commander over K vessels in parallel, and
// read the same summary. `harbour campaign` draws its random starts and berths through the same
// functions, so a campaign and an evaluation with the same seeds fly the same runs.

#include "cosim_session.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/scenario/scenario.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace harbour::cli {

// The default seed of held-out draws: the scenario's [run] seed + 1 000 000. A campaign's
// random starts and berths default to the scenario's seed itself, so an evaluation with its
// defaults never flies a start or berth a default training campaign flew (different seeds of
// std::mt19937_64 give unrelated streams).
inline constexpr std::uint64_t held_out_seed_offset = 1'000'000;
std::uint64_t held_out_seed(const scenario::scenario& sc);

// A run's goal at the scenario's own berth: the condition's fraction of each component (the
// paper's criterion).
guidance::docking_goal scenario_goal(const scenario::scenario& sc, scenario::condition c);
// At a drawn berth: the scenario's absolute tolerance for drawn berths (scenario.hpp,
// drawn_berth_tolerance). Throws common::input_error naming [berths] when one of its bounds is
// 0 (a scenario berth at 0° heading or on an axis, without tolerances of its own).
guidance::docking_goal drawn_goal(
    const scenario::scenario& sc, scenario::condition c, const scenario::berth& b);

// One run to fly: where it starts and where it is going.
struct drawn_run {
    scenario::condition condition = scenario::condition::calm;
    dynamics::state initial{};
    guidance::docking_goal goal{};
    bool drawn_berth = false; // goal drawn from [berths] rather than the scenario's berth
};

// `count` runs in `condition`: start i from sc.starts drawn with `start_seed`, and with
// `berth_seed` berth i from sc.berths (absolute tolerance), else the scenario's berth.
struct draw_request {
    scenario::condition condition = scenario::condition::calm;
    std::size_t count = 0;
    std::uint64_t start_seed = 0;
    std::optional<std::uint64_t> berth_seed;
};
std::vector<drawn_run> draw_runs(const scenario::scenario& sc, const draw_request& r);

// What every run of a batch shares besides its start and goal.
struct batch_settings {
    std::uint64_t run_seed = 1; // RunControl seed (irregular wave phases)
    double time_limit_s = 400.0; // sim time before TIMEOUT (s)
    double step_timeout_s = 2.0; // lockstep wall time per answer before ABORTED (s)
    double run_timeout_s = 120.0; // wall time per run before the session gives up on it (s)
};
// Lockstep run specs for `runs`, with run ids first_run_id, first_run_id + 1, … and the
// scenario's step, substeps and waves.
std::vector<run_spec> make_specs(const scenario::scenario& sc, const std::vector<drawn_run>& runs,
    std::uint32_t first_run_id, const batch_settings& b);

struct batch_result {
    std::vector<run_result> results; // by plan index; outcome "-" for a run never flown
    std::string stop_reason; // why the session stopped early ("" if it did not)
    bool logger_ok = false; // the logger exited cleanly
    double discovery_s = 0.0; // children started and linked (s, wall)
    double runs_wall_s = 0.0; // the runs themselves (s, wall)
};
// Starts a session with `so` (wave provider added when a spec is in waves), flies every spec
// over its vessels, stops it. `ready` is called once the children are up (with the session, to
// print what runs), `progress` for each run in plan order as it finishes. Throws what
// cosim_session throws when the children do not come up.
batch_result fly_batch(session_options so, const std::vector<run_spec>& specs,
    const std::function<void(const cosim_session&)>& ready = {},
    const std::function<void(std::size_t, const run_result&)>& progress = {});

// Quantiles by linear interpolation between order statistics (the R-7 / numpy default rule):
// p at position p·(n − 1) of the sorted values. NaN everywhere when count is 0.
struct quantiles {
    static constexpr double none = std::numeric_limits<double>::quiet_NaN();
    std::size_t count = 0;
    double min = none, p10 = none, p50 = none, p90 = none, max = none;
};
// Non-finite values are left out.
quantiles quantiles_of(std::vector<double> values);
// The fraction-p quantile (p in [0, 1]) of `sorted` (ascending, finite, non-empty).
double quantile_sorted(const std::vector<double>& sorted, double p);

struct evaluation_summary {
    std::size_t total = 0; // runs planned
    std::size_t flown = 0; // runs that ended with a verdict (outcome not "-")
    std::size_t docked = 0;
    std::map<std::string, std::size_t> outcomes; // outcome → count ("-": never flown)
    quantiles time_s; // sim time to DOCKED, docked runs only (s)
    quantiles position_error_m; // final √(Δx² + Δy²), every flown run (m)
    quantiles heading_error_deg; // final |Δψ|, every flown run (deg)
    std::vector<std::size_t> failures; // plan indices of every run that did not dock
};
evaluation_summary summarise(const std::vector<run_result>& results);

// One run as JSON: run_id, vessel, condition, initial {x, y, psi_deg, u}, berth {x, y,
// psi_deg}, tolerance {x_m, y_m, psi_deg}, outcome, reason, time_s, final {x, y, psi_deg, u},
// error {x, y, psi_deg} (numbers that do not exist are null).
nlohmann::json run_json(const drawn_run& run, const run_result& result);
// docked, total, flown, outcomes, time_s, position_error_m, heading_error_deg (quantile
// objects {count, min, p10, p50, p90, max}), failures (run_json of each run that did not dock)
// and runs (run_json of every run, in plan order).
nlohmann::json summary_json(const evaluation_summary& s, const std::vector<drawn_run>& runs,
    const std::vector<run_result>& results);
nlohmann::json quantiles_json(const quantiles& q);

} // namespace harbour::cli
