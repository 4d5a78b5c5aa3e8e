#pragma once
// Training one network on samples of a log and turning it into a model file: the pieces
// `harbour train` is made of besides its flags, grid and progress line, shared with `harbour
// improve` (which retrains on the demonstrations and its own labelled runs every round).

#include "harbour/ann/fit.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/dataset/dataset.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <string>

namespace harbour::trainer {

// Hyper-parameters of one training, as `harbour train` takes them.
struct fit_request {
    dataset::split_options split;
    ann::architecture arch;
    ann::train_options train;
};

// The result of fit_one: the model (metrics and provenance filled in) and what came of it.
struct fit_outcome {
    ann::model model;
    ann::evaluation evaluation;
    dataset::split split;
};

// Splits `s`, fits the scalers on the training part, trains `r.arch` and makes the model, with
// provenance {data, split, seed, epochs, grid null, created_utc, harbour_version, kernel_isa,
// command} and metrics including test_mse_physical. `on_epoch(epoch, loss)` reports progress.
// Throws common::input_error for a split that cannot be made, common::domain_error when
// training diverges.
fit_outcome fit_one(const dataset::samples& s, const dataset::selection& sel, const fit_request& r,
    const std::string& command_line, const std::function<void(int, double)>& on_epoch = {});

// Building blocks of fit_one (and of `harbour train --grid`).
nlohmann::json number_or_null(double v);
nlohmann::json evaluation_json(const ann::evaluation& e);
// Mean squared error per target in physical units (rad², rpm²) on the test part; null when it
// is empty.
nlohmann::json physical_test_mse(const ann::model& m, const ann::split_data& raw);
std::string utc_now(); // "2026-01-31T12:00:00Z"
nlohmann::json training_json(const ann::train_options& t, const ann::architecture& a);
ann::model make_model(const ann::train_options& t, const dataset::samples& s,
    const ann::prepared_data& p, const ann::evaluation& e, nlohmann::json metrics,
    nlohmann::json provenance);
// The metrics recorded with a single network: evaluation_json plus the definitions of its
// numbers.
nlohmann::json metrics_json(const ann::evaluation& e);

} // namespace harbour::trainer
