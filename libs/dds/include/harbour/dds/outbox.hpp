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

    // Sends everything queued, in order. `lock` (the owner's, held on entry and on return) is
    // released while waiting for acknowledgements. Throws dds::error (DDS_RETCODE_TIMEOUT) if a
    // sample could not be sent for `give_up_after` — a matched reader stopped acknowledging.
    void drain(std::unique_lock<std::mutex>& lock,
        std::chrono::nanoseconds give_up_after = std::chrono::seconds(10))
    {
        const auto start = std::chrono::steady_clock::now();
        while (!queue_.empty()) {
            if (queue_.front().send()) {
                queue_.pop_front();
                continue;
            }
            if (std::chrono::steady_clock::now() - start > give_up_after) {
                throw error("dds_write", DDS_RETCODE_TIMEOUT,
                    "a matched reader did not acknowledge for "
                        + std::to_string(
                            std::chrono::duration_cast<std::chrono::seconds>(give_up_after).count())
                        + " s");
            }
            const dds_entity_t w = queue_.front().writer;
            lock.unlock();
            // Waits until everything written is acknowledged (or 50 ms); a timeout just means
            // "try again".
            (void)dds_wait_for_acks(w, DDS_MSECS(50));
            lock.lock();
        }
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
