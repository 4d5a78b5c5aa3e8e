// harbour-pilot: the known-good demonstrator of DESIGN.md §7 (LOS + PD + rpm schedule) as a
// commander: answers every ShipState with guidance::pilot_command (docs/protocol.md).

#include "harbour/commander/commander_node.hpp"
#include "harbour/common/error.hpp"
#include "harbour/dds/signals.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/node/service_main.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-pilot", [&] {
        cxxopts::Options options("harbour-pilot",
            "Steers every vessel's runs to their DockingGoal with the LOS + PD "
            "demonstrator of DESIGN.md §7; publishes DOCKED when docked.");
        harbour::node::add_common_flags(options);
        options.add_options()("name",
            "commander name: origin of its RunEvents, matched against "
            "RunControl.commander",
            cxxopts::value<std::string>()->default_value("pilot"));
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
        // The rudder limit comes from the ship file, so the pilot never asks for more than the
        // plant would apply.
        const auto ship = harbour::node::load_ship(flags.config);
        harbour::commander::commander_options opt;
        opt.domain = flags.domain;
        opt.vessel = flags.vessel;
        opt.name = result["name"].as<std::string>();
        if (opt.name.empty() || opt.name.size() > 31) {
            throw harbour::common::input_error("--name: must be 1..31 characters");
        }
        opt.source = harbour::commander::command_source::pilot;
        opt.listener_dispatch = harbour::node::read_dispatch_listener(result);
        harbour::node::setup_logging(opt.name, flags.log_level);

        const harbour::guidance::pilot_gains gains;
        const double rudder_max_rad = ship.lim.rudder_max_rad;
        harbour::dds::shutdown_signals signals;
        harbour::commander::commander_node node(opt,
            harbour::commander::make_policy(
                [gains, rudder_max_rad](
                    const harbour::dynamics::state& s, const harbour::guidance::docking_goal& g) {
                    return harbour::guidance::pilot_command(s, g, gains, rudder_max_rad);
                }));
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
