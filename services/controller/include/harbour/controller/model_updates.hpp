#pragma once
// ModelUpdate → a model in force, off the hot path.
//
// model_loader (no DDS): a worker thread that parses and validates submitted model texts in
// order and offers each good one to the policy; a bad one is logged and counted, and the model
// in force stays. model_updates: the ModelUpdate reader (TRANSIENT_LOCAL, so a controller that
// starts after the trainer published still gets the model) feeding a model_loader with the
// updates that are for this controller's vessel and newer than what it has.
//
// "Newer": another model_id than the newest model seen, or the same model_id with a higher
// version. A file model given with --model counts as (its file name, version 0).

#include "harbour/controller/ann_policy.hpp"
#include "harbour/dds/dds.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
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

    // Queues a model text; returns at once. Thread-safe.
    void submit(std::string json_text, std::string model_id, std::uint32_t version);
    // Blocks until every submitted text was handled (tests); false on timeout.
    bool wait_idle(std::chrono::milliseconds timeout);

    const loader_counters& counters() const { return counters_; }

private:
    struct job {
        std::string text, id;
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
    // `vessel` empty: updates for every vessel are taken (one model for all). Throws dds::error.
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
    // The newest (model_id, version) seen: the initial model, or the last update queued.
    bool have_known_ = false;
    std::string known_id_;
    std::uint32_t known_version_ = 0;
    update_counters counters_;
    model_loader loader_; // last: its worker stops before the rest goes
};

} // namespace harbour::controller
