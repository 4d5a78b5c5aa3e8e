#include "harbour/config/ship_file.hpp"

#include "harbour/common/error.hpp"
#include "harbour/config/toml_reader.hpp"
#include "harbour/dynamics/model.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <vector>

namespace harbour::config {

namespace {

constexpr double rad_per_deg = std::numbers::pi / 180.0;

dynamics::ship_params read_ship(const toml_document& doc)
{
    dynamics::ship_params p;
    const table_view root = doc.root();

    const table_view ship = root.table("ship");
    p.name = ship.string("name");
    p.length_m = ship.number("length_m", bound::positive);
    p.breadth_m = ship.number("breadth_m", bound::positive);
    p.draft_m = ship.number("draft_m", bound::positive);
    p.x_g_m = ship.number("x_g_m");

    const table_view water = root.table("water");
    p.rho = water.number("density_kg_m3", bound::positive);
    p.g = water.number("gravity_m_s2", bound::positive);

    // The mass is ρ∇, so a non-positive displacement is a non-positive mass: say so.
    const double displacement = ship.number("displacement_m3");
    if (!(displacement > 0.0)) {
        std::ostringstream why;
        why << "must be > 0, got " << displacement
            << " (it gives the mass m = rho * displacement = " << p.rho * displacement << " kg)";
        ship.fail("displacement_m3", why.str());
    }
    p.displacement_m3 = displacement;

    // The paper gives no yaw inertia: a file states either I_zz itself or the yaw radius of
    // gyration as a fraction of L (I_zz = m (k L)²), never both.
    const auto izz = ship.optional_number("izz_kgm2", bound::positive);
    const auto gyradius = ship.optional_number("yaw_gyradius_over_length", bound::positive);
    if (izz && gyradius) {
        ship.fail("izz_kgm2", "give either izz_kgm2 or yaw_gyradius_over_length, not both");
    }
    if (!izz && !gyradius) {
        ship.fail("yaw_gyradius_over_length",
            "missing (give yaw_gyradius_over_length, e.g. 0.25, or izz_kgm2)");
    }
    p.izz_kgm2 = izz ? *izz : p.mass_kg() * (*gyradius * p.length_m) * (*gyradius * p.length_m);

    const table_view hull = root.table("hull");
    auto& h = p.hull;
    h.x0 = hull.number("x0");
    h.xvv = hull.number("xvv");
    h.xrr = hull.number("xrr");
    h.xvr = hull.number("xvr");
    h.yv = hull.number("yv");
    h.yvv = hull.number("yvv");
    h.yr = hull.number("yr");
    h.yrr = hull.number("yrr");
    h.yabsvr = hull.number("yabsvr");
    h.yvabsr = hull.number("yvabsr");
    h.nv = hull.number("nv");
    h.nvv = hull.number("nvv");
    h.nr = hull.number("nr");
    h.nrr = hull.number("nrr");
    h.nabsvr = hull.number("nabsvr");
    h.nvabsr = hull.number("nvabsr");

    const table_view prop = root.table("propulsion");
    p.prop.motors = static_cast<int>(prop.integer("motors", 1, 16));
    p.prop.x_p_m = prop.number("x_p_m");
    p.prop.pitch_m = prop.number("pitch_m", bound::positive);
    p.prop.apparent_slip = prop.number("apparent_slip", bound::non_negative);
    if (!(p.prop.apparent_slip < 1.0)) {
        prop.fail("apparent_slip", "must be < 1 (the thrust is proportional to 1 - s_A)");
    }
    p.prop.ship_constant = prop.number("ship_constant", bound::positive);
    p.prop.wake_factor = prop.number("wake_factor", bound::positive);

    const table_view lim = root.table("limits");
    const double rudder_max_deg = lim.number("rudder_max_deg", bound::non_negative);
    if (rudder_max_deg > 90.0) {
        lim.fail("rudder_max_deg", "must be <= 90 degrees");
    }
    p.lim.rudder_max_rad = rudder_max_deg * rad_per_deg;
    p.lim.rpm_min = lim.number("rpm_min");
    p.lim.rpm_max = lim.number("rpm_max", bound::non_negative);
    if (p.lim.rpm_min > p.lim.rpm_max) {
        lim.fail("rpm_min", "must be <= rpm_max");
    }

    const table_view added = root.table("added_mass");
    p.added.x_udot = added.number("x_udot_kg", bound::non_negative);
    p.added.y_vdot = added.number("y_vdot_kg", bound::non_negative);
    p.added.n_rdot = added.number("n_rdot_kgm2", bound::non_negative);

    // Optional: where the GNSS antenna sits (the estimator's lever arm); absent means midship.
    // Bounded by the hull's length and breadth so that a value in centimetres, or with the
    // axes swapped on a long boat, is refused instead of shifting every fix.
    if (const auto antenna = root.optional_table("antenna")) {
        p.antenna.x_m = antenna->number("x_m");
        p.antenna.y_m = antenna->number("y_m");
        if (std::abs(p.antenna.x_m) > p.length_m) {
            std::ostringstream why;
            why << "must be within +-length_m (" << p.length_m << " m) of midship, got "
                << p.antenna.x_m;
            antenna->fail("x_m", why.str());
        }
        if (std::abs(p.antenna.y_m) > p.breadth_m) {
            std::ostringstream why;
            why << "must be within +-breadth_m (" << p.breadth_m << " m) of the centre line, got "
                << p.antenna.y_m;
            antenna->fail("y_m", why.str());
        }
    }

    doc.finish();

    // Whatever the per-key checks cannot see (e.g. a singular mass matrix) the model refuses.
    try {
        dynamics::plant_model check{p};
    } catch (const common::input_error& e) {
        throw common::config_error(doc.file(), 0, "", e.what());
    }
    return p;
}

} // namespace

dynamics::ship_params load_ship_file(const std::string& path)
{
    return read_ship(toml_document::from_file(path));
}

dynamics::ship_params parse_ship(std::string_view text, const std::string& name)
{
    return read_ship(toml_document::from_string(text, name));
}

std::string find_share_file(std::string_view relative, const std::string& exe_dir)
{
    namespace fs = std::filesystem;
    std::vector<fs::path> tried;
    if (const char* env = std::getenv("HARBOUR_SHARE_DIR"); env != nullptr && *env != '\0') {
        tried.push_back(fs::path(env) / relative);
    }
    // Installed, <prefix>/bin/../share/harbour; in a build tree, <build>/bin/../share/harbour,
    // which mirrors the installed layout with links into the source (cmake/HarbourShare.cmake).
    tried.push_back(fs::path(exe_dir) / ".." / "share" / "harbour" / relative);
    for (const auto& candidate : tried) {
        std::error_code ec;
        if (fs::is_regular_file(candidate, ec)) {
            return candidate.lexically_normal().string();
        }
    }
    // append() only: GCC 12 warns falsely (-Wrestrict) on "literal" + string&&.
    std::string msg = "cannot find ";
    msg.append(relative).append(" (set HARBOUR_SHARE_DIR; tried");
    for (const auto& candidate : tried) {
        msg.append(" ").append(candidate.lexically_normal().string());
    }
    msg.append(")");
    throw common::input_error(msg);
}

} // namespace harbour::config
