#pragma once
// The network's input recipes. The trainer computes them from logged states and a controller
// from live ones through these same functions, so a model's inputs mean the same in both; the
// model file records the recipe's name and the features' names and units.
//
// Frames (docs/model.md): earth x north, y east (m); heading ψ from north towards east (rad);
// body u surge forward, v sway to starboard (m/s); r yaw rate (rad/s).

#include "harbour/ann/model.hpp"

#include <Eigen/Core>

#include <string_view>
#include <vector>

namespace harbour::ann {

enum class feature_set {
    paper, // x, y, ψ: the paper's inputs
    kinematic, // x, y, ψ, u, v, r
    berth, // pose relative to the berth (along, cross, Δψ) and u, v, r
};

std::string_view to_string(feature_set f);
// "paper", "kinematic", "berth"; common::input_error naming them otherwise.
feature_set feature_set_from_string(std::string_view name);

struct motion_state {
    double x_m = 0, y_m = 0, psi_rad = 0;
    double u_mps = 0, v_mps = 0, r_radps = 0;
};

struct berth_pose {
    double x_m = 75.0, y_m = 35.0;
    double psi_rad = 0.2617993877991494; // 15°
};

// Names and units of the recipe's features, in order.
std::vector<quantity> feature_quantities(feature_set f);
// The targets every harbour model predicts: rudder (rad, positive turns the bow to port), rpm.
std::vector<quantity> target_quantities();

// The feature vector. Angles are wrapped to (−π, π]. For `berth`:
//   along = (x − x_T)·cos ψ_T + (y − y_T)·sin ψ_T   (m; negative while short of the berth)
//   cross = −(x − x_T)·sin ψ_T + (y − y_T)·cos ψ_T  (m; positive to starboard of the berth line)
//   dpsi  = wrap(ψ − ψ_T)                           (rad)
Eigen::VectorXd compute_features(feature_set f, const motion_state& s, const berth_pose& b);

} // namespace harbour::ann
