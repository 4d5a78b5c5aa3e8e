#pragma once
// A producer that outpaces the logger, and the check of what the logger stored from it
// (bench/logger/flood.cpp, tests/integration/logger/logger_sigkill_test.cpp).
//
// The producer publishes what the run client, the plant and the pilot of a lockstep campaign of
// K vessels publish, with their QoS profiles (libs/dds qos.hpp), but without waiting for any
// answer: per run and vessel a DockingGoal and a RunControl START (latched_record, as the run
// client), a RunEvent STARTED, states 0..L (state_stream_nonblocking, as the plant), commands
// 0..L-1 (as the pilot) and a terminal RunEvent TIMEOUT at step L from "plant"
// (events_nonblocking, as the plant), so the logger judges every run complete once it holds it
// whole. Step by step: every vessel's state, then every vessel's command. A write that the history
// refuses (the logger has not acknowledged enough) waits for acknowledgements and is tried again:
// the producer goes exactly as fast as the logger's readers take the samples.
//
// Every sample's contents are a function of its key (vessel, run, step) alone, so what is stored
// can be checked row by row without keeping what was sent.

#include "harbour/dds/dds.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace harbour::flood {

// The i-th vessel of a flood (1-based): "flood1", "flood2", ...
std::string vessel_name(int index);

// The samples of step `step` of run `run` of vessel `vessel` (1-based index): a boat turning
// slowly towards a berth, sim time 0.1 s per step, every value finite and never -0.0 (SQLite
// would store it as 0).
harbour_msg_ShipState state_sample(int vessel, std::uint32_t run, std::int64_t step);
harbour_msg_ShipCommand command_sample(int vessel, std::uint32_t run, std::int64_t step);

// The network configuration of a campaign's processes (services/harbour cosim_session.cpp) over
// `base` (what CYCLONEDDS_URI holds): a long lease, a short writer linger and, with several
// vessels, write batching, so a step's burst of states (or commands) of every vessel is one
// datagram.
std::string campaign_dds_config(const std::string& base, int vessels);

struct plan {
    int vessels = 8;
    std::uint32_t first_run = 1; // run ids first_run, first_run + 1, ... for every vessel
    int runs = 8; // per vessel; 0: no end, until producer::stop()
    std::int64_t last_step = 2000; // L: states 0..L, commands 0..L-1, TIMEOUT at L
};

// One run of one vessel, as far as the producer got.
struct run_sent {
    std::uint32_t run_id = 0;
    std::int64_t states = 0; // states 0..states-1 were written
    std::int64_t commands = 0; // commands 0..commands-1 were written
    bool ended = false; // its TIMEOUT was written
};

// What a producer wrote, per vessel in the order written (one ShipState and one ShipCommand
// writer: the logger receives each stream in this order).
struct ledger {
    flood::plan plan;
    std::vector<std::vector<run_sent>> vessels; // [vessel - 1]
    std::int64_t states = 0, commands = 0;
    // Writes the reliable history refused at first (too much unacknowledged): each then waited
    // for acknowledgements and went again.
    std::int64_t refused = 0;
    double waited_s = 0; // wall time those writes spent waiting
    std::int64_t samples() const { return states + commands; }
};

class producer {
public:
    // Creates the participant, the writers and the LOGGED reader. The network configuration is
    // `dds_config` (as CYCLONEDDS_URI would hold it) when given, else CYCLONEDDS_URI; with
    // Internal/WriteBatch on, each burst of a step leaves in one datagram, as a campaign of
    // several vessels sends it. Throws dds::error.
    producer(dds_domainid_t domain, flood::plan plan, const std::string& dds_config = {});
    ~producer();
    producer(const producer&) = delete;
    producer& operator=(const producer&) = delete;

    // True once a reader (the logger) is matched on every writer and the logger's RunEvent
    // writer on our reader; false after `timeout`.
    bool wait_for_logger(std::chrono::milliseconds timeout) const;
    // Writes the plan; returns when it is written or stop() was called. One thread at a time.
    void run();
    // Makes run() return soon (at its next write); any thread.
    void stop() { stop_.store(true); }
    // What was written so far (a copy; any thread).
    ledger sent() const;
    // How many states and commands were written so far (any thread; cheaper than sent()).
    std::int64_t samples_written() const;
    // The logger's verdicts received so far (RunEvent LOGGED): (vessel, run) → complete.
    std::map<std::pair<std::string, std::uint32_t>, bool> verdicts();
    // Waits until `n` verdicts have arrived; false after `timeout`.
    bool wait_for_verdicts(std::size_t n, std::chrono::milliseconds timeout);

private:
    struct impl;
    std::unique_ptr<impl> impl_;
    std::atomic<bool> stop_{false};
};

// What the log holds of the runs in some ledgers, against what they say was sent.
struct check_report {
    std::string integrity; // PRAGMA integrity_check
    std::int64_t states = 0, commands = 0; // rows found for the ledgers' runs
    std::int64_t bad_rows = 0; // rows whose contents are not what was sent for their key
    // Per (vessel, run) of the ledgers: states and commands stored.
    std::map<std::pair<std::string, std::uint32_t>, std::pair<std::int64_t, std::int64_t>> found;
    std::vector<std::string> problems; // the first few, one line each
    bool ok() const { return integrity == "ok" && problems.empty(); }
};

// Checks `db` (read-only) against `sent`, one ledger per producer that wrote to it, with
// distinct run ids. The logger's guarantee: every stored row is exactly what was sent for its
// key; per vessel and stream, the rows stored are a prefix of what was written (in write
// order, over the ledger's runs: no hole anywhere, only a missing tail); no row of another
// vessel or run; and each run's runs.steps / runs.gaps describe its committed rows (gaps 0).
// Throws logstore::bad_database when the file cannot be read.
check_report check_log(const std::string& db, const std::vector<ledger>& sent);

} // namespace harbour::flood
