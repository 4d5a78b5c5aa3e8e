#pragma once
// Harbour files (deploy/harbours/*.toml): the datum of a harbour's local frame and the berth a
// boat docks at, in that frame. The schema is documented in deploy/harbours/example.toml and
// docs/navigation.md ("The harbour file").

#include "harbour/nav/local_frame.hpp"
#include "harbour/nav/measurement.hpp"

#include <optional>
#include <string>
#include <string_view>

namespace harbour::nav {

// The berth pose in the harbour's local frame.
struct berth {
    double x_m = 0.0; // north of the datum (m)
    double y_m = 0.0; // east of the datum (m)
    double psi_rad = 0.0; // heading the boat lies at, true, from north towards east (rad, [0, 2π))
    // The berth's WGS-84 position when the file gave it that way (x_m, y_m are then computed
    // from it through the local frame).
    std::optional<geo_point> geo;
};

struct harbour_spec {
    std::string name; // for logs and reports only
    datum origin{}; // the local frame's origin
    berth dock{}; // where the boat docks
};

// Loads and checks a harbour file: [harbour] name; [datum] lat_deg, lon_deg, optional alt_m;
// [berth] heading_deg and either x_m, y_m or lat_deg, lon_deg (not both). Unknown keys are
// refused. Throws common::config_error "FILE:LINE: KEY: PROBLEM" on the first problem (a datum at
// a pole, a berth more than local_frame::max_range_m from the datum, ...).
harbour_spec load_harbour_file(const std::string& path);

// The same from text in memory; `name` stands for the file in messages.
harbour_spec parse_harbour(std::string_view text, const std::string& name);

} // namespace harbour::nav
