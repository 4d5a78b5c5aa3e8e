#include "harbour/ann/features.hpp"

#include "harbour/common/error.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace harbour::ann {

namespace {

double wrap(double a)
{
    // (−π, π]: remainder gives [−π, π]; −π maps to π.
    double w = std::remainder(a, 2.0 * std::numbers::pi);
    if (w <= -std::numbers::pi) {
        w += 2.0 * std::numbers::pi;
    }
    return w;
}

} // namespace

std::string_view to_string(feature_set f)
{
    switch (f) {
    case feature_set::paper:
        return "paper";
    case feature_set::kinematic:
        return "kinematic";
    case feature_set::berth:
        return "berth";
    }
    return "paper";
}

feature_set feature_set_from_string(std::string_view name)
{
    for (auto f : {feature_set::paper, feature_set::kinematic, feature_set::berth}) {
        if (name == to_string(f)) {
            return f;
        }
    }
    throw common::input_error(
        "unknown feature set '" + std::string(name) + "' (expected paper, kinematic or berth)");
}

std::vector<quantity> feature_quantities(feature_set f)
{
    const std::vector<quantity> velocities{{"u", "m/s"}, {"v", "m/s"}, {"r", "rad/s"}};
    std::vector<quantity> q;
    switch (f) {
    case feature_set::paper:
        q = {{"x", "m"}, {"y", "m"}, {"psi", "rad"}};
        break;
    case feature_set::kinematic:
        q = {{"x", "m"}, {"y", "m"}, {"psi", "rad"}};
        q.insert(q.end(), velocities.begin(), velocities.end());
        break;
    case feature_set::berth:
        q = {{"berth_along", "m"}, {"berth_cross", "m"}, {"berth_dpsi", "rad"}};
        q.insert(q.end(), velocities.begin(), velocities.end());
        break;
    }
    return q;
}

std::vector<quantity> target_quantities()
{
    return {{"rudder", "rad"}, {"rpm", "rpm"}};
}

Eigen::VectorXd compute_features(feature_set f, const motion_state& s, const berth_pose& b)
{
    switch (f) {
    case feature_set::paper:
        return Eigen::Vector3d(s.x_m, s.y_m, wrap(s.psi_rad));
    case feature_set::kinematic: {
        Eigen::VectorXd v(6);
        v << s.x_m, s.y_m, wrap(s.psi_rad), s.u_mps, s.v_mps, s.r_radps;
        return v;
    }
    case feature_set::berth: {
        const double dx = s.x_m - b.x_m;
        const double dy = s.y_m - b.y_m;
        const double c = std::cos(b.psi_rad);
        const double sn = std::sin(b.psi_rad);
        Eigen::VectorXd v(6);
        v << dx * c + dy * sn, -dx * sn + dy * c, wrap(s.psi_rad - b.psi_rad), s.u_mps, s.v_mps,
            s.r_radps;
        return v;
    }
    }
    return {};
}

} // namespace harbour::ann
