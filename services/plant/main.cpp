// harbour-plant: the simulated boat(s) behind the harbour topics (docs/protocol.md).

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/dds/signals.hpp"
#include "harbour/node/service_main.hpp"
#include "harbour/plant/plant_node.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-plant", [&] {
        cxxopts::Options options("harbour-plant",
            "Simulates the 3-DOF boat of every vessel that gets a RunControl "
            "START; lockstep or real time (docs/protocol.md).");
        harbour::node::add_common_flags(options);
        options.add_options()("name", "origin written into the plant's RunEvents",
            cxxopts::value<std::string>()->default_value("plant"))("min-state-readers",
            "lockstep: publish ShipState(0) only once this many ShipState readers are matched "
            "(2 when a logger must see step 0 too)",
            cxxopts::value<std::string>()->default_value("1"));
        harbour::node::add_dispatch_flag(options);
        const auto result = options.parse(argc, argv);
        if (result.count("help") != 0) {
            std::printf("%s\n", options.help().c_str());
            return 0;
        }
        if (!result.unmatched().empty()) {
            throw harbour::common::input_error(
                "unexpected argument '" + result.unmatched().front() + "'");
        }
        const auto flags = harbour::node::read_common_flags(result);
        harbour::plant::plant_options opt;
        opt.domain = flags.domain;
        opt.vessel = flags.vessel;
        opt.ship = harbour::node::load_ship(flags.config);
        opt.name = result["name"].as<std::string>();
        if (opt.name.empty() || opt.name.size() > 31) {
            throw harbour::common::input_error("--name: must be 1..31 characters");
        }
        opt.min_state_readers = static_cast<std::uint32_t>(harbour::common::parse_integer(
            result["min-state-readers"].as<std::string>(), "--min-state-readers", 1, 1000));
        opt.dispatch = harbour::node::read_dispatch_listener(result)
            ? harbour::plant::dispatch::listener
            : harbour::plant::dispatch::waitset;
        harbour::node::setup_logging(opt.name, flags.log_level);

        harbour::dds::shutdown_signals signals;
        harbour::plant::plant_node node(opt);
        signals.notify(node.wake_guard());
        node.run();
        signals.forget(node.wake_guard());
        if (harbour::dds::shutdown_signals::requested()) {
            spdlog::info(
                "signal {}: clean shutdown", harbour::dds::shutdown_signals::signal_number());
        }
        return 0;
    });
}
