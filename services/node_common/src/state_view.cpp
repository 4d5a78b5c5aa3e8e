#include "harbour/node/state_view.hpp"

#include "harbour/dds/qos.hpp"

namespace harbour::node {

state_view::state_view(dds::node& n, clock::duration period)
    : n_(n)
    , period_(period)
    , topic_(n.pp(), dds::state_view_topic_name)
    , writer_(n.pp(), topic_, dds::qos::monitor(1))
{
}

void state_view::offer(const harbour_msg_ShipState& m, clock::time_point now)
{
    const std::string_view id = dds::get_string(m.vessel_id);
    auto it = vessels_.find(id);
    if (it == vessels_.end()) {
        it = vessels_.emplace(std::string(id), vessel{}).first;
    }
    auto& v = it->second;
    if (m.step == 0 || now - v.sent >= period_) {
        v.pending.reset();
        v.sent = now;
        send(m);
    } else {
        v.pending = m;
    }
}

void state_view::flush(std::string_view vessel_id)
{
    const auto it = vessels_.find(vessel_id);
    if (it == vessels_.end() || !it->second.pending) {
        return;
    }
    const auto now = clock::now();
    it->second.sent = now;
    send(*it->second.pending);
    it->second.pending.reset();
}

void state_view::send(const harbour_msg_ShipState& m)
{
    // Best effort, history 1: a write never waits; a watcher that is slow misses views.
    n_.send(writer_, m);
    ++sent_;
}

} // namespace harbour::node
