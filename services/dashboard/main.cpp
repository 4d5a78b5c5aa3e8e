// harbour-dashboard: the browser's view of the runs on the domain, and a person's hands on the
// boat (docs/dashboard.md). HTTP + WebSocket on loopback unless told otherwise.

#include "harbour/common/error.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dashboard/dashboard_node.hpp"
#include "harbour/node/serve.hpp"
#include "harbour/node/service_main.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace {

// The page's directory: www/ of the share directory ($HARBOUR_SHARE_DIR, or <bin>/../share/harbour
// installed and in the build tree).
std::string find_www()
{
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const std::string index = harbour::config::find_share_file(
        "www/index.html", ec ? std::string(".") : self.parent_path().string());
    return std::filesystem::path(index).parent_path().string();
}

// "ADDR:PORT" → its parts; PORT 0..65535 (0: any free port).
std::pair<std::string, unsigned short> parse_http(const std::string& spec)
{
    const auto colon = spec.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size()) {
        throw harbour::common::input_error("--http: expected ADDR:PORT, got '" + spec + "'");
    }
    const std::string port = spec.substr(colon + 1);
    if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos
        || std::stoul(port) > 65535) {
        throw harbour::common::input_error("--http: bad port '" + port + "'");
    }
    return {spec.substr(0, colon), static_cast<unsigned short>(std::stoul(port))};
}

} // namespace

int main(int argc, char** argv)
{
    return harbour::node::guarded_main("harbour-dashboard", [&] {
        cxxopts::Options options("harbour-dashboard",
            "Serves the live dashboard: the runs on the DDS domain pushed to the page over "
            "WebSocket, manual control with a dead-man, take-over by the ANN or the pilot, run "
            "start and stop.");
        harbour::node::add_common_flags(options);
        options.add_options()("http", "ADDR:PORT to serve on (port 0: any free one)",
            cxxopts::value<std::string>()->default_value("127.0.0.1:8080"))("www",
            "directory of the page (default: the installed one)",
            cxxopts::value<std::string>()->default_value(""))("watch-commands",
            "also show every commander's ShipCommands (costs a lockstep run about a quarter of "
            "its speed; without it: the dashboard's own and the shadows')")("watch-states",
            "also read ShipState itself, for producers that publish no state view (every "
            "lockstep step is then sent to the dashboard too)")("db",
            "SQLite log for the runs table and replays (read-only; the logger may be writing it)",
            cxxopts::value<std::string>()->default_value(""));
        harbour::node::add_name_flag(options,
            "dashboard name: its Presence and the RunControl.commander of the runs it starts",
            "dashboard");
        const auto parsed = harbour::node::parse_flags(options, argc, argv);
        if (!parsed) {
            return 0;
        }
        const auto& result = *parsed;
        const auto flags = harbour::node::read_common_flags(result);
        harbour::dashboard::dashboard_options opt;
        opt.domain = flags.domain;
        opt.dds_config = harbour::node::dds_config(flags, "dashboard");
        opt.name = harbour::node::read_name_flag(result);
        if (!flags.vessel.empty()) {
            opt.vessels = {flags.vessel};
        }
        opt.ship = harbour::node::load_ship(flags.config);
        opt.watch_commands = result.count("watch-commands") > 0;
        opt.watch_states = result.count("watch-states") > 0;
        const auto [addr, port] = parse_http(result["http"].as<std::string>());
        opt.http.address = addr;
        opt.http.port = port;
        opt.db_path = result["db"].as<std::string>();
        opt.http.www_dir = result["www"].as<std::string>();
        if (opt.http.www_dir.empty()) {
            opt.http.www_dir = find_www();
        } else if (!std::filesystem::is_directory(opt.http.www_dir)) {
            throw harbour::common::input_error("--www: no directory " + opt.http.www_dir);
        }
        harbour::node::setup_logging(opt.name, flags.log_level);
        return harbour::node::serve([&] { return harbour::dashboard::dashboard_node(opt); });
    });
}
