// The shipped ship file loads to exactly the paper's boat (docs/model.md), and every bad input
// (a missing key, a wrong type, a negative mass, an unknown key) is refused with one line that
// names the file, the line and the key.

#include "harbour/common/error.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dynamics/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

namespace {

using harbour::common::config_error;
using harbour::config::load_ship_file;
using harbour::config::parse_ship;

std::string shipped_text()
{
    std::ifstream in(HARBOUR_TEST_SHIP_FILE);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// 1-based line number of the first line of `text` that starts with `prefix`.
int line_starting_with(const std::string& text, const std::string& prefix)
{
    std::istringstream in(text);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        if (line.rfind(prefix, 0) == 0) {
            return n;
        }
    }
    ADD_FAILURE() << "no line starts with " << prefix;
    return -1;
}

// Replaces the first line starting with `prefix` by `replacement` ("" deletes its content).
std::string edit_line(
    const std::string& text, const std::string& prefix, const std::string& replacement)
{
    std::istringstream in(text);
    std::ostringstream out;
    std::string line;
    bool done = false;
    while (std::getline(in, line)) {
        if (!done && line.rfind(prefix, 0) == 0) {
            out << replacement << '\n';
            done = true;
        } else {
            out << line << '\n';
        }
    }
    EXPECT_TRUE(done) << "no line starts with " << prefix;
    return out.str();
}

config_error refused(const std::string& text)
{
    try {
        parse_ship(text, "boat.toml");
    } catch (const config_error& e) {
        return e;
    }
    ADD_FAILURE() << "accepted a bad ship file";
    return config_error("", 0, "", "");
}

TEST(ShipFile, ShippedFileIsDesignSection5)
{
    const auto p = load_ship_file(HARBOUR_TEST_SHIP_FILE);
    const harbour::dynamics::ship_params design{};
    EXPECT_EQ(p.name, "planing-9m45");
    EXPECT_DOUBLE_EQ(p.length_m, 9.45);
    EXPECT_DOUBLE_EQ(p.breadth_m, 3.05);
    EXPECT_DOUBLE_EQ(p.draft_m, 0.939);
    EXPECT_NEAR(p.mass_kg(), 5301.3, 0.05);
    EXPECT_DOUBLE_EQ(p.x_g_m, -1.77);
    EXPECT_NEAR(p.izz(), p.mass_kg() * std::pow(0.25 * 9.45, 2), 1e-9);
    EXPECT_NEAR(p.k_t(), 0.2763, 5e-5);
    EXPECT_EQ(p.prop.motors, 2);
    EXPECT_DOUBLE_EQ(p.prop.x_p_m, -9.45 / 2);
    EXPECT_NEAR(p.lim.rudder_max_rad, 35.0 * std::numbers::pi / 180.0, 1e-15);
    EXPECT_EQ(p.lim.rpm_min, 0.0);
    EXPECT_EQ(p.lim.rpm_max, 1200.0);
    EXPECT_EQ(p.added.x_udot, 0.0);
    EXPECT_EQ(p.added.y_vdot, 0.0);
    EXPECT_EQ(p.added.n_rdot, 0.0);
    // Table 2, value by value, against the header's defaults (docs/model.md's table).
    const double got[] = {p.hull.x0, p.hull.xvv, p.hull.xrr, p.hull.xvr, p.hull.yv, p.hull.yvv,
        p.hull.yr, p.hull.yrr, p.hull.yabsvr, p.hull.yvabsr, p.hull.nv, p.hull.nvv, p.hull.nr,
        p.hull.nrr, p.hull.nabsvr, p.hull.nvabsr};
    const auto& d = design.hull;
    const double want[] = {d.x0, d.xvv, d.xrr, d.xvr, d.yv, d.yvv, d.yr, d.yrr, d.yabsvr, d.yvabsr,
        d.nv, d.nvv, d.nr, d.nrr, d.nabsvr, d.nvabsr};
    for (int i = 0; i < 16; ++i) {
        EXPECT_EQ(got[i], want[i]) << "coefficient " << i;
    }
    // And it drives the model to the same place as the built-in defaults.
    harbour::dynamics::plant_model a{p};
    harbour::dynamics::plant_model b{design};
    harbour::dynamics::state sa{}, sb{};
    for (int k = 0; k < 100; ++k) {
        sa = a.step(sa, {0.2, 700}, {}, 0.1, 10);
        sb = b.step(sb, {0.2, 700}, {}, 0.1, 10);
    }
    EXPECT_NEAR(sa.x, sb.x, 1e-9);
    EXPECT_NEAR(sa.psi, sb.psi, 1e-12);
}

TEST(ShipFile, MissingKeyNamesFileLineAndKey)
{
    const std::string text = shipped_text();
    const std::string bad = edit_line(text, "xvr =", "");
    const auto e = refused(bad);
    EXPECT_EQ(e.file(), "boat.toml");
    EXPECT_EQ(e.key(), "hull.xvr");
    EXPECT_EQ(e.line(), line_starting_with(bad, "[hull]")); // where the key should have been
    EXPECT_NE(
        std::string(e.what()).find("boat.toml:" + std::to_string(e.line()) + ": hull.xvr: missing"),
        std::string::npos)
        << e.what();
}

TEST(ShipFile, MissingTableNamesIt)
{
    std::string text = shipped_text();
    // Turn [added_mass] into an unknown table name: the real one is then missing.
    const auto e = refused(edit_line(text, "[added_mass]", "[added_masses]"));
    EXPECT_EQ(e.key(), "added_mass");
    EXPECT_NE(std::string(e.what()).find("missing table [added_mass]"), std::string::npos)
        << e.what();
}

TEST(ShipFile, WrongTypeNamesFileLineAndKey)
{
    const std::string bad = edit_line(shipped_text(), "length_m =", "length_m = \"9.45 m\"");
    const auto e = refused(bad);
    EXPECT_EQ(e.key(), "ship.length_m");
    EXPECT_EQ(e.line(), line_starting_with(bad, "length_m ="));
    EXPECT_NE(std::string(e.what()).find("expected a number, got a string"), std::string::npos)
        << e.what();

    const std::string bad_int = edit_line(shipped_text(), "motors =", "motors = 2.5");
    const auto e2 = refused(bad_int);
    EXPECT_EQ(e2.key(), "propulsion.motors");
    EXPECT_EQ(e2.line(), line_starting_with(bad_int, "motors ="));
    EXPECT_NE(std::string(e2.what()).find("expected an integer"), std::string::npos) << e2.what();

    // A table given as a number.
    const auto e3 = refused("hull = 3\n" + edit_line(shipped_text(), "[hull]", "[hull_old]"));
    EXPECT_EQ(e3.key(), "hull");
    EXPECT_EQ(e3.line(), 1);
    EXPECT_NE(std::string(e3.what()).find("expected a table, got an integer"), std::string::npos)
        << e3.what();
}

TEST(ShipFile, NegativeMassIsRefused)
{
    const std::string bad
        = edit_line(shipped_text(), "displacement_m3 =", "displacement_m3 = -5.172");
    const auto e = refused(bad);
    EXPECT_EQ(e.key(), "ship.displacement_m3");
    EXPECT_EQ(e.line(), line_starting_with(bad, "displacement_m3 ="));
    const std::string msg = e.what();
    EXPECT_NE(msg.find("must be > 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("mass"), std::string::npos) << msg;

    // A negative density is a negative mass too, and so is negative added mass.
    const auto e2 = refused(edit_line(shipped_text(), "density_kg_m3 =", "density_kg_m3 = -1025"));
    EXPECT_EQ(e2.key(), "water.density_kg_m3");
    const auto e3 = refused(edit_line(shipped_text(), "y_vdot_kg =", "y_vdot_kg = -100.0"));
    EXPECT_EQ(e3.key(), "added_mass.y_vdot_kg");
    const auto e4
        = refused(edit_line(shipped_text(), "yaw_gyradius_over_length =", "izz_kgm2 = -29593.0"));
    EXPECT_EQ(e4.key(), "ship.izz_kgm2");
}

TEST(ShipFile, UnknownKeyNamesFileLineAndKey)
{
    const std::string bad
        = edit_line(shipped_text(), "rpm_max =", "rpm_max = 1200.0\nrpm_maximum = 9000");
    const auto e = refused(bad);
    EXPECT_EQ(e.key(), "limits.rpm_maximum");
    EXPECT_EQ(e.line(), line_starting_with(bad, "rpm_maximum ="));
    EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();

    // A whole unknown table, and an unknown top-level key.
    const auto e2 = refused(shipped_text() + "\n[rudder]\narea_m2 = 0.3\n");
    EXPECT_EQ(e2.key(), "rudder");
    const auto e3 = refused("colour = \"white\"\n" + shipped_text());
    EXPECT_EQ(e3.key(), "colour");
    EXPECT_EQ(e3.line(), 1);
}

TEST(ShipFile, NonFiniteAndOutOfRangeValuesAreRefused)
{
    EXPECT_EQ(refused(edit_line(shipped_text(), "x0 =", "x0 = nan")).key(), "hull.x0");
    EXPECT_EQ(refused(edit_line(shipped_text(), "x_g_m =", "x_g_m = inf")).key(), "ship.x_g_m");
    EXPECT_EQ(
        refused(edit_line(shipped_text(), "rpm_min =", "rpm_min = 2000")).key(), "limits.rpm_min");
    EXPECT_EQ(refused(edit_line(shipped_text(), "apparent_slip =", "apparent_slip = 1.0")).key(),
        "propulsion.apparent_slip");
    EXPECT_EQ(
        refused(edit_line(shipped_text(), "motors =", "motors = 0")).key(), "propulsion.motors");
    const auto both = refused(edit_line(shipped_text(),
        "yaw_gyradius_over_length =", "yaw_gyradius_over_length = 0.25\nizz_kgm2 = 30000.0"));
    EXPECT_EQ(both.key(), "ship.izz_kgm2");
}

TEST(ShipFile, AsternAndExplicitInertiaAreAccepted)
{
    std::string text = edit_line(shipped_text(), "rpm_min =", "rpm_min = -600.0");
    text = edit_line(text, "yaw_gyradius_over_length =", "izz_kgm2 = 30000.0");
    const auto p = parse_ship(text, "astern.toml");
    EXPECT_EQ(p.lim.rpm_min, -600.0);
    EXPECT_EQ(p.izz(), 30000.0);
    // Astern thrust really pushes the boat backwards.
    harbour::dynamics::plant_model m{p};
    harbour::dynamics::state s{};
    for (int k = 0; k < 100; ++k) {
        s = m.step(s, {0.0, -600.0}, {}, 0.1, 10);
    }
    EXPECT_LT(s.u, -0.1);
    EXPECT_EQ(m.counters().rpm, 0u);
}

TEST(ShipFile, SyntaxErrorAndMissingFileAreConfigErrors)
{
    const auto e = refused(edit_line(shipped_text(), "xrr =", "xrr = = 3"));
    EXPECT_GT(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("boat.toml:"), std::string::npos) << e.what();
    EXPECT_THROW(load_ship_file("/nonexistent/boat.toml"), config_error);
    // A truncated file is refused, never half-read.
    const std::string text = shipped_text();
    const auto t = refused(text.substr(0, text.find("[propulsion]") + 5));
    EXPECT_GT(t.line(), 0);
}

TEST(ShipFile, MessagesAreOneLine)
{
    const std::string bad = edit_line(shipped_text(), "length_m =", "length_m = -1");
    const std::string msg = refused(bad).what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(FindShareFile, EnvironmentOverridesThenTheLayoutBesideTheExecutable)
{
    namespace fs = std::filesystem;
    const fs::path tmp = fs::temp_directory_path() / "harbour_config_test_share";
    fs::remove_all(tmp);
    fs::create_directories(tmp / "ships");
    std::ofstream(tmp / "ships" / "x.toml") << "# test\n";
    ::setenv("HARBOUR_SHARE_DIR", tmp.c_str(), 1);
    EXPECT_EQ(harbour::config::find_share_file("ships/x.toml", "/nowhere"),
        (tmp / "ships" / "x.toml").string());
    ::unsetenv("HARBOUR_SHARE_DIR");
    // An installed tree anywhere: <prefix>/bin finds <prefix>/share/harbour, wherever it moved.
    const fs::path prefix = tmp / "moved" / "prefix";
    fs::create_directories(prefix / "bin");
    fs::create_directories(prefix / "share" / "harbour" / "ships");
    std::ofstream(prefix / "share" / "harbour" / "ships" / "y.toml") << "# test\n";
    EXPECT_TRUE(
        fs::equivalent(harbour::config::find_share_file("ships/y.toml", (prefix / "bin").string()),
            prefix / "share" / "harbour" / "ships" / "y.toml"));
    // This build tree mirrors that layout with links into the source: the shipped ship file.
    const std::string found = harbour::config::find_share_file(
        harbour::config::default_ship_relative, HARBOUR_TEST_BIN_DIR);
    EXPECT_TRUE(fs::equivalent(found, HARBOUR_TEST_SHIP_FILE)) << found;
    // Nothing else is searched: no source tree, no parents.
    EXPECT_THROW(harbour::config::find_share_file("ships/x.toml", (prefix / "bin").string()),
        harbour::common::input_error);
    EXPECT_THROW(harbour::config::find_share_file("ships/none-such.toml", "/nowhere"),
        harbour::common::input_error);
    fs::remove_all(tmp);
}

} // namespace
