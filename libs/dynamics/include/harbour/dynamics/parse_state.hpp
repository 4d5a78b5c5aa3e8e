#pragma once
// The human form of a state on a command line or in a scenario: "X,Y,PSI_DEG[,U,V,R_DEG_S]"
// (m, m, degrees; m/s, m/s, degrees per second), converted to the SI/radian dynamics::state.

#include "harbour/dynamics/ship.hpp"

#include <string_view>

namespace harbour::dynamics {

// Parses "X,Y,PSI_DEG" (at rest) or "X,Y,PSI_DEG,U,V,R_DEG_S". Throws common::input_error whose
// message starts with `what` (e.g. "--initial") on a wrong count or a non-finite field.
state parse_initial_state(std::string_view text, std::string_view what);

} // namespace harbour::dynamics
