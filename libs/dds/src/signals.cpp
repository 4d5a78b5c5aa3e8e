#include "harbour/dds/signals.hpp"

#include <algorithm>

namespace harbour::dds {

shutdown_signals::shutdown_signals()
{
    common::shutdown_signals::notify(this, [this] { trigger_all(); });
}

shutdown_signals::~shutdown_signals()
{
    // Before our members go: forget() waits for a running callback, and none runs after it.
    common::shutdown_signals::forget(this);
}

void shutdown_signals::trigger_all()
{
    std::lock_guard lock(mutex_);
    for (dds_entity_t g : guards_) {
        // A guard deleted meanwhile just fails; nothing to do about it here.
        (void)dds_set_guardcondition(g, true);
    }
}

void shutdown_signals::notify(const guard_condition& g)
{
    std::lock_guard lock(mutex_);
    guards_.push_back(g.handle());
    if (requested()) {
        (void)dds_set_guardcondition(g.handle(), true);
    }
}

void shutdown_signals::forget(const guard_condition& g)
{
    std::lock_guard lock(mutex_);
    guards_.erase(std::remove(guards_.begin(), guards_.end(), g.handle()), guards_.end());
}

} // namespace harbour::dds
