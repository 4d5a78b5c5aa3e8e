#pragma once
// Ship files (deploy/ships/*.toml): every parameter of the plant model (docs/model.md) for one
// boat, with units in the key names. The schema is documented in deploy/ships/planing-9m45.toml
// and docs/model.md.

#include "harbour/dynamics/ship.hpp"

#include <string>
#include <string_view>

namespace harbour::config {

// Loads and checks a ship file. Every key is required (except where the file documents an
// alternative), none may be unknown, every number must be finite and physical (no negative
// mass, length, inertia, added mass; rpm_min ≤ rpm_max). The [antenna] table (x_m, y_m: the GNSS
// antenna from midship, body frame) is optional and gives ship_params::antenna, else (0, 0).
// Throws common::config_error "FILE:LINE: KEY: PROBLEM" on the first problem. The result is
// accepted by dynamics::plant_model's constructor.
dynamics::ship_params load_ship_file(const std::string& path);

// The same from text in memory; `name` stands for the file in messages.
dynamics::ship_params parse_ship(std::string_view text, const std::string& name);

// Finds a file of the share directory (e.g. "ships/planing-9m45.toml", "www/index.html") for a
// program whose executable lives in `exe_dir`: $HARBOUR_SHARE_DIR/<relative>, then
// <exe_dir>/../share/harbour/<relative> — the installed layout, which a build tree mirrors with
// links into the source (cmake/HarbourShare.cmake), so no source path is compiled in. Returns
// the first that exists; throws common::input_error listing the places tried.
std::string find_share_file(std::string_view relative, const std::string& exe_dir);

// The default ship file name under the share directory.
inline constexpr std::string_view default_ship_relative = "ships/planing-9m45.toml";

} // namespace harbour::config
