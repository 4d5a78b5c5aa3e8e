#include "harbour/protocol/types.hpp"

#include <cmath>

namespace harbour::protocol {

std::string_view name_of(event_kind k)
{
    switch (k) {
    case event_kind::started:
        return "STARTED";
    case event_kind::docked:
        return "DOCKED";
    case event_kind::timeout:
        return "TIMEOUT";
    case event_kind::aborted:
        return "ABORTED";
    case event_kind::fault:
        return "FAULT";
    case event_kind::stopped:
        return "STOPPED";
    case event_kind::logged:
        return "LOGGED";
    }
    return "UNKNOWN";
}

namespace {
constexpr std::string_view role_names[]
    = {"plant", "commander", "wave", "logger", "client", "monitor", "nav", "trainer"};
}

std::string_view name_of(role r)
{
    const auto i = static_cast<std::size_t>(r);
    return i < std::size(role_names) ? role_names[i] : std::string_view("unknown");
}

bool role_from_name(std::string_view name, role& out)
{
    for (std::size_t i = 0; i < std::size(role_names); ++i) {
        if (role_names[i] == name) {
            out = static_cast<role>(i);
            return true;
        }
    }
    return false;
}

bool finite(const dynamics::state& s)
{
    return std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.psi) && std::isfinite(s.u)
        && std::isfinite(s.v) && std::isfinite(s.r);
}

} // namespace harbour::protocol
