#pragma once
// The wave provider (docs/waves.md, docs/protocol.md): on RunControl START with CONDITION_WAVES it
// builds the run's wave model from RunControl.waves and seed, and answers every ShipState(k) of
// that run with WaveForce(k): the mean drift force for the equations of motion and the first-order
// wave-frequency displacement the plant superposes on the pose it publishes. Calm runs get no
// answers. Bad wave parameters end the run with a RunEvent FAULT naming the problem.
//
// The forces are evaluated at the maneuvering pose: the provider removes from the published
// pose of ShipState(k) the displacement it sent with WaveForce(k−1) (which the plant superposed
// on it), so the wave-frequency motion does not feed back into its own forcing. The logic is
// protocol::wave_side's; this node moves its samples and announces its Presence (role wave).

#include "harbour/dds/dds.hpp"
#include "harbour/protocol/wave_run.hpp"
#include "harbour/waves/hull.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace harbour::wave_node {

struct wave_options {
    dds_domainid_t domain = 0;
    // The participant's Cyclone configuration; empty: CYCLONEDDS_URI (node::dds_config).
    std::string dds_config;
    std::string vessel; // serve only this vessel id; empty: every vessel
    waves::hull_box hull; // the boat's box and inertia (from its ship file)
    std::string name = "wave"; // origin of the provider's RunEvents
    // Handle ShipStates on Cyclone's receive thread (lowest latency, the default) or on the
    // loop thread after a waitset wake.
    bool listener_dispatch = true;
};

struct wave_counters : protocol::wave_counters {
    double eval_s = 0.0; // wall time spent answering states (wave models included) (s)
};

class wave_node {
public:
    // Creates the participant, topics, readers and writers. Throws dds::error, and
    // common::input_error for an invalid hull.
    explicit wave_node(wave_options options);
    ~wave_node();
    wave_node(const wave_node&) = delete;
    wave_node& operator=(const wave_node&) = delete;

    // Serves until stop() or the wake guard triggered by a shutdown signal. Throws dds::error.
    void run();
    // Asks run() to return; callable from any thread.
    void stop();
    const dds::guard_condition& wake_guard() const;

    // A copy taken under the node's lock.
    wave_counters counters() const;
    std::string summary() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::wave_node
