#pragma once
// The harbour topics (idl/harbour.idl), named once: for every generated type its descriptor, its
// topic name on the wire and whether it is plain (no pointers). Include this, not "harbour.h",
// in DDS-facing code; the C types should not travel further than a service's DDS edge.

#include "harbour.h"
#include "harbour/dds/topic.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace harbour::dds {

#define HARBOUR_DDS_TOPIC(type, topic_name, is_plain)                                              \
    template <> struct topic_traits<type> {                                                        \
        static const dds_topic_descriptor_t* descriptor() { return &type##_desc; }                 \
        static constexpr const char* name = topic_name;                                            \
        static constexpr bool plain = is_plain;                                                    \
    }

HARBOUR_DDS_TOPIC(harbour_msg_ShipState, "harbour_ShipState", true);
HARBOUR_DDS_TOPIC(harbour_msg_ShipCommand, "harbour_ShipCommand", true);
HARBOUR_DDS_TOPIC(harbour_msg_WaveForce, "harbour_WaveForce", true);
HARBOUR_DDS_TOPIC(harbour_msg_RunControl, "harbour_RunControl", true);
HARBOUR_DDS_TOPIC(harbour_msg_DockingGoal, "harbour_DockingGoal", true);
HARBOUR_DDS_TOPIC(harbour_msg_RunEvent, "harbour_RunEvent", true);
// model_json is an unbounded string (a pointer): read it with reader::take_each.
HARBOUR_DDS_TOPIC(harbour_msg_ModelUpdate, "harbour_ModelUpdate", false);
// matches is a sequence (a pointer): read it with reader::take_each.
HARBOUR_DDS_TOPIC(harbour_msg_Presence, "harbour_Presence", false);

#undef HARBOUR_DDS_TOPIC

// The simulated boat's true state when the plant feeds a simulated receiver instead of
// publishing ShipState itself (docs/navigation.md): the ShipState type on a topic of its own, so
// that commanders never see it and the logger keeps it beside the feed's states.
inline constexpr const char* truth_topic_name = "harbour_ShipStateTruth";

// What a commander in shadow would command (docs/dashboard.md): the ShipCommand type on a topic
// of its own, so that the plant never obeys it; the dashboard shows it beside the person's
// command, and relays it as the real one when that commander is handed the boat.
inline constexpr const char* shadow_command_topic_name = "harbour_ShipCommandShadow";

// A low-rate copy of ShipState for people watching (the dashboard): the ShipState type on a topic
// of its own, at most one state per vessel per view period plus the last state of each run
// (node::state_view). A watcher reading ShipState itself would be sent every lockstep step,
// thousands a second, each one more send on the lockstep's critical path.
inline constexpr const char* state_view_topic_name = "harbour_ShipStateView";

// Copies s into a bounded IDL string field (char[N]). Throws std::length_error if it does not
// fit (N−1 characters), rather than truncating a key silently.
template <std::size_t N> void set_string(char (&field)[N], std::string_view s)
{
    if (s.size() >= N) {
        // Appended piece by piece: g++ 12 at -O3 warns (-Wrestrict, falsely) on "'" + string.
        std::string what(1, '\'');
        what.append(s).append("' is longer than ").append(std::to_string(N - 1));
        throw std::length_error(what.append(" characters"));
    }
    s.copy(field, s.size());
    field[s.size()] = '\0';
}

// Copies s into a bounded field, cutting it to fit (human-readable reasons, not keys).
template <std::size_t N> void set_string_truncated(char (&field)[N], std::string_view s)
{
    const std::size_t n = s.size() < N ? s.size() : N - 1;
    s.copy(field, n);
    field[n] = '\0';
}

// Reads a bounded IDL string field (always NUL-terminated by Cyclone on receive).
template <std::size_t N> std::string_view get_string(const char (&field)[N])
{
    std::size_t n = 0;
    while (n < N && field[n] != '\0') {
        ++n;
    }
    return {field, n};
}

// Names for logs and the log database.
const char* event_kind_name(harbour_msg_EventKind k);

} // namespace harbour::dds
