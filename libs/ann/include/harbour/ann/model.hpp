#pragma once
// A trained model as a controller needs it: the network, the scalers that map physical units to
// the network's standardised space and back, the meaning and unit of every input and output, and
// how it was made. The JSON model file (docs/training.md) is this struct, one to one.
//
// Doubles are written by nlohmann::json's shortest round-trip formatting, so save → load gives
// bit-identical weights and therefore bit-identical predictions (tested).

#include "harbour/ann/mlp.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace harbour::ann {

inline constexpr std::string_view model_format = "harbour-ann-model";
inline constexpr int model_version = 1;

struct quantity {
    std::string name; // e.g. "x", "rudder"
    std::string unit; // SI or "rpm": "m", "rad", "m/s", "rad/s", "rpm"
};

struct model {
    mlp network; // on standardised inputs and outputs
    standard_scaler input_scaler; // physical features → network inputs
    standard_scaler output_scaler; // network outputs → physical targets
    std::vector<quantity> features;
    std::vector<quantity> targets;
    std::string feature_set; // name of the feature recipe (ann/features.hpp)
    nlohmann::json metrics = nlohmann::json::object(); // train_mse, test_mse, train_seconds, …
    nlohmann::json training = nlohmann::json::object(); // hyperparameters
    nlohmann::json provenance = nlohmann::json::object(); // data, split, seed, epochs, …

    // One sample: features in physical units (size = features.size()) → targets in physical
    // units. Throws common::domain_error if an input is not finite (naming it) or if the output
    // is not finite; common::input_error on a size mismatch.
    Eigen::VectorXd predict(const Eigen::VectorXd& x) const;
    // A batch, one column per sample; same checks.
    Eigen::MatrixXd predict_batch(const Eigen::MatrixXd& x) const;
};

nlohmann::json to_json(const model& m);
// Checks everything a controller relies on (format, version, shapes, finite numbers, known
// activation, scales > 0) and throws common::input_error "<origin>: <what is wrong, where>".
model model_from_json(const nlohmann::json& j, const std::string& origin);

// The file text (pretty-printed JSON) and its parser; parse errors (truncated, corrupt, not
// JSON) become common::input_error naming origin.
std::string to_text(const model& m);
model parse_model(std::string_view text, const std::string& origin);

// Write/read a model file. Throws common::input_error if the file cannot be written/read.
void save_model(const model& m, const std::string& path);
model load_model(const std::string& path);

} // namespace harbour::ann
