// harbour-wave: the wave provider behind the harbour topics (docs/waves.md, "The wave provider").

#include "harbour/common/error.hpp"
#include "harbour/dds/signals.hpp"
#include "harbour/node/service_main.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/wave_node/wave_node.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-wave", [&] {
        cxxopts::Options options("harbour-wave",
            "Answers every ShipState of a run in waves with its WaveForce "
            "(mean drift force, wave-frequency displacement); the wave model "
            "and its parameters come with the run's RunControl.");
        harbour::node::add_common_flags(options);
        options.add_options()("name", "origin written into the provider's RunEvents",
            cxxopts::value<std::string>()->default_value("wave"));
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
        harbour::wave_node::wave_options opt;
        opt.domain = flags.domain;
        opt.vessel = flags.vessel;
        opt.hull = harbour::scenario::hull_from_ship(harbour::node::load_ship(flags.config));
        opt.name = result["name"].as<std::string>();
        if (opt.name.empty() || opt.name.size() > 31) {
            throw harbour::common::input_error("--name: must be 1..31 characters");
        }
        opt.listener_dispatch = harbour::node::read_dispatch_listener(result);
        harbour::node::setup_logging(opt.name, flags.log_level);

        harbour::dds::shutdown_signals signals;
        harbour::wave_node::wave_node node(opt);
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
