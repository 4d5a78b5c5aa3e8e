#pragma once
// Carries out what a run-protocol object asked for (protocol::actions): each sample is converted
// and written through the node's outbox to the writer of its topic, each log line goes to spdlog.
// An action for a topic this node has no writer of is a programming error (std::logic_error).

#include "harbour/dds/messages.hpp"
#include "harbour/dds/node.hpp"
#include "harbour/node/state_view.hpp"
#include "harbour/protocol/types.hpp"

namespace harbour::node {

struct outlet {
    dds::node* n = nullptr;
    const dds::writer<harbour_msg_ShipState>* state = nullptr;
    const dds::writer<harbour_msg_ShipCommand>* command = nullptr;
    const dds::writer<harbour_msg_WaveForce>* wave = nullptr;
    const dds::writer<harbour_msg_RunEvent>* event = nullptr;
    const dds::writer<harbour_msg_RunControl>* control = nullptr;
    const dds::writer<harbour_msg_DockingGoal>* goal = nullptr;
    // When set, every ShipState also goes to the watchers' view, and a run's end sends its last
    // state there.
    state_view* view = nullptr;

    // Under the node's lock.
    void publish(const protocol::actions& a) const;
    // publish(a) and clear it, when it holds anything: what every adapter does after feeding a
    // protocol object.
    void flush(protocol::actions& a) const
    {
        if (!a.empty()) {
            publish(a);
            a.clear();
        }
    }
};

// Logs one protocol line through spdlog at its level.
void log(const protocol::log_line& l);

} // namespace harbour::node
