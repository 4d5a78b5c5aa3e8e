#pragma once
// harbour-dashboard's node (docs/dashboard.md): watches the runs on the DDS domain with the
// monitor QoS (it never holds a writer back), their states from the producers' low-rate state
// view, and pushes them to the pages over WebSocket, at
// most once per push period per vessel (the newest state wins); takes manual commands,
// take-overs and run control from the pages. In manual mode it is the run's commander: it
// publishes ShipCommand (COMMANDER_MANUAL) at a fixed rate with the latest slider values and
// cuts the rpm to 0 when no manual message came for the dead-man time. In ann or pilot mode it
// republishes the latest shadow command of that commander as the real one. With a log database
// it answers the pages' requests for the runs table and for a whole logged run to replay.

#include "harbour/dashboard/http_server.hpp"
#include "harbour/dds/waitset.hpp"
#include "harbour/dynamics/ship.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace harbour::dashboard {

struct dashboard_options {
    int domain = 0; // DDS domain id
    // The participant's Cyclone configuration; empty: CYCLONEDDS_URI (node::dds_config).
    std::string dds_config;
    std::string name = "dashboard"; // Presence name and RunControl.commander of its runs
    std::vector<std::string> vessels{"boat1"}; // announced to pages before any state is seen
    dynamics::ship_params ship{}; // limits that manual commands are checked against
    http_options http{};
    double push_period_s = 0.05; // at most one state per vessel per period to each page (s)
    double command_period_s = 0.1; // manual / relayed ShipCommand period (s)
    double deadman_s = 1.0; // no manual message for this long: rpm 0, rudder held (s)
    double time_limit_s = 600.0; // sim time limit of the runs it starts (s)
    // Also read ShipCommand itself (every commander's commands, not only its own and the
    // shadows'). Off by default: a monitor reader on ShipCommand slows a lockstep run by a
    // quarter or more (docs/dashboard.md, "Cost on a lockstep run").
    bool watch_commands = false;
    // Also read ShipState itself, not only the state view the plant and harbour-nav publish
    // (node::state_view): for a producer that publishes no view. Off by default for the same
    // reason: every lockstep step would be sent to the dashboard too.
    bool watch_states = false;
    // The SQLite log the runs table and replays read (read-only; the logger may be writing it).
    // Empty: no log, the pages are told so and runs/replay requests are refused.
    std::string db_path;
    // A replay carries at most this many samples; a longer run is decimated evenly (-).
    std::size_t replay_max_samples = 20000;
};

struct dashboard_counters {
    std::uint64_t pages_opened = 0;
    std::uint64_t messages_in = 0; // accepted page messages
    std::uint64_t refused = 0; // page messages answered with an error
    std::uint64_t states_in = 0;
    std::uint64_t states_pushed = 0; // state messages broadcast (each goes to every page)
    std::uint64_t commands_out = 0; // ShipCommands this node published
    std::uint64_t deadman_trips = 0;
    std::uint64_t runs_started = 0;
    std::uint64_t replays_sent = 0; // replay answers (whole logged runs) sent to pages
};

class dashboard_node {
public:
    // Joins the domain and starts serving HTTP. Throws dds::error, std::runtime_error (address).
    explicit dashboard_node(dashboard_options options);
    ~dashboard_node();
    dashboard_node(const dashboard_node&) = delete;
    dashboard_node& operator=(const dashboard_node&) = delete;

    unsigned short http_port() const;
    void run();
    void stop();
    // Registered with the shutdown signals (node::serve).
    const dds::guard_condition& wake_guard() const;
    dashboard_counters counters() const;
    std::string summary() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::dashboard
