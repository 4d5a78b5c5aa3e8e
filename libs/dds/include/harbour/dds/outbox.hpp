#pragma once
// Ordered, never-blocking writes for code on Cyclone's receive thread (data-available
// callbacks). write() sends at once when it can; when a writer's history is full (try_write
// false) or earlier samples are still queued, the sample is queued instead, so samples leave in
// the order they were written, across writers. The owner's loop thread then calls drain(), which
// sends the queue, waiting for acknowledgements between attempts with the owner's lock released
// (so the callbacks keep running). Not thread-safe by itself: use it under the owner's mutex.

#include "harbour/dds/error.hpp"
#include "harbour/dds/topic.hpp"

#include <dds/dds.h>

#include <chrono>
#include <deque>
#include <functional>
#include <mutex>
#include <string>

namespace harbour::dds {

class outbox {
public:
    // Sends `sample` now if nothing is queued and the writer accepts it; else queues a copy.
    // Returns true if it was sent now, false if queued (then make the loop thread drain()).
    template <class T> bool write(const writer<T>& w, const T& sample)
    {
        if (queue_.empty() && w.try_write(sample)) {
            return true;
        }
        const dds_entity_t h = w.handle();
        queue_.push_back(entry{[&w, sample] { return w.try_write(sample); }, h});
        ++deferred_;
        return false;
    }

    bool empty() const { return queue_.empty(); }
    std::size_t size() const { return queue_.size(); }
    // How many samples had to be queued since construction.
    std::uint64_t deferred() const { return deferred_; }

    // Sends what is queued, in order, for at most about `max_wait`: when the front sample cannot
    // go, waits for acknowledgements with `lock` (the owner's, held on entry and on return)
    // released, then tries again. Returns true when the queue is empty. A reader that stopped
    // acknowledging keeps the queue full: the caller goes on with its loop (events, timers) and
    // drains again later — nothing is dropped.
    bool drain(std::unique_lock<std::mutex>& lock,
        std::chrono::nanoseconds max_wait = std::chrono::milliseconds(20))
    {
        const auto until = std::chrono::steady_clock::now() + max_wait;
        while (!queue_.empty()) {
            if (queue_.front().send()) {
                // Write batching (if on) holds samples until flushed: these waited long enough.
                (void)dds_write_flush(queue_.front().writer);
                queue_.pop_front();
                continue;
            }
            const auto now = std::chrono::steady_clock::now();
            if (now >= until) {
                return false;
            }
            const dds_entity_t w = queue_.front().writer;
            lock.unlock();
            // Returns when everything written is acknowledged, or at `until`; either way try
            // again.
            (void)dds_wait_for_acks(
                w, std::chrono::duration_cast<std::chrono::nanoseconds>(until - now).count());
            lock.lock();
        }
        return true;
    }

private:
    struct entry {
        std::function<bool()> send;
        dds_entity_t writer;
    };
    std::deque<entry> queue_;
    std::uint64_t deferred_ = 0;
};

} // namespace harbour::dds
