#pragma once
// The one node loop every harbour process runs (after Cyclone's examples/roundtrip/pong.c): a
// participant, one waitset with the conditions of the node's readers and a guard condition, an
// outbox for writes that must never block, and one mutex under which every handler runs — on the
// loop thread after a waitset wake, or on Cyclone's receive thread for the fast path (on_data).
// Plant, pilot, controller, wave provider, logger and the CLI's run client are thin adapters on
// it: they convert samples to the run protocol's types (libs/protocol) and back.
//
// Lifecycle: construct; register handlers (on_trigger, on_status, on_data, on_timer) and make
// readers and writers on participant(); run() until stop(), the wake guard triggered by a shutdown
// signal (see shutdown_signals), or a handler's exception, which run() rethrows as it was thrown
// (typed: dds::error, common::input_error, ...). The destructor deletes the participant first,
// which waits for a receive-thread handler that is running: none runs while members go away.
//
// Threads: handlers and timers never run concurrently with each other. Read node state that
// handlers change under lock() or from atomics.

#include "harbour/dds/entity.hpp"
#include "harbour/dds/outbox.hpp"
#include "harbour/dds/topic.hpp"
#include "harbour/dds/waitset.hpp"

#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

namespace harbour::dds {

class node {
public:
    using clock = std::chrono::steady_clock;

    // Creates the participant. The network configuration is `config` (as CYCLONEDDS_URI would
    // hold it: "file://…" or XML) when given, else Cyclone's own lookup (CYCLONEDDS_URI). Throws
    // dds::error.
    explicit node(dds_domainid_t domain, const std::string& config = {});
    ~node();
    node(const node&) = delete;
    node& operator=(const node&) = delete;

    const participant& pp() const { return pp_; }
    // Deletes the participant and with it every entity made on it, waiting for a receive-thread
    // handler that is running. Owners call it first in their destructor, before the state their
    // handlers use goes away. Idempotent.
    void close() noexcept { pp_.reset(); }
    dds_domainid_t domain() const { return pp_.domain(); }

    // Calls fn on the loop thread, under the lock, whenever `condition` (a read condition or a
    // guard) triggers; fn must take what made it trigger. Before run() only.
    void on_trigger(const entity& condition, std::function<void()> fn);
    // Adds `mask` (DDS_*_STATUS) to the entity's status mask and calls fn on the loop thread,
    // under the lock, whenever one of its statuses changes; fn must read the status it watches
    // (reading resets it). Several handlers may watch one entity. Before run() only.
    void on_status(const entity& e, std::uint32_t mask, std::function<void()> fn)
    {
        on_status(e.handle(), mask, std::move(fn));
    }
    void on_status(dds_entity_t e, std::uint32_t mask, std::function<void()> fn);
    // The fast path: fn runs on Cyclone's receive thread, under the lock, as data arrives (no
    // hop to the loop thread). fn must take the samples and must not block. Before run() only.
    template <class T> void on_data(reader<T>& r, std::function<void()> fn)
    {
        r.on_data_available([this, f = std::move(fn)] { guarded(f); });
    }
    // Liveliness changes of the reader's matched writers, one writer at a time, on Cyclone's
    // thread under the lock.
    template <class T>
    void on_liveliness(reader<T>& r, std::function<void(const dds_liveliness_changed_status_t&)> fn)
    {
        r.on_liveliness_changed(
            [this, f = std::move(fn)](
                const dds_liveliness_changed_status_t& st) { guarded([&] { f(st); }); });
    }
    // A timer: after every wake the loop calls fire(now) under the lock, then waits at most until
    // next() (nullopt: no deadline). Several timers may be registered. Before run() only.
    void on_timer(std::function<void(clock::time_point)> fire,
        std::function<std::optional<clock::time_point>()> next);
    // Keeps `condition` out of the waitset until `until`: a consumer that takes in batches (the
    // logger) lets samples gather instead of waking at every one. Under the lock.
    void pause(const entity& condition, clock::time_point until);

    // Writes through the outbox: never blocks, keeps the order across writers. Under the lock
    // (any thread). A sample that could not go at once wakes the loop, which sends it.
    template <class T> void send(const writer<T>& w, const T& sample)
    {
        send_unflushed(w, sample);
        flush(w);
    }
    // The same without handing the sample to the network yet, for a burst of samples: with
    // Cyclone's write batching on (Internal/WriteBatch) the samples of one writer then leave in
    // as few datagrams as fit, once flush() is called. Without batching it is send().
    template <class T> void send_unflushed(const writer<T>& w, const T& sample)
    {
        if (!out_.write(w, sample)) {
            guard_.trigger();
        }
    }
    // Sends what write batching holds back for `w` (dds_write_flush); cheap when nothing is.
    void flush(const entity& w) const { (void)dds_write_flush(w.handle()); }
    // Samples are waiting in the outbox (a matched reader is not acknowledging).
    bool output_blocked() const { return !out_.empty(); }
    // Sends what the outbox holds, for at most about `max_wait` (after run() returned: what a
    // node publishes on its way out). `lock` must hold lock(). True when all went.
    bool drain(std::unique_lock<std::mutex>& lock, std::chrono::nanoseconds max_wait)
    {
        return out_.drain(lock, max_wait);
    }
    std::uint64_t deferred_writes() const { return out_.deferred(); }

    // Runs the loop. Throws what a handler threw (after the loop stopped).
    void run() { (void)run_until({}, std::nullopt); }
    // Runs the loop until done() (checked under the lock after every wake; empty: never) holds
    // — true —, or `deadline` passes, stop() is called or a shutdown signal arrives — false.
    // Throws what a handler threw. May be called again after it returned.
    bool run_until(const std::function<bool()>& done, std::optional<clock::time_point> deadline);
    // Asks run() to return; any thread.
    void stop();
    // Wakes the loop (timers are re-evaluated); any thread.
    void wake() const { guard_.trigger(); }
    bool stopping() const { return stop_requested_.load(std::memory_order_relaxed); }
    // Register with dds::shutdown_signals::notify so that a signal wakes the loop.
    const guard_condition& wake_guard() const { return guard_; }

    std::unique_lock<std::mutex> lock() { return std::unique_lock<std::mutex>(mutex_); }
    // Runs f under the lock, keeping the first exception for run() (for callbacks on other
    // threads than the loop's, e.g. a process-exit watcher).
    template <class F> void guarded(F&& f)
    {
        std::lock_guard l(mutex_);
        try {
            f();
        } catch (...) {
            if (!error_) {
                error_ = std::current_exception();
            }
            guard_.trigger();
        }
    }

private:
    struct watched {
        dds_entity_t entity;
        dds_attach_t token;
        std::vector<std::function<void()>> handlers;
        bool attached = true;
        std::optional<clock::time_point> resume_at;
        std::uint32_t status_mask = 0; // what on_status asked for
    };
    struct timer {
        std::function<void(clock::time_point)> fire;
        std::function<std::optional<clock::time_point>()> next;
    };
    watched& watch(dds_entity_t e);
    std::optional<clock::time_point> next_deadline() const;
    void resume_paused(clock::time_point now);

    static participant make_participant(
        dds_domainid_t domain, const std::string& config, std::optional<class domain>& keep);
    std::optional<class domain> domain_; // before pp_: deleted after it
    participant pp_;
    guard_condition guard_;
    waitset ws_;
    std::vector<watched> watched_;
    std::vector<timer> timers_;
    std::mutex mutex_;
    outbox out_;
    std::exception_ptr error_;
    std::atomic<bool> stop_requested_{false};
};

} // namespace harbour::dds
