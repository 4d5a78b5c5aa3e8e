// The trainer's backpropagation against central finite differences of the same objective, for
// every hidden activation, with the L2 term on and a batch that is not a multiple of anything.

#include "harbour/ann/mlp.hpp"
#include "harbour/ann/random.hpp"
#include "harbour/ann/train.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ann = harbour::ann;

namespace {

Eigen::MatrixXd random_matrix(ann::rng& r, Eigen::Index rows, Eigen::Index cols, double scale)
{
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j) {
        for (Eigen::Index i = 0; i < rows; ++i) {
            m(i, j) = r.uniform(-scale, scale);
        }
    }
    return m;
}

// Largest relative error max|g − g_fd| / max(|g|, |g_fd|, floor) over every parameter.
double worst_relative_error(ann::activation act)
{
    ann::rng r(42);
    ann::mlp net({3, 7, 5, 2}, act);
    net.glorot_init(r);
    // Biases away from zero so that ReLU units are not sitting on their kink.
    const Eigen::MatrixXd x = random_matrix(r, 3, 13, 2.0);
    const Eigen::MatrixXd y = random_matrix(r, 2, 13, 1.0);
    const double alpha = 0.3; // large, so a wrong penalty gradient would show

    ann::mlp grad;
    ann::loss_and_gradient(net, x, y, alpha, grad);

    double worst = 0.0;
    const double h = 1e-5;
    auto objective = [&](const ann::mlp& m) {
        ann::mlp scratch;
        return ann::loss_and_gradient(m, x, y, alpha, scratch).objective;
    };
    for (std::size_t l = 0; l < net.layers().size(); ++l) {
        auto check = [&](double& p, double g) {
            const double keep = p;
            p = keep + h;
            const double up = objective(net);
            p = keep - h;
            const double down = objective(net);
            p = keep;
            const double fd = (up - down) / (2.0 * h);
            const double denom = std::max({std::abs(g), std::abs(fd), 1e-3});
            worst = std::max(worst, std::abs(g - fd) / denom);
        };
        auto& layer = net.layers()[l];
        for (Eigen::Index i = 0; i < layer.weights.size(); ++i) {
            check(layer.weights.data()[i], grad.layers()[l].weights.data()[i]);
        }
        for (Eigen::Index i = 0; i < layer.bias.size(); ++i) {
            check(layer.bias.data()[i], grad.layers()[l].bias.data()[i]);
        }
    }
    return worst;
}

} // namespace

class ann_gradient_check : public ::testing::TestWithParam<ann::activation> { };

TEST_P(ann_gradient_check, backprop_matches_central_differences)
{
    const double worst = worst_relative_error(GetParam());
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", worst);
    RecordProperty("worst_relative_error", buf);
    EXPECT_LT(worst, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(every_activation, ann_gradient_check,
    ::testing::Values(ann::activation::relu, ann::activation::tanh, ann::activation::logistic,
        ann::activation::identity),
    [](const auto& info) { return std::string(ann::to_string(info.param)); });

TEST(ann_loss, matches_sklearn_definitions)
{
    // A network with zero weights predicts its output bias: the losses are then known by hand.
    ann::mlp net({2, 3, 2}, ann::activation::tanh);
    net.layers()[1].bias << 1.0, -2.0;
    net.layers()[0].weights(0, 0) = 0.5; // penalised; does not reach the output (next W is 0)
    Eigen::MatrixXd x(2, 4);
    x << 1, 2, 3, 4, 5, 6, 7, 8;
    Eigen::MatrixXd y = Eigen::MatrixXd::Zero(2, 4);
    ann::mlp grad;
    const auto l = ann::loss_and_gradient(net, x, y, 0.1, grad);
    // Σ(ŷ−y)² = 4·(1 + 4) = 20; penalty Σ W² = 0.25
    EXPECT_DOUBLE_EQ(l.squared_error, 20.0);
    EXPECT_DOUBLE_EQ(l.objective, 0.5 * 20.0 / 4 + 0.5 * 0.1 * 0.25 / 4);
    EXPECT_DOUBLE_EQ(l.sklearn_loss, 0.5 * 20.0 / 8 + 0.5 * 0.1 * 0.25 / 4);
}

TEST(ann_activation, tanh_and_logistic_match_the_library_functions)
{
    Eigen::MatrixXd z(1, 9);
    z << -800, -20, -1, -1e-9, 0, 1e-9, 0.5, 20, 800;
    Eigen::MatrixXd t = z, s = z;
    ann::apply_activation(ann::activation::tanh, t);
    ann::apply_activation(ann::activation::logistic, s);
    for (Eigen::Index i = 0; i < z.size(); ++i) {
        EXPECT_NEAR(t(i), std::tanh(z(i)), 1e-15) << z(i);
        EXPECT_NEAR(s(i), 1.0 / (1.0 + std::exp(-z(i))), 1e-15) << z(i);
        EXPECT_TRUE(std::isfinite(t(i)) && std::isfinite(s(i)));
    }
}
