// harbour-plant: the simulated boat(s) behind the harbour topics (docs/protocol.md).

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/nav/harbour_file.hpp"
#include "harbour/node/serve.hpp"
#include "harbour/node/service_main.hpp"
#include "harbour/plant/plant_node.hpp"

#include <limits>

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-plant", [&] {
        cxxopts::Options options("harbour-plant",
            "Simulates the 3-DOF boat of every vessel that gets a RunControl "
            "START, any number at once; lockstep or real time (docs/protocol.md).");
        harbour::node::add_common_flags(options);
        harbour::node::add_name_flag(options, "origin written into the plant's RunEvents", "plant");
        options.add_options()("min-state-readers",
            "lockstep: publish ShipState(0) only once this many announced ShipState readers are "
            "matched both ways (2 when a logger must see step 0 too)",
            cxxopts::value<std::string>()->default_value("1"))("wait-for",
            "lockstep: roles every run waits for besides its commander (and wave provider in "
            "waves), comma-separated, e.g. logger",
            cxxopts::value<std::string>()->default_value(""))("ship",
            "ID=FILE: vessel ID is simulated with ship file FILE (repeatable; the others use "
            "--config)",
            cxxopts::value<std::vector<std::string>>());
        options.add_options("simulated receiver")("nmea-out",
            "URL: instead of publishing ShipState, send what a GNSS receiver on the boat would "
            "(NMEA 0183: RMC, GGA, VTG, HDT, ROT) to tcp://[ADDR]:PORT (a server gpsd or "
            "harbour-nav connect to) or udp://HOST:PORT; the true state goes to the truth topic. "
            "Real-time runs only",
            cxxopts::value<std::string>())("origin",
            "LAT,LON (deg, WGS-84): the harbour's datum, where x = y = 0 (or --harbour)",
            cxxopts::value<std::string>())("harbour",
            "FILE: harbour file with the datum (deploy/harbours/)", cxxopts::value<std::string>())(
            "fix-rate", "position sentences (RMC, GGA, VTG) per second",
            cxxopts::value<std::string>()->default_value("10"))("heading-rate",
            "heading sentences (HDT, ROT) per second",
            cxxopts::value<std::string>()->default_value("10"))("heading-talker",
            "talker of HDT: HC (a compass; gpsd reads it) or GP (GNSS heading); HE is what "
            "gyrocompasses send but gpsd 3.22 drops it",
            cxxopts::value<std::string>()->default_value("HC"))("receiver-latency",
            "S: a sentence describing time t goes out at t + S (s)",
            cxxopts::value<std::string>()->default_value("0"))("receiver-noise",
            "POS_M,HEADING_DEG,SOG_MPS,ROT_DEG_MIN: 1-sigma Gaussian noise of position (north "
            "and east each), heading, velocity over ground (each component) and rate of turn",
            cxxopts::value<std::string>()->default_value("0,0,0,0"))("receiver-seed",
            "seed of the receiver's noise (the same seed gives the same sentences)",
            cxxopts::value<std::string>()->default_value("1"));
        harbour::node::add_dispatch_flag(options);
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& result = *parsed;
        const auto flags = harbour::node::read_common_flags(result);
        harbour::plant::plant_options opt;
        opt.domain = flags.domain;
        opt.dds_config = harbour::node::dds_config(flags, "plant");
        opt.vessel = flags.vessel;
        opt.ship = harbour::node::load_ship(flags.config);
        opt.name = harbour::node::read_name_flag(result);
        opt.min_state_readers = static_cast<std::uint32_t>(harbour::common::parse_integer(
            result["min-state-readers"].as<std::string>(), "--min-state-readers", 1, 1000));
        for (const auto part : harbour::common::split(result["wait-for"].as<std::string>(), ',')) {
            const auto name = harbour::common::trim(part);
            if (name.empty()) {
                continue;
            }
            harbour::protocol::role r{};
            if (!harbour::protocol::role_from_name(name, r)) {
                throw harbour::common::input_error("--wait-for: '" + std::string(name)
                    + "' is not a role (plant, commander, wave, logger, client, monitor, nav, "
                      "trainer)");
            }
            opt.wait_for.push_back(r);
        }
        if (result.count("ship")) {
            for (const auto& spec : result["ship"].as<std::vector<std::string>>()) {
                const auto eq = spec.find('=');
                if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
                    throw harbour::common::input_error(
                        "--ship: expected ID=FILE, got '" + spec + "'");
                }
                const std::string id = spec.substr(0, eq);
                if (id.size() > 31) {
                    throw harbour::common::input_error(
                        "--ship: vessel id '" + id + "' is longer than 31 characters");
                }
                opt.ships[id] = harbour::node::load_ship(spec.substr(eq + 1));
            }
        }
        opt.dispatch = harbour::node::read_dispatch_listener(result)
            ? harbour::plant::dispatch::listener
            : harbour::plant::dispatch::waitset;
        if (result.count("nmea-out")) {
            harbour::plant::receiver_options rx;
            rx.url = result["nmea-out"].as<std::string>();
            auto& c = rx.config;
            if (result.count("origin") == result.count("harbour")) {
                throw harbour::common::input_error("--nmea-out: give exactly one of --origin "
                                                   "LAT,LON and --harbour FILE (the datum)");
            }
            if (result.count("origin")) {
                const auto v = harbour::common::parse_number_list(
                    result["origin"].as<std::string>(), "--origin", {2}, "LAT_DEG,LON_DEG");
                c.origin.lat_deg = v[0];
                c.origin.lon_deg = v[1];
            } else {
                c.origin
                    = harbour::nav::load_harbour_file(result["harbour"].as<std::string>()).origin;
            }
            c.position_rate_hz
                = harbour::common::parse_number(result["fix-rate"].as<std::string>(), "--fix-rate");
            c.heading_rate_hz = harbour::common::parse_number(
                result["heading-rate"].as<std::string>(), "--heading-rate");
            c.heading_talker = result["heading-talker"].as<std::string>();
            c.latency_s = harbour::common::parse_number(
                result["receiver-latency"].as<std::string>(), "--receiver-latency");
            const auto noise
                = harbour::common::parse_number_list(result["receiver-noise"].as<std::string>(),
                    "--receiver-noise", {4}, "POS_M,HEADING_DEG,SOG_MPS,ROT_DEG_MIN");
            c.noise = harbour::nav::receiver_noise{noise[0], noise[1], noise[2], noise[3]};
            c.seed = static_cast<std::uint64_t>(
                harbour::common::parse_integer(result["receiver-seed"].as<std::string>(),
                    "--receiver-seed", 0, std::numeric_limits<std::int64_t>::max()));
            harbour::nav::check(c); // names the bad field
            opt.receiver = std::move(rx);
        }
        harbour::node::setup_logging(opt.name, flags.log_level);

        return harbour::node::serve([&] { return harbour::plant::plant_node(opt); });
    });
}
