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
    for (const auto& act : a.list()) {
        std::visit(
            [&](const auto& x) {
                using T = std::decay_t<decltype(x)>;
                if constexpr (std::is_same_v<T, protocol::log_line>) {
                    log(x);
                } else if constexpr (std::is_same_v<T, protocol::state_sample>) {
                    harbour_msg_ShipState m;
                    to_wire(x, m);
                    n->send(need(state, "ShipState"), m);
                } else if constexpr (std::is_same_v<T, protocol::command_sample>) {
                    harbour_msg_ShipCommand m;
                    to_wire(x, m);
                    n->send(need(command, "ShipCommand"), m);
                } else if constexpr (std::is_same_v<T, protocol::wave_sample>) {
                    harbour_msg_WaveForce m;
                    to_wire(x, m);
                    n->send(need(wave, "WaveForce"), m);
                } else if constexpr (std::is_same_v<T, protocol::run_event>) {
                    harbour_msg_RunEvent m;
                    to_wire(x, m);
                    n->send(need(event, "RunEvent"), m);
                } else if constexpr (std::is_same_v<T, protocol::run_control>) {
                    harbour_msg_RunControl m;
                    to_wire(x, m);
                    n->send(need(control, "RunControl"), m);
                } else if constexpr (std::is_same_v<T, protocol::goal_sample>) {
                    harbour_msg_DockingGoal m;
                    to_wire(x, m);
                    n->send(need(goal, "DockingGoal"), m);
                }
            },
            act);
    }
}

} // namespace harbour::node
