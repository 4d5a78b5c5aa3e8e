#pragma once
// The plant: the 3-DOF dynamics (libs/dynamics) behind the harbour topics, following the run
// protocol of docs/protocol.md (LOCKSTEP and REALTIME, several vessels at once, one run per
// vessel). The node owns its DDS entities; run() is its loop. Deleting the node deletes them.

#include "harbour/dds/dds.hpp"
#include "harbour/dynamics/ship.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace harbour::plant {

// Where the answers (ShipCommand, WaveForce) are taken and the next step integrated:
// listener — on Cyclone's receive thread, as soon as the answer arrives (the fast path, as
//            ddsperf's default mode); waitset — on the node's loop thread after a waitset wake.
enum class dispatch { listener, waitset };

struct plant_options {
    dds_domainid_t domain = 0;
    std::string vessel; // serve only this vessel id; empty: every vessel
    dynamics::ship_params ship; // the boat every vessel is simulated with
    std::string name = "plant"; // origin of the plant's RunEvents
    // Lockstep: ShipState(0) is published only once this many ShipState readers are matched
    // (and one process has both a ShipState reader and a ShipCommand writer): 2 when a logger
    // must see step 0 as well.
    std::uint32_t min_state_readers = 1;
    plant::dispatch dispatch = plant::dispatch::listener;
};

// What a user of the plant cares about; summary() prints them on one line.
struct plant_counters {
    std::uint64_t runs_started = 0;
    std::uint64_t runs_timeout = 0;
    std::uint64_t runs_aborted = 0;
    std::uint64_t runs_fault = 0;
    std::uint64_t runs_stopped = 0;
    std::uint64_t runs_ended_by_commander = 0; // DOCKED or FAULT from the commander
    std::uint64_t controls_rejected = 0; // invalid RunControl (a FAULT event is sent)
    std::uint64_t states_out = 0;
    std::uint64_t steps = 0; // integrated steps
    std::uint64_t commands_in = 0;
    std::uint64_t commands_ignored = 0; // other run, other step, idle vessel
    std::uint64_t commands_nonfinite = 0; // rejected, never integrated
    std::uint64_t waves_in = 0;
    std::uint64_t waves_ignored = 0;
    std::uint64_t waves_nonfinite = 0;
    std::uint64_t rudder_clamped = 0;
    std::uint64_t rpm_clamped = 0;
    std::uint64_t stale_commands = 0; // real time: steps taken with rpm 0 (stale/lost)
    std::uint64_t liveliness_lost = 0; // commander writers reported not alive
    double wait_s = 0.0; // lockstep: wall time waiting for answers (s)
    double max_wait_s = 0.0; // lockstep: longest single wait (s)
};

class plant_node {
public:
    // Creates the participant, topics, readers and writers. Throws dds::error.
    explicit plant_node(plant_options options);
    ~plant_node();
    plant_node(const plant_node&) = delete;
    plant_node& operator=(const plant_node&) = delete;

    // Serves runs until stop() is called or the guard (see wake_guard()) is triggered by a
    // shutdown signal. Throws dds::error on a DDS failure.
    void run();
    // Asks run() to return; callable from any thread.
    void stop();
    // The guard condition that wakes run(): register it with dds::shutdown_signals::notify.
    const dds::guard_condition& wake_guard() const;

    const plant_counters& counters() const;
    std::string summary() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::plant
