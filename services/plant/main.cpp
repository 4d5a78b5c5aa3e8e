// harbour-plant: the simulated boat(s) behind the harbour topics (docs/protocol.md).

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/node/serve.hpp"
#include "harbour/node/service_main.hpp"
#include "harbour/plant/plant_node.hpp"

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
        harbour::node::add_dispatch_flag(options);
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& result = *parsed;
        const auto flags = harbour::node::read_common_flags(result);
        harbour::plant::plant_options opt;
        opt.domain = flags.domain;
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
        harbour::node::setup_logging(opt.name, flags.log_level);

        return harbour::node::serve([&] { return harbour::plant::plant_node(opt); });
    });
}
