#include "harbour/ann/mlp.hpp"

#include "harbour/ann/random.hpp"
#include "harbour/common/error.hpp"
#include "kernels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace harbour::ann {

std::string_view to_string(activation a)
{
    switch (a) {
    case activation::identity:
        return "identity";
    case activation::logistic:
        return "logistic";
    case activation::tanh:
        return "tanh";
    case activation::relu:
        return "relu";
    }
    return "relu";
}

activation activation_from_string(std::string_view name)
{
    for (auto a :
        {activation::identity, activation::logistic, activation::tanh, activation::relu}) {
        if (name == to_string(a)) {
            return a;
        }
    }
    throw common::input_error("unknown activation '" + std::string(name)
        + "' (expected relu, tanh, logistic or identity)");
}

mlp::mlp(std::vector<int> layer_sizes, activation hidden)
    : sizes_(std::move(layer_sizes))
    , hidden_(hidden)
{
    if (sizes_.size() < 2) {
        throw common::input_error("a network needs at least an input and an output layer");
    }
    for (int s : sizes_) {
        if (s < 1) {
            throw common::input_error(
                "every layer needs at least one unit (got " + std::to_string(s) + ")");
        }
    }
    for (std::size_t i = 0; i + 1 < sizes_.size(); ++i) {
        layers_.push_back(dense_layer{
            Eigen::MatrixXd::Zero(sizes_[i + 1], sizes_[i]), Eigen::VectorXd::Zero(sizes_[i + 1])});
    }
}

void mlp::glorot_init(rng& r)
{
    const double factor = hidden_ == activation::logistic ? 2.0 : 6.0;
    for (auto& l : layers_) {
        const auto fan_out = l.weights.rows();
        const auto fan_in = l.weights.cols();
        const double bound = std::sqrt(factor / static_cast<double>(fan_in + fan_out));
        for (Eigen::Index i = 0; i < fan_in; ++i) {
            for (Eigen::Index o = 0; o < fan_out; ++o) {
                l.weights(o, i) = r.uniform(-bound, bound);
            }
        }
        for (Eigen::Index o = 0; o < fan_out; ++o) {
            l.bias(o) = r.uniform(-bound, bound);
        }
    }
}

std::size_t mlp::parameter_count() const
{
    std::size_t n = 0;
    for (const auto& l : layers_) {
        n += static_cast<std::size_t>(l.weights.size() + l.bias.size());
    }
    return n;
}

Eigen::MatrixXd mlp::forward(const Eigen::MatrixXd& x) const
{
    if (x.rows() != inputs()) {
        throw common::input_error("network expects " + std::to_string(inputs())
            + " inputs per sample, got " + std::to_string(x.rows()));
    }
    // Chunks of at most `chunk` samples, transposed into the kernels' batch-major layout.
    constexpr Eigen::Index chunk = 256;
    int widest = 0;
    for (int s : sizes_) {
        widest = std::max(widest, s);
    }
    std::vector<double> a(static_cast<std::size_t>(chunk * widest));
    std::vector<double> b(a.size());
    Eigen::MatrixXd y(outputs(), x.cols());
    const auto act = static_cast<kernels::act>(static_cast<int>(hidden_));
    for (Eigen::Index start = 0; start < x.cols(); start += chunk) {
        const Eigen::Index nb = std::min(chunk, x.cols() - start);
        const Eigen::Index rows
            = (nb + kernels::kernel_rows - 1) / kernels::kernel_rows * kernels::kernel_rows;
        std::fill(a.begin(), a.end(), 0.0);
        for (Eigen::Index k = 0; k < x.rows(); ++k) {
            for (Eigen::Index j = 0; j < nb; ++j) {
                a[static_cast<std::size_t>(j + k * rows)] = x(k, start + j);
            }
        }
        for (std::size_t l = 0; l < layers_.size(); ++l) {
            kernels::dense_forward(l + 1 < layers_.size() ? act : kernels::act::identity, b.data(),
                a.data(), layers_[l].weights.data(), layers_[l].bias.data(), rows, sizes_[l + 1],
                sizes_[l]);
            std::swap(a, b);
        }
        for (Eigen::Index k = 0; k < y.rows(); ++k) {
            for (Eigen::Index j = 0; j < nb; ++j) {
                y(k, start + j) = a[static_cast<std::size_t>(j + k * rows)];
            }
        }
    }
    return y;
}

void apply_activation(activation a, Eigen::Ref<Eigen::MatrixXd> z)
{
    const auto act = static_cast<kernels::act>(static_cast<int>(a));
    for (Eigen::Index c = 0; c < z.cols(); ++c) {
        kernels::activate(act, z.col(c).data(), z.rows());
    }
}

standard_scaler standard_scaler::fit(const Eigen::MatrixXd& x)
{
    if (x.cols() < 1) {
        throw common::input_error("cannot fit a scaler to zero samples");
    }
    // Plain sums in sample order (not Eigen's reductions, whose order follows the SIMD width the
    // library was compiled for): the scalers feed every training, so they must not depend on
    // compiler flags for a seed to give one model everywhere.
    standard_scaler s;
    const Eigen::Index n = x.cols();
    s.mean.resize(x.rows());
    s.scale.resize(x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
        double sum = 0.0;
        for (Eigen::Index j = 0; j < n; ++j) {
            sum += x(i, j);
        }
        const double mean = sum / static_cast<double>(n);
        double sq = 0.0;
        for (Eigen::Index j = 0; j < n; ++j) {
            const double d = x(i, j) - mean;
            sq += d * d;
        }
        const double scale = std::sqrt(sq / static_cast<double>(n));
        s.mean(i) = mean;
        s.scale(i) = scale >= 10.0 * std::numeric_limits<double>::epsilon() ? scale : 1.0;
    }
    return s;
}

Eigen::MatrixXd standard_scaler::transform(const Eigen::MatrixXd& x) const
{
    if (x.rows() != mean.size()) {
        throw common::input_error("scaler expects " + std::to_string(mean.size()) + " rows, got "
            + std::to_string(x.rows()));
    }
    return ((x.colwise() - mean).array().colwise() / scale.array()).matrix();
}

Eigen::MatrixXd standard_scaler::inverse_transform(const Eigen::MatrixXd& z) const
{
    if (z.rows() != mean.size()) {
        throw common::input_error("scaler expects " + std::to_string(mean.size()) + " rows, got "
            + std::to_string(z.rows()));
    }
    return ((z.array().colwise() * scale.array()).matrix().colwise() + mean);
}

} // namespace harbour::ann
