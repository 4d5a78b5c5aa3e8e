#pragma once
// One retraining of harbour-trainer, without DDS: every labelled sample of the log so far, one
// network fitted on them (training.hpp), and the verdict whether it is better than the model
// published last. "Better" is measured on this training's own test part, which neither network
// was fitted on (the previous one was trained on less data, never on these held-out states):
// the score is the sum over the targets of test MSE / variance of that target, so rudder (rad)
// and rpm weigh alike, and 1.0 is what predicting the mean would give.

#include "harbour/ann/model.hpp"
#include "harbour/dataset/dataset.hpp"
#include "harbour/trainer/training.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>

namespace harbour::trainer {

struct retrain_request {
    std::string db; // the log
    dataset::selection selection;
    ann::feature_set features = ann::feature_set::kinematic;
    fit_request fit;
    std::string command_line; // recorded in the model's provenance
};

struct retrain_result {
    ann::model model;
    ann::evaluation evaluation;
    std::size_t runs = 0;
    long long samples = 0;
    double score = 0.0; // the new model's (see above)
    std::optional<double> previous_score; // the previous model's on the same test part
    bool better = false; // no previous model, other features, or a lower score
};

// Σ_t MSE_t / Var_t over the test part of `raw`, in physical units; NaN when the test part is
// empty. Throws common::input_error if `m` takes another number of features than `raw` has.
double relative_test_error(const ann::model& m, const ann::split_data& raw);

// Trains on what `r` selects now. `previous` (may be null) is the model published last.
// `on_epoch(epoch, loss)` reports progress and may throw to abandon the training. Throws what
// dataset::load and fit_one throw.
retrain_result retrain(const retrain_request& r, const ann::model* previous,
    const std::function<void(int, double)>& on_epoch = {});

// The hyper-parameters recorded in a model file (architecture, epochs, batch size, alpha,
// learning rate, seed, split fractions), for training its successors the same way; what the
// record lacks takes harbour train's defaults. An unknown recorded activation is an input_error
// naming it.
fit_request recorded_request(const ann::model& m);
// The same from the two records themselves (a model's `training` and `provenance`).
fit_request recorded_request(const nlohmann::json& training, const nlohmann::json& provenance);

} // namespace harbour::trainer
