// harbour-controller: the trained ANN in the loop (docs/controller.md). Loads --model at start
// and/or takes ModelUpdates; answers every ShipState with the network's ShipCommand, clamped to
// the ship's limits; DOCKED/FAULT as every commander (docs/protocol.md).

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/controller/controller_node.hpp"
#include "harbour/node/serve.hpp"
#include "harbour/node/service_main.hpp"

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-controller", [&] {
        cxxopts::Options options("harbour-controller",
            "Steers every vessel's runs with a trained network (state → rudder, rpm), clamped "
            "to the ship's limits; publishes DOCKED when docked, FAULT on a non-finite output. "
            "Takes newer models from ModelUpdate between two steps.");
        harbour::node::add_common_flags(options);
        options.add_options()("model",
            "model file (JSON, `harbour train --out`); without it the first ModelUpdate is "
            "used",
            cxxopts::value<std::string>()->default_value(""))("stale-after",
            "real time: a ShipState older than this many seconds when answered gets rpm 0 (s)",
            cxxopts::value<std::string>()->default_value("0.5"));
        harbour::node::add_name_flag(options,
            "commander name: origin of its RunEvents, matched against RunControl.commander",
            "controller");
        harbour::node::add_dispatch_flag(options);
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& result = *parsed;
        const auto flags = harbour::node::read_common_flags(result);
        harbour::controller::controller_options opt;
        opt.commander.domain = flags.domain;
        opt.commander.vessel = flags.vessel;
        opt.commander.name = harbour::node::read_name_flag(result);
        opt.commander.listener_dispatch = harbour::node::read_dispatch_listener(result);
        opt.policy.stale_after_s = harbour::common::parse_number(
            result["stale-after"].as<std::string>(), "--stale-after");
        if (!(opt.policy.stale_after_s > 0.0 && opt.policy.stale_after_s <= 3600.0)) {
            throw harbour::common::input_error("--stale-after: must be in (0, 3600] s");
        }
        // The limits come from the ship file, so the network is never obeyed beyond what the
        // plant (or the boat) would apply.
        opt.policy.lim = harbour::node::load_ship(flags.config).lim;
        // A bad model is a bad input: refused before any DDS entity exists.
        std::shared_ptr<const harbour::controller::controller_model> initial;
        const auto model_path = result["model"].as<std::string>();
        if (!model_path.empty()) {
            initial = harbour::controller::load_file(model_path);
        }
        harbour::node::setup_logging(opt.commander.name, flags.log_level);

        return harbour::node::serve(
            [&] { return harbour::controller::controller_node(opt, initial); });
    });
}
