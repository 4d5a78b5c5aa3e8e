#include "harbour/controller/controller_model.hpp"

#include "harbour/ann/fit.hpp"
#include "harbour/common/error.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <numbers>
#include <optional>

namespace harbour::controller {

namespace {

// Factor from a rudder-angle unit to rad; nullopt for a unit we do not know.
std::optional<double> rudder_factor(std::string_view unit)
{
    if (unit == "rad") {
        return 1.0;
    }
    if (unit == "deg" || unit == "°") {
        return std::numbers::pi / 180.0;
    }
    return std::nullopt;
}

// Factor from a propeller-revolution unit to rev/min.
std::optional<double> rpm_factor(std::string_view unit)
{
    if (unit == "rpm" || unit == "rev/min" || unit == "1/min") {
        return 1.0;
    }
    if (unit == "rev/s" || unit == "Hz" || unit == "1/s") {
        return 60.0;
    }
    return std::nullopt;
}

[[noreturn]] void refuse(const std::string& origin, const std::string& what)
{
    throw common::input_error(origin + ": " + what);
}

std::string list(const std::vector<ann::quantity>& q)
{
    std::string s;
    for (const auto& e : q) {
        s += (s.empty() ? "" : ", ") + e.name + " [" + e.unit + "]";
    }
    return s;
}

} // namespace

std::string controller_model::describe() const
{
    const auto& sizes = net.network.layer_sizes();
    const int hidden = static_cast<int>(sizes.size()) - 2;
    const std::string arch = hidden > 0
        ? ann::describe(ann::architecture{net.network.hidden_activation(), hidden, sizes[1]})
        : std::string("linear");
    return fmt::format("'{}' v{} ({} features, {})", id, version, ann::to_string(features), arch);
}

dynamics::command predict_command(
    const controller_model& m, const dynamics::state& s, const guidance::docking_goal& goal)
{
    const ann::motion_state ms{s.x, s.y, s.psi, s.u, s.v, s.r};
    const ann::berth_pose berth{goal.x_m, goal.y_m, goal.psi_rad};
    const Eigen::VectorXd y = m.net.predict(ann::compute_features(m.features, ms, berth));
    return dynamics::command{y(static_cast<Eigen::Index>(m.rudder_index)) * m.rudder_to_rad,
        y(static_cast<Eigen::Index>(m.rpm_index)) * m.rpm_to_rpm};
}

std::shared_ptr<const controller_model> prepare(
    ann::model m, std::string id, std::uint32_t version, std::string origin)
{
    auto c = std::make_shared<controller_model>();
    try {
        c->features = ann::feature_set_from_string(m.feature_set);
    } catch (const common::input_error& e) {
        refuse(origin, std::string("the state cannot supply this model's inputs: ") + e.what());
    }
    // The recipe is only trusted if the file says the same thing about its inputs: a model
    // trained on other quantities (or units) under a known recipe name would be fed nonsense.
    const auto expected = ann::feature_quantities(c->features);
    bool same = expected.size() == m.features.size();
    for (std::size_t i = 0; same && i < expected.size(); ++i) {
        same = expected[i].name == m.features[i].name && expected[i].unit == m.features[i].unit;
    }
    if (!same) {
        refuse(origin,
            "the state cannot supply this model's inputs: features (" + list(m.features)
                + ") are not feature set '" + m.feature_set + "' (" + list(expected) + ")");
    }
    std::optional<std::size_t> rudder, rpm;
    for (std::size_t i = 0; i < m.targets.size(); ++i) {
        const auto& t = m.targets[i];
        if (t.name == "rudder" && !rudder) {
            const auto f = rudder_factor(t.unit);
            if (!f) {
                refuse(origin, "target 'rudder' has unit '" + t.unit + "' (expected rad or deg)");
            }
            rudder = i;
            c->rudder_to_rad = *f;
        } else if (t.name == "rpm" && !rpm) {
            const auto f = rpm_factor(t.unit);
            if (!f) {
                refuse(origin,
                    "target 'rpm' has unit '" + t.unit + "' (expected rpm, rev/min or rev/s)");
            }
            rpm = i;
            c->rpm_to_rpm = *f;
        } else {
            refuse(origin,
                "unknown or repeated target '" + t.name + "' (a controller model predicts "
                    + list(ann::target_quantities()) + ")");
        }
    }
    if (!rudder || !rpm) {
        refuse(origin, "targets (" + list(m.targets) + ") must be rudder and rpm");
    }
    c->rudder_index = *rudder;
    c->rpm_index = *rpm;
    c->net = std::move(m);
    c->id = std::move(id);
    c->version = version;
    c->origin = std::move(origin);
    return c;
}

std::shared_ptr<const controller_model> load_file(const std::string& path)
{
    // load_model's messages already start with the path; logs name the model by its file name.
    return prepare(ann::load_model(path), std::filesystem::path(path).filename().string(), 0, path);
}

std::shared_ptr<const controller_model> parse_update(
    std::string_view json_text, const std::string& model_id, std::uint32_t version)
{
    const std::string origin = fmt::format("ModelUpdate '{}' v{}", model_id, version);
    return prepare(ann::parse_model(json_text, origin), model_id, version, origin);
}

} // namespace harbour::controller
