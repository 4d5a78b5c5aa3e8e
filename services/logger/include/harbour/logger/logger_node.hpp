#pragma once
// The logger: subscribes to every harbour topic and records every sample in the SQLite run log
// (libs/logstore, docs/logging.md). Loses nothing it receives: batched commits every 100 ms, at
// every verdict and at shutdown. Gaps in a run's step sequence are reported (spdlog warning) and
// counted in runs.gaps. Once a run has ended it gives its verdict: as soon as every sample the
// run must have is logged, or `verdict_patience` after its terminal event or its last sample
// since, whichever is later, with what is missing, it
// records runs.complete and publishes RunEvent LOGGED (reason "complete", or what is missing), so
// that whoever drives the runs knows the run is on disk, whole or not. It announces its Presence
// (role logger): a plant told to wait for a logger starts a run only when it hears everything.
// It also records the plant's true state (topic harbour_ShipStateTruth) as vessel "<v>.truth",
// and ShipStates of no run (run_id 0) in one live run per session and vessel, ended STOPPED
// "logger stopped" when it stops (docs/logging.md).

#include "harbour/dds/dds.hpp"
#include "harbour/logstore/writer.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

namespace harbour::logger {

struct logger_options {
    dds_domainid_t domain = 0;
    // The participant's Cyclone configuration; empty: CYCLONEDDS_URI (node::dds_config).
    std::string dds_config;
    std::string vessel; // record only this vessel id; empty: every vessel
    std::string db_path; // the log database (created when missing)
    logstore::writer_options batching{};
    // Least wall time between two takes from the readers. The readers keep every sample
    // (reliable, KEEP_ALL), so waiting loses nothing; it turns one wake-up per sample into one per
    // interval, which leaves the CPU to the processes on a lockstep step's critical path (on two
    // cores the logger's wake-ups cost plant, commander and wave provider their turn). 0: take
    // at every wake-up.
    std::chrono::microseconds drain_interval{std::chrono::milliseconds(5)};
    // After a run's terminal event, how long (wall) its missing samples may still arrive before
    // the run is declared incomplete.
    std::chrono::milliseconds verdict_patience{2000};
    std::string name = "logger"; // its Presence name and the origin of its LOGGED events
};

// What a user of the logger cares about; summary() prints them on one line.
struct logger_counters {
    std::uint64_t states = 0, commands = 0, waves = 0, events = 0, controls = 0, goals = 0;
    std::uint64_t shadow_commands = 0; // a shadow commander's labels (ShipCommandShadow)
    std::uint64_t truth = 0; // states of the truth topic, in runs (vessel "<v>.truth")
    std::uint64_t live = 0; // states of no run (run_id 0), in the session's live runs
    std::uint64_t ignored
        = 0; // commands, forces, events of no run (run_id 0), negative step, other vessel
    std::uint64_t gaps = 0; // gaps reported (each may span several steps)
    std::uint64_t missing_steps = 0;
    std::uint64_t complete = 0, incomplete = 0; // verdicts given
};

class logger_node {
public:
    // Opens the database and creates the participant, topics and readers. Throws
    // logstore::bad_database (a damaged --db file), dds::error.
    explicit logger_node(logger_options options);
    ~logger_node();
    logger_node(const logger_node&) = delete;
    logger_node& operator=(const logger_node&) = delete;

    // Records until stop() or the wake guard; then takes what is left and commits it.
    void run();
    void stop();
    // The guard condition that wakes run(): register it with dds::shutdown_signals::notify.
    const dds::guard_condition& wake_guard() const;

    // A copy taken under the node's lock.
    logger_counters counters() const;
    std::string summary() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::logger
