#include "harbour/node/outlet.hpp"

#include "harbour/node/convert.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>
#include <variant>

namespace harbour::node {

void log(const protocol::log_line& l)
{
    switch (l.level) {
    case protocol::log_level::debug:
        spdlog::debug("{}", l.text);
        return;
    case protocol::log_level::info:
        spdlog::info("{}", l.text);
        return;
    case protocol::log_level::warn:
        spdlog::warn("{}", l.text);
        return;
    case protocol::log_level::error:
        spdlog::error("{}", l.text);
        return;
    }
}

namespace {
template <class W> const W& need(const W* w, const char* topic)
{
    if (w == nullptr) {
        throw std::logic_error(std::string("outlet: no ") + topic + " writer");
    }
    return *w;
}
} // namespace

void outlet::publish(const protocol::actions& a) const
{
    // The samples of one call leave together: each writer is flushed once, at the end (with
    // write batching on, several vessels' states go out in one datagram per reader).
    bool used[6] = {false, false, false, false, false, false};
    bool ended = false; // a run ended: the view gets the last states once all are written
    for (const auto& act : a.list()) {
        std::visit(
            [&](const auto& x) {
                using T = std::decay_t<decltype(x)>;
                if constexpr (std::is_same_v<T, protocol::log_line>) {
                    log(x);
                } else if constexpr (std::is_same_v<T, protocol::state_sample>) {
                    harbour_msg_ShipState m;
                    to_wire(x, m);
                    n->send_unflushed(need(state, "ShipState"), m);
                    used[0] = true;
                    if (view != nullptr) {
                        view->offer(m);
                    }
                } else if constexpr (std::is_same_v<T, protocol::command_sample>) {
                    harbour_msg_ShipCommand m;
                    to_wire(x, m);
                    n->send_unflushed(need(command, "ShipCommand"), m);
                    used[1] = true;
                } else if constexpr (std::is_same_v<T, protocol::wave_sample>) {
                    harbour_msg_WaveForce m;
                    to_wire(x, m);
                    n->send_unflushed(need(wave, "WaveForce"), m);
                    used[2] = true;
                } else if constexpr (std::is_same_v<T, protocol::run_event>) {
                    harbour_msg_RunEvent m;
                    to_wire(x, m);
                    n->send_unflushed(need(event, "RunEvent"), m);
                    used[3] = true;
                    if (x.kind != protocol::event_kind::started
                        && x.kind != protocol::event_kind::logged) {
                        ended = true;
                    }
                } else if constexpr (std::is_same_v<T, protocol::run_control>) {
                    harbour_msg_RunControl m;
                    to_wire(x, m);
                    n->send_unflushed(need(control, "RunControl"), m);
                    used[4] = true;
                } else if constexpr (std::is_same_v<T, protocol::goal_sample>) {
                    harbour_msg_DockingGoal m;
                    to_wire(x, m);
                    n->send_unflushed(need(goal, "DockingGoal"), m);
                    used[5] = true;
                }
            },
            act);
    }
    if (ended && view != nullptr) {
        for (const auto& act : a.list()) {
            if (const auto* e = std::get_if<protocol::run_event>(&act)) {
                view->flush(e->vessel);
            }
        }
    }
    const dds::entity* writers[6] = {state, command, wave, event, control, goal};
    for (int i = 0; i < 6; ++i) {
        if (used[i]) {
            n->flush(*writers[i]);
        }
    }
}

} // namespace harbour::node
