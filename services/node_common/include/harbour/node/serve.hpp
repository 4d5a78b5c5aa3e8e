#pragma once
// The tail every harbour service's main shares: install the shutdown signals, build the node,
// let a signal wake its loop, run it, and say why it returned.

#include "harbour/dds/signals.hpp"

#include <spdlog/spdlog.h>

#include <utility>

namespace harbour::node {

// Installs SIGINT/SIGTERM handling (before the node exists, so no DDS thread misses it), builds
// the node with make() — which returns it by value: the node need not be movable — registers its
// wake_guard(), runs it until it returns, and logs a clean shutdown if a signal ended it.
// Returns 0; exceptions from make() or run() propagate (guarded_main maps them to exit codes),
// with the guard forgotten first.
template <class Make> int serve(Make&& make)
{
    dds::shutdown_signals signals;
    auto node = std::forward<Make>(make)();
    struct registration {
        dds::shutdown_signals& s;
        const dds::guard_condition& g;
        registration(dds::shutdown_signals& signals_, const dds::guard_condition& guard)
            : s(signals_)
            , g(guard)
        {
            s.notify(g);
        }
        ~registration() { s.forget(g); }
        registration(const registration&) = delete;
        registration& operator=(const registration&) = delete;
    } reg(signals, node.wake_guard());
    node.run();
    if (dds::shutdown_signals::requested()) {
        spdlog::info("signal {}: clean shutdown", dds::shutdown_signals::signal_number());
    }
    return 0;
}

} // namespace harbour::node
