// harbour-logger: records every sample of every harbour topic in the SQLite run log
// (docs/logging.md). SIGINT/SIGTERM: takes what is left, commits, exits 0.

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/logger/logger_node.hpp"
#include "harbour/node/serve.hpp"
#include "harbour/node/service_main.hpp"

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
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& result = *parsed;
        const auto flags = harbour::node::read_common_flags(result);
        if (result.count("db") == 0 || result["db"].as<std::string>().empty()) {
            throw harbour::common::input_error("--db FILE is required");
        }
        // The logger does not simulate; a --config is still checked so a launch file with a
        // broken ship file fails at every process alike.
        (void)harbour::node::load_ship(flags.config);
        harbour::logger::logger_options opt;
        opt.domain = flags.domain;
        opt.dds_config = harbour::node::dds_config(flags, "logger");
        opt.vessel = flags.vessel;
        opt.db_path = result["db"].as<std::string>();
        opt.batching.batch_interval = std::chrono::milliseconds(harbour::common::parse_integer(
            result["batch-ms"].as<std::string>(), "--batch-ms", 1, 60'000));
        opt.drain_interval = std::chrono::milliseconds(harbour::common::parse_integer(
            result["drain-ms"].as<std::string>(), "--drain-ms", 0, 1'000));
        harbour::node::setup_logging("logger", flags.log_level);

        return harbour::node::serve([&] { return harbour::logger::logger_node(opt); });
    });
}
