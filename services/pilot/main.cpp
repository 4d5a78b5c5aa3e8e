// harbour-pilot: the known-good demonstrator (LOS + PD + rpm schedule, docs/pilot.md) as a
// commander: answers every ShipState with guidance::pilot_command (docs/protocol.md).

#include "harbour/commander/commander_node.hpp"
#include "harbour/common/error.hpp"
#include "harbour/guidance/docking.hpp"
#include "harbour/node/serve.hpp"
#include "harbour/node/service_main.hpp"

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-pilot", [&] {
        cxxopts::Options options("harbour-pilot",
            "Steers every vessel's runs to their DockingGoal with the LOS + PD "
            "demonstrator (docs/pilot.md); publishes DOCKED when docked.");
        harbour::node::add_common_flags(options);
        harbour::node::add_name_flag(options,
            "commander name: origin of its RunEvents, matched against RunControl.commander",
            "pilot");
        harbour::node::add_dispatch_flag(options);
        options.add_options()("shadow",
            "answer every run's states on the shadow topic only: never obeyed by the plant, no "
            "RunEvents (the dashboard's prediction view)");
        harbour::node::add_stale_after_flag(options);
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& result = *parsed;
        const auto flags = harbour::node::read_common_flags(result);
        // The rudder limit comes from the ship file, so the pilot never asks for more than the
        // plant would apply.
        const auto ship = harbour::node::load_ship(flags.config);
        harbour::commander::commander_options opt;
        opt.domain = flags.domain;
        opt.dds_config = harbour::node::dds_config(flags, "pilot");
        opt.vessel = flags.vessel;
        opt.name = harbour::node::read_name_flag(result);
        opt.source = harbour::commander::command_source::pilot;
        opt.listener_dispatch = harbour::node::read_dispatch_listener(result);
        opt.stale_after_s = harbour::node::read_stale_after(result);
        opt.shadow = result.count("shadow") > 0;
        harbour::node::setup_logging(opt.name, flags.log_level);

        const harbour::guidance::pilot_gains gains;
        const double rudder_max_rad = ship.lim.rudder_max_rad;
        return harbour::node::serve([&] {
            return harbour::commander::commander_node(opt,
                harbour::commander::make_policy(
                    [gains, rudder_max_rad](const harbour::dynamics::state& s,
                        const harbour::guidance::docking_goal& g) {
                        return harbour::guidance::pilot_command(s, g, gains, rudder_max_rad);
                    }));
        });
    });
}
