#include "harbour/nav/local_frame.hpp"

#include "harbour/common/error.hpp"

#include <cmath>
#include <sstream>
#include <string>

namespace harbour::nav {

namespace {

std::string show(double a)
{
    std::ostringstream out;
    out.precision(12);
    out << a;
    return out.str();
}

template <class Error>
void check_lat_lon(const char* what, double lat_deg, double lon_deg, bool pole_allowed)
{
    if (!std::isfinite(lat_deg)) {
        throw Error(
            std::string(what) + ": latitude is not a finite number (" + show(lat_deg) + ")");
    }
    if (!std::isfinite(lon_deg)) {
        throw Error(
            std::string(what) + ": longitude is not a finite number (" + show(lon_deg) + ")");
    }
    if (pole_allowed ? std::abs(lat_deg) > 90.0 : std::abs(lat_deg) >= 90.0) {
        throw Error(std::string(what) + ": latitude " + show(lat_deg) + " deg is outside "
            + (pole_allowed ? "[-90, 90]" : "(-90, 90) (north is undefined at a pole)"));
    }
    if (std::abs(lon_deg) > 180.0) {
        throw Error(
            std::string(what) + ": longitude " + show(lon_deg) + " deg is outside [-180, 180]");
    }
}

} // namespace

void check_datum(const datum& d)
{
    check_lat_lon<common::input_error>("datum", d.lat_deg, d.lon_deg, false);
    if (!std::isfinite(d.alt_m)) {
        throw common::input_error("datum: height is not a finite number (" + show(d.alt_m) + ")");
    }
}

local_frame::local_frame(const datum& d)
    : datum_(d)
{
    check_datum(d);
    frame_.Reset(d.lat_deg, d.lon_deg, d.alt_m);
}

local_point local_frame::forward(double lat_deg, double lon_deg) const
{
    check_lat_lon<common::domain_error>("local frame: point", lat_deg, lon_deg, true);
    double east = 0.0, north = 0.0, up = 0.0;
    frame_.Forward(lat_deg, lon_deg, datum_.alt_m, east, north, up);
    if (!(std::hypot(east, north, up) <= max_range_m)) {
        throw common::domain_error("local frame: point (" + show(lat_deg) + ", " + show(lon_deg)
            + ") is more than " + show(max_range_m / 1000.0) + " km from the datum");
    }
    return {north, east};
}

geo_point local_frame::reverse(double x_m, double y_m) const
{
    if (!std::isfinite(x_m) || !std::isfinite(y_m)) {
        throw common::domain_error(
            "local frame: x or y is not a finite number (" + show(x_m) + ", " + show(y_m) + ")");
    }
    if (std::abs(x_m) > max_range_m || std::abs(y_m) > max_range_m) {
        throw common::domain_error("local frame: (" + show(x_m) + ", " + show(y_m)
            + ") m is more than " + show(max_range_m / 1000.0) + " km from the datum");
    }
    // The point on the plane lies above the curved surface (by about d²/2R, 8 cm at 1 km): step
    // down along the datum's vertical until the point is at the datum's height, so that reverse
    // inverts forward. Each step shrinks the height error by about the factor (d/R)², so three
    // steps are exact to far below a millimetre out to max_range_m.
    double up = 0.0, lat = 0.0, lon = 0.0, h = 0.0;
    for (int i = 0; i < 4; ++i) {
        frame_.Reverse(y_m, x_m, up, lat, lon, h);
        up -= h - datum_.alt_m;
    }
    frame_.Reverse(y_m, x_m, up, lat, lon, h);
    return {lat, lon};
}

} // namespace harbour::nav
