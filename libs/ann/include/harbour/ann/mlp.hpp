#pragma once
// A dense multilayer perceptron with one hidden activation for every hidden layer and a linear
// (identity) output layer — the network family of scikit-learn's MLPRegressor and of the paper.
//
// Data layout, everywhere in harbour::ann: one COLUMN per sample. A batch of n samples with k
// features is a (k × n) column-major Eigen::MatrixXd, so each sample is contiguous in memory and
// a layer is z = W·a + b with W of shape (units out × units in).

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::ann {

class rng;

enum class activation { identity, logistic, tanh, relu };

// "identity", "logistic", "tanh", "relu" (scikit-learn's names).
std::string_view to_string(activation a);
// Parses the names above; throws common::input_error naming the accepted values otherwise.
activation activation_from_string(std::string_view name);

struct dense_layer {
    Eigen::MatrixXd weights; // (units out × units in)
    Eigen::VectorXd bias; // (units out)
};

class mlp {
public:
    mlp() = default;
    // layer_sizes = {inputs, hidden..., outputs}: at least two entries, each ≥ 1, else
    // common::input_error. Weights and biases start at zero; see glorot_init.
    mlp(std::vector<int> layer_sizes, activation hidden);

    // scikit-learn's initialisation: for each layer, bound = sqrt(f / (fan_in + fan_out)) with
    // f = 2 for logistic and 6 otherwise; weights then biases uniform in [−bound, bound). The
    // weights are drawn fan-in-major (sklearn's coefs_[i][in][out] in C order), i.e. W(out, in)
    // with `in` in the outer loop.
    void glorot_init(rng& r);

    const std::vector<int>& layer_sizes() const { return sizes_; }
    activation hidden_activation() const { return hidden_; }
    int inputs() const { return sizes_.empty() ? 0 : sizes_.front(); }
    int outputs() const { return sizes_.empty() ? 0 : sizes_.back(); }
    std::size_t parameter_count() const;

    std::vector<dense_layer>& layers() { return layers_; }
    const std::vector<dense_layer>& layers() const { return layers_; }

    // Forward pass of a batch (inputs × n) → (outputs × n) through the trainer's kernels, so a
    // prediction equals what the trainer evaluated, bit for bit. Allocates scratch per call.
    Eigen::MatrixXd forward(const Eigen::MatrixXd& x) const;

private:
    std::vector<int> sizes_;
    activation hidden_ = activation::relu;
    std::vector<dense_layer> layers_;
};

// Applies a hidden activation in place, with the trainer's own code (tanh and logistic through a
// vectorised e^x accurate to ~1 ulp; tanh(z) = 2/(1 + e^{−2z}) − 1, absolute error ~1e−16).
void apply_activation(activation a, Eigen::Ref<Eigen::MatrixXd> z);

// scikit-learn's StandardScaler: per row (feature), mean and population standard deviation
// (ddof 0) over the columns (samples); a scale below 10·machine-epsilon is replaced by 1, so a
// constant feature maps to 0 instead of dividing by zero.
struct standard_scaler {
    Eigen::VectorXd mean;
    Eigen::VectorXd scale;

    // x is (features × samples) with at least one column, else common::input_error.
    static standard_scaler fit(const Eigen::MatrixXd& x);
    Eigen::MatrixXd transform(const Eigen::MatrixXd& x) const;
    Eigen::MatrixXd inverse_transform(const Eigen::MatrixXd& z) const;
};

} // namespace harbour::ann
