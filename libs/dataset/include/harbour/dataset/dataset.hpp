#pragma once
// Training data from a harbour log: runs selected by condition and commander, turned into
// feature/target matrices by a feature recipe (harbour/ann/features.hpp), and split into
// training, validation and test parts either over samples (the paper's random 75/25) or over
// whole runs (by-run: the honest split — a run is never seen in part).

#include "harbour/ann/features.hpp"
#include "harbour/ann/fit.hpp"
#include "harbour/logstore/records.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace harbour::dataset {

enum class condition_filter { calm, waves, all };
// "calm", "waves", "all"; common::input_error otherwise.
condition_filter condition_from_string(std::string_view s);
std::string_view to_string(condition_filter c);

struct selection {
    condition_filter condition = condition_filter::all;
    std::string commander; // empty: any commander
    bool only_docked = false; // keep runs whose outcome is DOCKED
    // Leave out runs whose log is known to be incomplete (runs.complete = 0: a sample the run
    // must have is missing). Runs not decided (complete NULL: old logs, a logger that never
    // decided) are taken.
    bool only_complete = true;
    // Empty: a sample's target is the command that answered its state. A source ("PILOT"): the
    // command of that source where one answered it, else what that source in shadow would have
    // commanded (the log's shadow_commands), so that runs another commander flew teach what the
    // demonstrator would have done in their states; states it labelled neither way are left out.
    std::string label_source;
};

struct run_summary {
    std::string vessel_id;
    std::int64_t run_id = 0;
    std::string condition;
    std::string commander;
    std::string outcome; // "" while running / never ended
    std::optional<bool> complete; // runs.complete: empty when not decided
    double psi0_rad = 0;
    ann::berth_pose berth;
    std::size_t samples = 0;
};

// One column per sample (states ⋈ commands on vessel_id, run_id, step); targets are rudder
// (rad), rpm.
struct samples {
    ann::feature_set features = ann::feature_set::paper;
    Eigen::MatrixXd x; // (features × n)
    Eigen::MatrixXd y; // (2 × n)
    std::vector<std::size_t> run_index; // per sample: index into runs
    std::vector<std::int64_t> step; // per sample
    std::vector<run_summary> runs; // runs that gave at least one sample, by run_id and vessel
    std::size_t dropped_non_finite = 0; // rows skipped because a value was NaN/inf
    // Runs the selection matched but left out because their log is incomplete (only_complete),
    // by run_id and vessel: for the trainer to say so.
    std::vector<logstore::run_key> left_out_incomplete;
    std::string source; // the database path
};

// Reads the log through libs/logstore. Throws common::input_error if the file is not a harbour
// log, or if the selection leaves no sample (the message lists what the log does hold, and the
// incomplete runs it left out).
samples load(const std::string& db_path, const selection& sel, ann::feature_set features);

enum class split_kind { random, by_run };
split_kind split_from_string(std::string_view s); // "random", "by-run"
std::string_view to_string(split_kind k);

struct split_options {
    split_kind kind = split_kind::random;
    double test_fraction = 0.25; // of all samples (random) or runs (by-run); in (0, 1)
    double validation_fraction = 0.1; // of what is left for training; [0, 1); 0: none
    std::uint64_t seed = 0;
};

// Sample indices of each part (ascending), and for by-run the run ids of each part.
struct split {
    split_options options;
    std::vector<std::size_t> train, validation, test;
    std::vector<std::int64_t> train_runs, validation_runs, test_runs; // by-run only
};

// Shuffles with harbour::ann::rng (seeded from options.seed, a stream of its own) and takes
// ⌈fraction·n⌉ for test, then ⌈validation_fraction·rest⌉ for validation, as scikit-learn's
// train_test_split / GroupShuffleSplit round. Throws common::input_error when a part would be
// empty: no samples; by-run with fewer than 2 runs (3 with a validation part); a fraction
// outside its range.
split make_split(const samples& s, const split_options& o);

// The split as matrices for ann::prepare.
ann::split_data gather(const samples& s, const split& sp);

// "2 incomplete runs (boat1/6, boat1/7)": the runs load() left out, for messages.
std::string describe_left_out(const samples& s);

// Provenance records for the model file: data {db, condition, commander, runs, samples, …,
// only_complete, left_out_incomplete} and split {kind, fractions, seed, sizes, run ids}.
nlohmann::json data_json(const samples& s, const selection& sel);
nlohmann::json split_json(const samples& s, const split& sp);

// Writes the samples with their part as CSV (run_id, step, part, features…, rudder, rpm), every
// double with 17 significant digits, for side-by-side benchmarks. Throws common::input_error
// if the file cannot be written.
void write_csv(const std::string& path, const samples& s, const split& sp);

} // namespace harbour::dataset
