#include "harbour/nav/harbour_file.hpp"

#include "harbour/common/error.hpp"
#include "harbour/config/toml_reader.hpp"

#include <cmath>
#include <numbers>

namespace harbour::nav {

namespace {

constexpr double rad_per_deg = std::numbers::pi / 180.0;

// A latitude or longitude key, in range.
double read_angle(const config::table_view& t, std::string_view key, double limit)
{
    const double a = t.number(key);
    if (std::abs(a) > limit) {
        t.fail(key,
            "must be within [-" + std::to_string(static_cast<int>(limit)) + ", "
                + std::to_string(static_cast<int>(limit)) + "] degrees");
    }
    return a;
}

harbour_spec read_harbour(const config::toml_document& doc)
{
    harbour_spec h;
    const config::table_view root = doc.root();
    h.name = root.table("harbour").string("name");

    const config::table_view d = root.table("datum");
    h.origin.lat_deg = read_angle(d, "lat_deg", 90.0);
    if (std::abs(h.origin.lat_deg) == 90.0) {
        d.fail("lat_deg", "a datum cannot be at a pole (north is undefined there)");
    }
    h.origin.lon_deg = read_angle(d, "lon_deg", 180.0);
    h.origin.alt_m = d.optional_number("alt_m").value_or(0.0);
    const local_frame frame{h.origin};

    const config::table_view b = root.table("berth");
    const double heading_deg = b.number("heading_deg");
    if (heading_deg < -360.0 || heading_deg > 360.0) {
        b.fail("heading_deg", "must be within [-360, 360] degrees");
    }
    h.dock.psi_rad
        = std::fmod(heading_deg * rad_per_deg + 2.0 * std::numbers::pi, 2.0 * std::numbers::pi);

    const bool local = b.has("x_m") || b.has("y_m");
    const bool geo = b.has("lat_deg") || b.has("lon_deg");
    if (local && geo) {
        b.fail(b.has("lat_deg") ? "lat_deg" : "lon_deg",
            "give the berth either as x_m, y_m or as lat_deg, lon_deg, not both");
    }
    if (geo) {
        const geo_point p{read_angle(b, "lat_deg", 90.0), read_angle(b, "lon_deg", 180.0)};
        try {
            const local_point q = frame.forward(p);
            h.dock.x_m = q.x_m;
            h.dock.y_m = q.y_m;
        } catch (const common::domain_error& e) {
            b.fail("lat_deg", e.what());
        }
        h.dock.geo = p;
    } else {
        if (!local) {
            b.fail("x_m", "missing (give the berth as x_m, y_m or as lat_deg, lon_deg)");
        }
        h.dock.x_m = b.number("x_m");
        h.dock.y_m = b.number("y_m");
        if (std::abs(h.dock.x_m) > local_frame::max_range_m
            || std::abs(h.dock.y_m) > local_frame::max_range_m) {
            b.fail("x_m", "the berth is more than 1000 km from the datum");
        }
    }
    doc.finish();
    return h;
}

} // namespace

harbour_spec load_harbour_file(const std::string& path)
{
    return read_harbour(config::toml_document::from_file(path));
}

harbour_spec parse_harbour(std::string_view text, const std::string& name)
{
    return read_harbour(config::toml_document::from_string(text, name));
}

} // namespace harbour::nav
