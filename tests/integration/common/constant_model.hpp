#pragma once
// A model that ignores its inputs (the paper's features, W = 0): it commands the output scaler's
// mean, so a test knows every answer of a controller that loads it. Its users link harbour::ann.

#include "harbour/ann/features.hpp"
#include "harbour/ann/model.hpp"

namespace harbour::test {

inline ann::model constant_model(double rudder_rad, double rpm)
{
    ann::model m;
    m.feature_set = "paper";
    m.features = ann::feature_quantities(ann::feature_set::paper);
    m.targets = ann::target_quantities();
    m.network = ann::mlp({3, 2}, ann::activation::identity);
    m.network.layers()[0].weights.setZero();
    m.network.layers()[0].bias.setZero();
    m.input_scaler.mean = Eigen::VectorXd::Zero(3);
    m.input_scaler.scale = Eigen::VectorXd::Ones(3);
    m.output_scaler.mean = Eigen::Vector2d(rudder_rad, rpm);
    m.output_scaler.scale = Eigen::Vector2d(1.0, 1.0);
    return m;
}

} // namespace harbour::test
