#pragma once
// The state view (dds::state_view_topic_name): what a producer of ShipState also publishes for
// watchers, at most one state per vessel per period — the newest — and the last state of a run
// when the run ends. Its writer is best effort with a history of one, so it never blocks or
// queues on the producer's hot path (Cyclone's receive thread in a lockstep plant), and a
// watcher costs that path one send per period instead of one per step. Use it under the owner's
// lock.

#include "harbour/dds/messages.hpp"
#include "harbour/dds/node.hpp"

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace harbour::node {

class state_view {
public:
    using clock = std::chrono::steady_clock;
    // 40 ms: a little faster than the dashboard's 20 Hz push, so each push has a fresh state.
    explicit state_view(dds::node& n, clock::duration period = std::chrono::milliseconds(40));

    // A state just published on ShipState: sent on the view now when the vessel's last view
    // sample is at least a period old (or it starts a run: step 0), else kept as the vessel's
    // pending state, replacing an older pending one.
    void offer(const harbour_msg_ShipState& m, clock::time_point now = clock::now());
    // Sends the vessel's pending state, if any: its run has ended, and a watcher must see where.
    void flush(std::string_view vessel);

    const dds::writer<harbour_msg_ShipState>& writer() const { return writer_; }
    std::uint64_t sent() const { return sent_; }

private:
    void send(const harbour_msg_ShipState& m);

    struct vessel {
        clock::time_point sent{};
        std::optional<harbour_msg_ShipState> pending;
    };
    dds::node& n_;
    clock::duration period_;
    dds::topic<harbour_msg_ShipState> topic_;
    dds::writer<harbour_msg_ShipState> writer_;
    std::map<std::string, vessel, std::less<>> vessels_;
    std::uint64_t sent_ = 0;
};

} // namespace harbour::node
