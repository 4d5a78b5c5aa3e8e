#pragma once
// harbour-nav (docs/navigation.md, "harbour-nav"): a real boat's GNSS/heading feed in place of
// the simulated plant. NMEA 0183 lines from line sources (nav_io) and/or gpsd's reports go
// through nmea::reader → nav::sentence_mapper (receive-time stamps) → nav::estimator, and every
// 1/rate s (wall clock) the estimate is published as the vessel's ShipState: midship x, y, ψ in
// the harbour's local frame, u, v, r, the antenna's latitude and longitude, with per-part valid
// bits and the measurement time of the pose. A part that is not valid is written as 0 with its
// bit cleared, so no NaN ever goes out.
//
// Runs: the node follows RunControl for its vessel. From a START on, its states carry that run id,
// step k from 0 at each publication and t = (wall seconds since the START) · warp, so that the
// commander that answers the plant answers the boat; the run's terminal RunEvent (or a STOP or
// RESET) returns it to run id 0, where states go on for a live view and the logger.
//
// Threads: each source calls back on its own thread and hands its line or report over under the
// node's lock; the publication timer and the RunControl/RunEvent handlers run on the node's loop.

#include "harbour/dds/dds.hpp"
#include "harbour/dynamics/ship.hpp"
#include "harbour/nav/measurement.hpp"
#include "harbour/nav_io/source_url.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace harbour::nav_node {

struct nav_options {
    dds_domainid_t domain = 0;
    // The participant's Cyclone configuration; empty: CYCLONEDDS_URI (node::dds_config).
    std::string dds_config;
    std::string vessel = "boat1"; // the boat this feed describes
    std::string name = "nav"; // Presence name
    std::vector<nav_io::source_url> nmea; // line sources (--nmea)
    std::optional<nav_io::tcp_url> gpsd; // gpsd's address (--gpsd)
    nav::datum origin{}; // the harbour's local frame
    dynamics::antenna_position antenna{}; // from midship, body frame (m)
    double rate_hz = 10.0; // ShipState publications per wall second
    // Oldest a fix, heading, velocity or rate of turn may be (s, by its receive time) for the
    // part resting on it to be valid.
    double stale_after_s = 1.0;
};

// Throws common::input_error naming the problem (no source, a rate or staleness out of range, a
// vessel or name too long, a bad datum).
void check(const nav_options& o);

struct nav_counters {
    std::map<std::string, std::uint64_t> accepted; // sentences by type ("RMC", "HDT")
    std::map<std::string, std::uint64_t> rejected; // lines by reject reason ("bad_checksum")
    std::uint64_t measurements = 0; // handed to the estimator
    std::uint64_t gpsd_tpv = 0; // TPV reports from gpsd
    std::uint64_t gpsd_att_headings = 0; // ATT headings used (no NMEA heading was fresh)
    // Fixes and velocities from NMEA that gpsd's TPV already gives (--gpsd): not used.
    std::uint64_t duplicates_skipped = 0;
    std::uint64_t estimator_rejected = 0; // measurements the estimator refused
    std::uint64_t states = 0; // ShipStates published
    std::uint64_t states_with_pose = 0;
    std::uint64_t outages = 0; // sources lost or silent (one per outage)
    std::uint64_t runs = 0; // runs followed
};

class nav_node {
public:
    // Creates the participant, topics, readers, writer and the sources (not started). Throws
    // dds::error, common::input_error.
    explicit nav_node(nav_options options);
    ~nav_node();
    nav_node(const nav_node&) = delete;
    nav_node& operator=(const nav_node&) = delete;

    // Starts the sources, serves until stop() or the wake guard (a shutdown signal), stops the
    // sources and logs the summary. Throws dds::error.
    void run();
    void stop();
    const dds::guard_condition& wake_guard() const;

    nav_counters counters() const; // a copy taken under the node's lock
    std::string summary() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::nav_node
