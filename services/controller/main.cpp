// harbour-controller: the trained ANN in the loop (docs/controller.md). Loads --model files at
// start (the default model, and models of single vessels) and/or takes ModelUpdates; answers every
// ShipState with its vessel's network's ShipCommand, clamped to the ship's limits; DOCKED/FAULT as
// every commander (docs/protocol.md).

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
            "FILE: the default model (JSON, `harbour train --out`) for every vessel without one "
            "of its own; ID=FILE: vessel ID's own model (repeatable). Without any, ModelUpdates "
            "bring them",
            cxxopts::value<std::vector<std::string>>());
        harbour::node::add_stale_after_flag(options);
        harbour::node::add_name_flag(options,
            "commander name: origin of its RunEvents, matched against RunControl.commander",
            "controller");
        harbour::node::add_dispatch_flag(options);
        options.add_options()("shadow",
            "answer every run's states on the shadow topic only: never obeyed by the plant, no "
            "RunEvents (the dashboard's prediction view)");
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& result = *parsed;
        const auto flags = harbour::node::read_common_flags(result);
        harbour::controller::controller_options opt;
        opt.commander.domain = flags.domain;
        opt.commander.dds_config = harbour::node::dds_config(flags, "controller");
        opt.commander.vessel = flags.vessel;
        opt.commander.name = harbour::node::read_name_flag(result);
        opt.commander.listener_dispatch = harbour::node::read_dispatch_listener(result);
        opt.commander.stale_after_s = harbour::node::read_stale_after(result);
        opt.commander.shadow = result.count("shadow") > 0;
        // The limits come from the ship file, so the network is never obeyed beyond what the
        // plant (or the boat) would apply.
        opt.policy.lim = harbour::node::load_ship(flags.config).lim;
        // A bad model is a bad input: refused before any DDS entity exists.
        std::shared_ptr<const harbour::controller::controller_model> initial;
        harbour::controller::vessel_models own;
        if (result.count("model")) {
            for (const auto& spec : result["model"].as<std::vector<std::string>>()) {
                if (spec.empty()) {
                    continue; // `--model ''`: no file, as before
                }
                // ID=FILE when what comes before the first '=' can be a vessel id; a path such
                // as dir/a=b.json stays a file.
                const auto eq = spec.find('=');
                const bool for_vessel
                    = eq != std::string::npos && spec.find('/') > eq; // npos when there is no '/'
                if (!for_vessel) {
                    if (initial) {
                        throw harbour::common::input_error("--model: a second default model ("
                            + spec + " after " + initial->origin
                            + "); a vessel's own model is --model ID=FILE");
                    }
                    initial = harbour::controller::load_file(spec);
                    continue;
                }
                const std::string id = spec.substr(0, eq);
                const std::string file = spec.substr(eq + 1);
                if (id.empty() || id.size() > 31 || file.empty()) {
                    throw harbour::common::input_error("--model: expected FILE or ID=FILE with a "
                                                       "vessel id of 1..31 characters, got '"
                        + spec + "'");
                }
                if (!flags.vessel.empty() && id != flags.vessel) {
                    throw harbour::common::input_error("--model " + spec + ": this controller "
                        + "serves only vessel '" + flags.vessel + "' (--vessel)");
                }
                if (own.count(id) != 0) {
                    throw harbour::common::input_error(
                        "--model: vessel '" + id + "' has two model files");
                }
                own.emplace(id, harbour::controller::load_file(file));
            }
        }
        harbour::node::setup_logging(opt.commander.name, flags.log_level);

        return harbour::node::serve(
            [&] { return harbour::controller::controller_node(opt, initial, own); });
    });
}
