#pragma once
// ModelUpdate → a model in force, off the hot path.
//
// model_loader (no DDS): a worker thread that parses and validates submitted model texts in
// order and offers each good one to the policy, for the vessel id it came with; a bad one is
// logged and counted, and the model in force stays. model_updates: the ModelUpdate reader
// (TRANSIENT_LOCAL, KEEP_LAST 1 per vessel id, so a controller that starts after the trainer
// published still gets the models) feeding a model_loader with the updates it takes, when newer
// than what it has for that vessel id.
//
// Which updates: vessel_id "" is the default model (every vessel without one of its own). A
// controller serving every vessel takes every update, as the model of its vessel id; one serving
// vessel V takes V's and the default (V's own wins when it answers V) and counts the rest as
// "other vessel".
//
// "Newer", per vessel id: another model_id than the newest model seen for that id, or the same
// model_id with a higher version. A file model counts as (its file name, version 0): --model FILE
// for the default, --model ID=FILE for vessel ID.

#include "harbour/controller/ann_policy.hpp"
#include "harbour/dds/dds.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace harbour::controller {

struct loader_counters {
    std::atomic<std::uint64_t> accepted{0};
    std::atomic<std::uint64_t> rejected{0};
};

class model_loader {
public:
    explicit model_loader(ann_policy& policy);
    // Finishes the model being parsed, drops the rest, joins the worker.
    ~model_loader();
    model_loader(const model_loader&) = delete;
    model_loader& operator=(const model_loader&) = delete;

    // Queues a model text for `vessel` ("" the default model); returns at once. Thread-safe.
    void submit(std::string json_text, std::string model_id, std::uint32_t version,
        std::string vessel = {});
    // Blocks until every submitted text was handled (tests); false on timeout.
    bool wait_idle(std::chrono::milliseconds timeout);

    const loader_counters& counters() const { return counters_; }

private:
    struct job {
        std::string text, id, vessel;
        std::uint32_t version = 0;
    };
    void work();

    ann_policy& policy_;
    std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<job> jobs_;
    bool busy_ = false;
    bool stop_ = false;
    loader_counters counters_;
    std::thread worker_;
};

struct update_counters {
    std::atomic<std::uint64_t> received{0};
    std::atomic<std::uint64_t> other_vessel{0}; // for a vessel this controller does not serve
    std::atomic<std::uint64_t> not_newer{0}; // same model_id, version not higher
};

class model_updates {
public:
    // `vessel` empty: updates for every vessel id are taken, a model per id; else V's and the
    // default's. Throws dds::error.
    model_updates(const dds::participant& pp, std::string vessel, ann_policy& policy);

    // Attach this to the commander's loop (commander_node::attach) with on_trigger.
    const dds::entity& condition() const { return condition_; }
    // Takes the arrived updates and queues the newer ones. Not thread-safe (loop thread).
    void on_trigger();

    const update_counters& counters() const { return counters_; }
    const loader_counters& loader() const { return loader_.counters(); }
    std::string summary() const;

private:
    std::string vessel_;
    ann_policy& policy_;
    dds::topic<harbour_msg_ModelUpdate> topic_;
    dds::reader<harbour_msg_ModelUpdate> reader_;
    dds::read_condition condition_;
    // The newest (model_id, version) seen per vessel id ("" the default): the models at start,
    // or the last update queued.
    struct known_model {
        std::string id;
        std::uint32_t version = 0;
    };
    std::map<std::string, known_model, std::less<>> known_;
    update_counters counters_;
    model_loader loader_; // last: its worker stops before the rest goes
};

} // namespace harbour::controller
