// harbour-controller: the trained ANN in the loop (docs/controller.md). Loads --model at start
// and/or takes ModelUpdates; answers every ShipState with the network's ShipCommand, clamped to
// the ship's limits; DOCKED/FAULT as every commander (docs/protocol.md).

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/controller/controller_node.hpp"
#include "harbour/dds/signals.hpp"
#include "harbour/node/service_main.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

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
            cxxopts::value<std::string>()->default_value(""))("name",
            "commander name: origin of its RunEvents, matched against RunControl.commander",
            cxxopts::value<std::string>()->default_value("controller"))("stale-after",
            "real time: a ShipState older than this many seconds when answered gets rpm 0 (s)",
            cxxopts::value<std::string>()->default_value("0.5"));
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
        harbour::controller::controller_options opt;
        opt.commander.domain = flags.domain;
        opt.commander.vessel = flags.vessel;
        opt.commander.name = result["name"].as<std::string>();
        if (opt.commander.name.empty() || opt.commander.name.size() > 31) {
            throw harbour::common::input_error("--name: must be 1..31 characters");
        }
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

        harbour::dds::shutdown_signals signals;
        harbour::controller::controller_node node(opt, initial);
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
