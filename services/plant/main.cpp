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
            "START; lockstep or real time (docs/protocol.md).");
        harbour::node::add_common_flags(options);
        harbour::node::add_name_flag(options, "origin written into the plant's RunEvents", "plant");
        options.add_options()("min-state-readers",
            "lockstep: publish ShipState(0) only once this many ShipState readers are matched "
            "(2 when a logger must see step 0 too)",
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
        opt.vessel = flags.vessel;
        opt.ship = harbour::node::load_ship(flags.config);
        opt.name = harbour::node::read_name_flag(result);
        opt.min_state_readers = static_cast<std::uint32_t>(harbour::common::parse_integer(
            result["min-state-readers"].as<std::string>(), "--min-state-readers", 1, 1000));
        opt.dispatch = harbour::node::read_dispatch_listener(result)
            ? harbour::plant::dispatch::listener
            : harbour::plant::dispatch::waitset;
        harbour::node::setup_logging(opt.name, flags.log_level);

        return harbour::node::serve([&] { return harbour::plant::plant_node(opt); });
    });
}
