// harbour-wave: the wave provider behind the harbour topics (docs/waves.md, "The wave provider").

#include "harbour/common/error.hpp"
#include "harbour/node/serve.hpp"
#include "harbour/node/service_main.hpp"
#include "harbour/scenario/scenario.hpp"
#include "harbour/wave_node/wave_node.hpp"

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-wave", [&] {
        cxxopts::Options options("harbour-wave",
            "Answers every ShipState of a run in waves with its WaveForce "
            "(mean drift force, wave-frequency displacement); the wave model "
            "and its parameters come with the run's RunControl.");
        harbour::node::add_common_flags(options);
        harbour::node::add_name_flag(
            options, "origin written into the provider's RunEvents", "wave");
        harbour::node::add_dispatch_flag(options);
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& result = *parsed;
        const auto flags = harbour::node::read_common_flags(result);
        harbour::wave_node::wave_options opt;
        opt.domain = flags.domain;
        opt.dds_config = harbour::node::dds_config(flags, "wave");
        opt.vessel = flags.vessel;
        opt.hull = harbour::scenario::hull_from_ship(harbour::node::load_ship(flags.config));
        opt.name = harbour::node::read_name_flag(result);
        opt.listener_dispatch = harbour::node::read_dispatch_listener(result);
        harbour::node::setup_logging(opt.name, flags.log_level);

        return harbour::node::serve([&] { return harbour::wave_node::wave_node(opt); });
    });
}
