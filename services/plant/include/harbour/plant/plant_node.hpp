#pragma once
// harbour-plant's node: the plant side of the run protocol (protocol::plant_vessel, one per
// vessel, each with its own ship) behind the harbour topics. This class only moves samples: it
// converts them at the DDS edge, feeds the vessels, and publishes what they ask for. The protocol
// itself (lockstep, real time, readiness, re-sends, holds) is libs/protocol's, tested there.

#include "harbour/dds/dds.hpp"
#include "harbour/dynamics/ship.hpp"
#include "harbour/nav/simulated_receiver.hpp"
#include "harbour/protocol/plant_run.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace harbour::plant {

// Where the answers (ShipCommand, WaveForce) are taken and the next step integrated:
// listener — on Cyclone's receive thread, as soon as the answer arrives (the fast path, as
//            ddsperf's default mode); waitset — on the node's loop thread after a waitset wake.
enum class dispatch { listener, waitset };

// The plant as a GNSS receiver on the simulated boat (docs/navigation.md, "Simulated receiver"):
// every step's state becomes the NMEA sentences the receiver would send, written to `url`
// (tcp://[ADDR]:PORT, a server gpsd or harbour-nav connect to; udp://HOST:PORT), and the true
// state goes to the truth topic instead of ShipState, so that the commander steers on what the
// navigation feed makes of the sentences. Real-time runs only. The receiver's epoch (UTC at
// simulation time 0) is the wall clock at each run's start; its antenna is the ship file's.
struct receiver_options {
    std::string url;
    nav::receiver_config config; // datum, rates, talkers, latency, noise, seed
};

struct plant_options {
    dds_domainid_t domain = 0;
    // The participant's Cyclone configuration; empty: CYCLONEDDS_URI (node::dds_config).
    std::string dds_config;
    std::string vessel; // serve only this vessel id; empty: every vessel
    dynamics::ship_params ship; // the boat of every vessel without a ship of its own
    std::map<std::string, dynamics::ship_params> ships; // vessel id → its own boat
    std::string name = "plant"; // origin of the plant's RunEvents
    // Lockstep: ShipState(0) waits for this many announced ShipState readers (matched both ways)
    // and for one process of every role in wait_for (e.g. the logger).
    std::uint32_t min_state_readers = 1;
    std::vector<protocol::role> wait_for;
    plant::dispatch dispatch = plant::dispatch::listener;
    std::optional<receiver_options> receiver; // set: feed a simulated receiver (above)
};

using plant_counters = protocol::plant_counters;

class plant_node {
public:
    // Creates the participant, topics, readers and writers. Throws dds::error, and
    // common::input_error for an unphysical ship.
    explicit plant_node(plant_options options);
    ~plant_node();
    plant_node(const plant_node&) = delete;
    plant_node& operator=(const plant_node&) = delete;

    // Serves runs until stop() or the wake guard (a shutdown signal). Throws what went wrong.
    void run();
    void stop();
    const dds::guard_condition& wake_guard() const;

    // A copy taken under the node's lock.
    plant_counters counters() const;
    std::string summary() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::plant
