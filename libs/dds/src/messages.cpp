#include "harbour/dds/messages.hpp"

namespace harbour::dds {

const char* event_kind_name(harbour_msg_EventKind k)
{
    switch (k) {
    case harbour_msg_EVENT_STARTED:
        return "STARTED";
    case harbour_msg_EVENT_DOCKED:
        return "DOCKED";
    case harbour_msg_EVENT_TIMEOUT:
        return "TIMEOUT";
    case harbour_msg_EVENT_ABORTED:
        return "ABORTED";
    case harbour_msg_EVENT_FAULT:
        return "FAULT";
    case harbour_msg_EVENT_STOPPED:
        return "STOPPED";
    case harbour_msg_EVENT_LOGGED:
        return "LOGGED";
    }
    return "UNKNOWN";
}

} // namespace harbour::dds
