#pragma once
// A model file made ready for the control loop: parsed and validated once, off the hot path, so
// that answering a ShipState is only "features → forward pass → unit conversion → clamp".
//
// Validation goes beyond ann::model_from_json (which checks shapes and numbers): the model's
// feature recipe must be one this controller can compute from a ShipState and a DockingGoal
// (ann::feature_quantities, names and units exactly), and its targets must be a rudder angle and
// a propeller revolution in units it can convert to the wire's (rad, rpm).

#include "harbour/ann/features.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/dynamics/ship.hpp"
#include "harbour/guidance/docking.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace harbour::controller {

struct controller_model {
    ann::model net;
    ann::feature_set features = ann::feature_set::paper;
    std::size_t rudder_index = 0; // which network output is the rudder angle
    std::size_t rpm_index = 1; // which is the propeller revolution
    double rudder_to_rad = 1.0; // multiply the rudder output by this to get rad
    double rpm_to_rpm = 1.0; // multiply the rpm output by this to get rev/min
    // Identification for logs and for "only newer" decisions: a file model is (file name, 0), a
    // ModelUpdate is (model_id, version).
    std::string id;
    std::uint32_t version = 0;
    std::string origin; // where it came from, for messages ("file m.json", "ModelUpdate …")

    std::string describe() const; // "'calm' v3 (paper features, relu 5×15, 2 outputs)"
};

// The network's command for a state, in wire units (rudder rad, rpm), before clamping. Throws
// common::domain_error when an input or output is not finite (ann::model::predict's checks).
dynamics::command predict_command(
    const controller_model& m, const dynamics::state& s, const guidance::docking_goal& goal);

// Validates `m` for the controller and wraps it. Throws common::input_error "<origin>: <what>"
// naming the unsupported feature set, feature, target or unit.
std::shared_ptr<const controller_model> prepare(
    ann::model m, std::string id, std::uint32_t version, std::string origin);

// Reads and prepares a model file (id = its file name, version 0). Throws common::input_error for a
// file that is missing, unreadable, corrupt or unsupported; the message names the file.
std::shared_ptr<const controller_model> load_file(const std::string& path);

// Parses and prepares the JSON text of a ModelUpdate. Throws common::input_error as above.
std::shared_ptr<const controller_model> parse_update(
    std::string_view json_text, const std::string& model_id, std::uint32_t version);

} // namespace harbour::controller
