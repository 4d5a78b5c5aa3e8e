// harbour-nav: a real boat's GNSS and heading feed published as its ShipState
// (docs/navigation.md, "harbour-nav").

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/nav/harbour_file.hpp"
#include "harbour/nav_io/source_url.hpp"
#include "harbour/nav_node/nav_node.hpp"
#include "harbour/node/serve.hpp"
#include "harbour/node/service_main.hpp"

#include <string>
#include <vector>

namespace {

namespace nav_node = harbour::nav_node;

// --origin LAT,LON (deg).
harbour::nav::datum parse_origin(const std::string& text)
{
    const auto v = harbour::common::parse_number_list(text, "--origin", {2}, "LAT_DEG,LON_DEG");
    harbour::nav::datum d;
    d.lat_deg = v[0];
    d.lon_deg = v[1];
    harbour::nav::check_datum(d);
    return d;
}

double positive(const cxxopts::ParseResult& r, const char* flag)
{
    return harbour::common::parse_number(r[flag].as<std::string>(), std::string("--") + flag);
}

} // namespace

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-nav", [&] {
        cxxopts::Options options("harbour-nav",
            "Publishes a real boat's GNSS fixes, heading and rate of turn (NMEA 0183 and/or gpsd) "
            "as its ShipState in the harbour's local frame, tagged with the run RunControl "
            "starts for the vessel.");
        harbour::node::add_common_flags(options);
        harbour::node::add_name_flag(options, "Presence name", "nav");
        // cxxopts would split a vector value at commas; a URL is taken whole and the flag
        // repeated instead.
        options.add_options()("nmea",
            "NMEA source, repeatable: tcp://HOST:PORT, udp://:PORT, "
            "serial:/dev/ttyUSB0[?baud=4800], file:PATH[?rate=R]",
            cxxopts::value<std::vector<std::string>>())("gpsd",
            "gpsd at HOST:PORT: positions and velocities from its TPV, headings and rate of turn "
            "from the NMEA it passes through (and --nmea), its ATT heading when no other",
            cxxopts::value<std::string>())("origin",
            "LAT,LON (deg, WGS-84): the local frame's datum (or --harbour)",
            cxxopts::value<std::string>())("harbour",
            "harbour file (deploy/harbours/*.toml): its datum (or --origin)",
            cxxopts::value<std::string>())("rate", "ShipState publications per second (Hz)",
            cxxopts::value<std::string>()->default_value("10"))("stale-after",
            "an input older than this (s) no longer makes its part of the state valid",
            cxxopts::value<std::string>()->default_value("1.0"));
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& result = *parsed;
        const auto flags = harbour::node::read_common_flags(result);
        nav_node::nav_options opt;
        opt.domain = flags.domain;
        opt.dds_config = harbour::node::dds_config(flags, "nav");
        if (!flags.vessel.empty()) {
            opt.vessel = flags.vessel;
        }
        opt.name = harbour::node::read_name_flag(result);
        if (result.count("nmea") != 0) {
            for (const auto& u : result["nmea"].as<std::vector<std::string>>()) {
                opt.nmea.push_back(harbour::nav_io::parse_source_url(u, "--nmea"));
            }
        }
        if (result.count("gpsd") != 0) {
            opt.gpsd = harbour::nav_io::parse_host_port(result["gpsd"].as<std::string>());
        }
        const bool origin = result.count("origin") != 0;
        const bool harbour_file = result.count("harbour") != 0;
        if (origin == harbour_file) {
            throw harbour::common::input_error("give exactly one of --origin LAT,LON and --harbour "
                                               "FILE (the local frame's datum)");
        }
        if (origin) {
            opt.origin = parse_origin(result["origin"].as<std::string>());
        } else {
            opt.origin
                = harbour::nav::load_harbour_file(result["harbour"].as<std::string>()).origin;
        }
        opt.antenna = harbour::node::load_ship(flags.config).antenna;
        opt.rate_hz = positive(result, "rate");
        opt.stale_after_s = positive(result, "stale-after");
        nav_node::check(opt);
        harbour::node::setup_logging(opt.name, flags.log_level);
        return harbour::node::serve([&] { return nav_node::nav_node(opt); });
    });
}
