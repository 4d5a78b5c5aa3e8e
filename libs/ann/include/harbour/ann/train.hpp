#pragma once
// Training of an mlp by minibatch Adam, reproducing scikit-learn's MLPRegressor (solver "adam")
// step for step: the same loss, the same L2 term per batch, the same gradient, the same Adam
// update, the same batch size rule. Only the random stream differs (harbour::ann::rng instead of
// numpy's), so harbour and sklearn agree in distribution, not bit for bit.
//
// The objective of one batch of n samples (sklearn's _backprop), on standardised data:
//   J = ½·Σ_samples Σ_outputs (ŷ − y)² / n + α/(2n)·Σ W²        (what the gradient is of)
// while the loss sklearn REPORTS (loss_, loss_curve_) averages the squared error over outputs too:
//   L = ½·mean_{samples,outputs} (ŷ − y)² + α/(2n)·Σ W²
// (the two differ by the factor "number of outputs" on the data term). Biases are not penalised.

#include "harbour/ann/mlp.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace harbour::ann {

struct adam_options {
    double learning_rate = 1e-3;
    double beta1 = 0.9;
    double beta2 = 0.999;
    double epsilon = 1e-8;
};

enum class stopping {
    none, // run every epoch (the paper's "5000 epochs")
    train_plateau, // sklearn's default without early stopping: training loss stalls
    validation, // early stopping on the validation set; the best weights are kept
};

struct train_options {
    int epochs = 200; // sklearn's max_iter
    int batch_size = 200; // effective batch: min(batch_size, samples), sklearn's "auto"
    double alpha = 1e-4; // L2 penalty
    adam_options adam;
    bool shuffle = true; // reshuffle the sample order every epoch
    std::uint64_t seed = 0; // one stream: initial weights, then each epoch's permutation
    stopping stop = stopping::none;
    // Stopping rule of sklearn (tol, n_iter_no_change): an epoch counts as "no improvement" when
    // its score is not better than the best so far by more than tol; stop after more than
    // patience such epochs in a row. The score is the training loss L (train_plateau) or the
    // validation MSE on standardised targets (validation; close to sklearn's 1 − R² there).
    double tol = 1e-4;
    int patience = 10;
    // Called after every epoch from the training thread (progress display); may be empty.
    std::function<void(int epoch, double train_loss, double validation_mse)> on_epoch;
};

struct epoch_record {
    int epoch = 0; // 1-based
    double train_loss = 0.0; // sklearn's loss_: sample-weighted mean of L over the epoch's batches
    double train_mse = 0.0; // the same batches' mean squared error (no ½, no penalty), measured
                            // during the epoch while the weights moved
    double validation_mse = std::numeric_limits<double>::quiet_NaN(); // at epoch end; NaN: none
};

struct train_result {
    mlp network; // the final weights (or the best-validation ones)
    std::vector<epoch_record> history; // one record per epoch run
    int epochs_run = 0;
    int best_epoch = 0; // epoch whose weights `network` holds
    bool stopped_early = false;
    double seconds = 0.0; // wall time of the optimisation, initialisation included
};

// Trains a fresh network of the given shape (layer_sizes = {inputs, hidden..., outputs}) on
// (x, y), both one column per sample and standardised by the caller. x_val/y_val may have zero
// columns (no validation). Throws common::input_error on shape mismatch, no samples, or
// non-positive epochs/batch size; common::domain_error if the weights become non-finite.
train_result train(const std::vector<int>& layer_sizes, activation hidden, const Eigen::MatrixXd& x,
    const Eigen::MatrixXd& y, const Eigen::MatrixXd& x_val, const Eigen::MatrixXd& y_val,
    const train_options& options);

// Mean squared error of net on (x, y), averaged over samples and outputs (no ½, no penalty).
double mean_squared_error(const mlp& net, const Eigen::MatrixXd& x, const Eigen::MatrixXd& y);

struct batch_loss {
    double objective = 0.0; // J above: the function the gradient belongs to
    double sklearn_loss = 0.0; // L above
    double squared_error = 0.0; // Σ (ŷ − y)² over the batch
};

// One batch's loss and gradient through the trainer's own forward/backward code; grad gets the
// shape of net and holds ∂J/∂W, ∂J/∂b. (For tests: the gradient check.)
batch_loss loss_and_gradient(
    const mlp& net, const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, double alpha, mlp& grad);

} // namespace harbour::ann
