#pragma once
// The harbour's local frame: a tangent plane at a WGS-84 datum, x north and y east (m), the
// plant's earth frame (libs/dynamics/ship.hpp), so that a GNSS fix and the simulated boat speak
// of the same x and y. GeographicLib::LocalCartesian does the geodesy (docs/navigation.md,
// "The estimator").

#include "harbour/nav/measurement.hpp"

#include <GeographicLib/LocalCartesian.hpp>

namespace harbour::nav {

// A point of the local frame (m): x north, y east of the datum on its tangent plane.
struct local_point {
    double x_m = 0.0; // north (m)
    double y_m = 0.0; // east (m)
};

// A WGS-84 point (deg).
struct geo_point {
    double lat_deg = 0.0; // latitude (deg, north positive)
    double lon_deg = 0.0; // longitude (deg, east positive)
};

// Throws common::input_error naming what is wrong if `d` cannot be a harbour's origin: a
// non-finite number, |lat| ≥ 90° (north is undefined at a pole), |lon| > 180°.
void check_datum(const datum& d);

class local_frame {
public:
    // Farthest point (m) the frame accepts, in either direction: a harbour's tangent plane is
    // meant for a few kilometres; far beyond, x and y stop describing positions on the water.
    static constexpr double max_range_m = 1.0e6;

    // Throws common::input_error if the datum is not a valid origin (check_datum).
    explicit local_frame(const datum& d);

    const datum& origin() const { return datum_; }

    // WGS-84 (deg) → local (m). Points are taken at the datum's height, as the water surface of a
    // harbour is. Throws common::domain_error on a non-finite latitude or longitude,
    // |lat| > 90°, |lon| > 180°, or a point farther than max_range_m from the datum.
    local_point forward(double lat_deg, double lon_deg) const;
    local_point forward(const geo_point& p) const { return forward(p.lat_deg, p.lon_deg); }

    // Local (m) → WGS-84 (deg): the point at the datum's height whose tangent-plane position is
    // (x, y), so that reverse(forward(p)) = p to well below a millimetre. Throws
    // common::domain_error on non-finite x or y or |x|, |y| > max_range_m.
    geo_point reverse(double x_m, double y_m) const;
    geo_point reverse(const local_point& p) const { return reverse(p.x_m, p.y_m); }

private:
    datum datum_;
    GeographicLib::LocalCartesian frame_;
};

} // namespace harbour::nav
