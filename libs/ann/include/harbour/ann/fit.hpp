#pragma once
// From split data to trained, evaluated networks: standardise with scalers fitted on the training
// part only, train one configuration or a grid of them (in parallel, results independent of the
// thread count), measure train/validation/test MSE on the standardised targets, and build the
// model file.

#include "harbour/ann/model.hpp"
#include "harbour/ann/train.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace harbour::ann {

// Raw (physical-unit) matrices, one column per sample. validation and test may be empty.
struct split_data {
    Eigen::MatrixXd x_train, y_train;
    Eigen::MatrixXd x_validation, y_validation;
    Eigen::MatrixXd x_test, y_test;
};

// The same data standardised with scalers fitted on the training part.
struct prepared_data {
    standard_scaler input_scaler, output_scaler;
    Eigen::MatrixXd x_train, y_train, x_validation, y_validation, x_test, y_test;
};

// Throws common::input_error if there are no training samples or the shapes disagree.
prepared_data prepare(const split_data& raw);

struct architecture {
    activation hidden = activation::relu;
    int layers = 5; // hidden layers
    int width = 15; // units per hidden layer
};
std::string describe(const architecture& a); // "relu 5×15"

// The paper's grid (docs/training.md, "Grid and selection"): activation {relu, tanh, logistic,
// identity} × layers 1..5 × width {3, 6, 9, 12, 15}, in that nesting order (100 points).
std::vector<architecture> paper_grid();

struct evaluation {
    architecture arch;
    train_result result;
    // MSE on standardised targets, mean over samples and both outputs, with the final network
    // (NaN where the part is empty).
    double train_mse = 0.0;
    double validation_mse = 0.0;
    double test_mse = 0.0;
    std::string error; // non-empty: training diverged (common::domain_error), metrics are NaN
};

evaluation train_and_evaluate(
    const prepared_data& data, const architecture& arch, const train_options& options);

// Called from worker threads: configuration index, its epoch (1-based), the epoch's training
// loss; and once with epoch 0 when that configuration is finished (trained, stopped or diverged).
using grid_progress = std::function<void(std::size_t config, int epoch, double train_loss)>;

// Trains every architecture with the same options (the same seed for each, as sklearn with a
// fixed random_state), on `jobs` threads (≥ 1). Each configuration runs on one thread from start
// to end, so its result does not depend on `jobs`. Results are in the order of `grid`. A
// configuration that diverges is recorded with its error and NaN metrics; any other exception
// stops the grid and is rethrown after the workers end.
std::vector<evaluation> run_grid(const prepared_data& data, const std::vector<architecture>& grid,
    const train_options& options, int jobs, const grid_progress& progress = {});

// Relative cost of one epoch of an architecture on one sample (multiply-adds plus activations),
// for progress estimates and for handing the biggest jobs out first.
double epoch_cost(const architecture& a, int inputs, int outputs);

// Indices of the best evaluation by validation MSE (the honest choice) and by training MSE (the
// paper's choice); ties go to the earlier configuration. Throws if `all` is empty or, for the
// validation choice, if no validation MSE is finite.
std::size_t best_by_validation(const std::vector<evaluation>& all);
std::size_t best_by_training(const std::vector<evaluation>& all);

} // namespace harbour::ann
