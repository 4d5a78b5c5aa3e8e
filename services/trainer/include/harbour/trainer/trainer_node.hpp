#pragma once
// harbour-trainer's node: the ANN trainer as a process of the system. It listens to the run
// protocol's RunEvents; after every `every_runs` runs the logger confirmed complete (LOGGED
// complete) it retrains on every labelled sample of the log (retrain.hpp) on a worker thread, so
// that its loop and Presence stay live while it trains. Each model it makes is written to
// out_dir as MODEL_ID.vN.json (whole or not at all) and recorded in the log's models table
// (logstore::model_registry); a better one than the last published is sent as a ModelUpdate
// (latched: a controller that starts later still gets it) that running controllers swap in
// between two steps. Runs a controller flies with one of its models in force count as that
// model's closed-loop score (flown, docked).
//
// A trainer killed mid-training leaves nothing of that training: no file, no row, no update;
// controllers keep the model in force. Restarted, it offers the last published model again
// (the same id and version: a controller that has it ignores it) and numbers on from the table.

#include "harbour/dds/dds.hpp"
#include "harbour/trainer/retrain.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace harbour::trainer {

struct trainer_options {
    dds_domainid_t domain = 0;
    std::string dds_config; // empty: CYCLONEDDS_URI
    std::string name = "trainer";
    std::string vessel; // whom its ModelUpdates are for ("": every vessel without its own)
    std::string model_id = "trainer";
    std::string out_dir; // where model files go (created if missing)
    retrain_request request;
    int every_runs = 0; // retrain after this many runs logged complete; 0: not by count
    bool train_at_start = false; // one training at once, on what the log holds
    // Whose runs are a model's closed-loop score: the controller of this name.
    std::string controller = "controller";
};

struct trainer_counters {
    std::uint64_t events = 0;
    std::uint64_t runs_logged = 0; // LOGGED complete
    std::uint64_t trainings = 0; // finished, good or not
    std::uint64_t failed = 0; // threw (no data yet, diverged, ...)
    std::uint64_t published = 0; // new models sent (not the last one offered again at start)
    std::uint64_t kept = 0; // not better: recorded, not sent
    std::uint64_t flights = 0; // runs counted to one of its models
};

class trainer_node {
public:
    // Opens the log's models table (logstore::bad_database if the log is missing), creates the
    // participant. Throws dds::error, common::input_error.
    explicit trainer_node(trainer_options options);
    ~trainer_node();
    trainer_node(const trainer_node&) = delete;
    trainer_node& operator=(const trainer_node&) = delete;

    // Until stop() or a shutdown signal; a training under way is abandoned (nothing kept).
    void run();
    void stop();
    const dds::guard_condition& wake_guard() const;
    trainer_counters counters() const;
    std::string summary() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::trainer
