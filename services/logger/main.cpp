// harbour-logger: records every sample of every harbour topic in the SQLite run log
// (docs/logging.md). SIGINT/SIGTERM: takes what is left, commits, exits 0.

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/dds/signals.hpp"
#include "harbour/logger/logger_node.hpp"
#include "harbour/node/service_main.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-logger", [&] {
        cxxopts::Options options("harbour-logger",
            "Records ShipState, ShipCommand, WaveForce, RunControl, "
            "DockingGoal and RunEvent samples in a SQLite log; reports "
            "gaps in a run's steps (docs/logging.md).");
        harbour::node::add_common_flags(options);
        options.add_options()("db", "log database file (SQLite, WAL; created when missing)",
            cxxopts::value<std::string>())("batch-ms",
            "commit at least every this many milliseconds of wall time (ms)",
            cxxopts::value<std::string>()->default_value("100"))("drain-ms",
            "take from the readers at most every this many milliseconds; samples wait in the "
            "readers meanwhile, none is lost (ms; 0: at every wake-up)",
            cxxopts::value<std::string>()->default_value("5"));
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
        if (result.count("db") == 0 || result["db"].as<std::string>().empty()) {
            throw harbour::common::input_error("--db FILE is required");
        }
        // The logger does not simulate; a --config is still checked so a launch file with a
        // broken ship file fails at every process alike.
        (void)harbour::node::load_ship(flags.config);
        harbour::logger::logger_options opt;
        opt.domain = flags.domain;
        opt.vessel = flags.vessel;
        opt.db_path = result["db"].as<std::string>();
        opt.batching.batch_interval = std::chrono::milliseconds(harbour::common::parse_integer(
            result["batch-ms"].as<std::string>(), "--batch-ms", 1, 60'000));
        opt.drain_interval = std::chrono::milliseconds(harbour::common::parse_integer(
            result["drain-ms"].as<std::string>(), "--drain-ms", 0, 1'000));
        harbour::node::setup_logging("logger", flags.log_level);

        harbour::dds::shutdown_signals signals;
        harbour::logger::logger_node node(opt);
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
