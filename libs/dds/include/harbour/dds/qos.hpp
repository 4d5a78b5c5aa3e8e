#pragma once
// QoS, named once. Every harbour topic uses one of the three profiles in namespace qos below, on
// both the writer and the reader side, so that no two processes can disagree on them
// (docs/dds.md). qos_profile is a small owning wrapper with chainable setters for the rare case
// (tests, benchmarks) that needs something else.

#include <dds/dds.h>

#include <chrono>
#include <cstdint>

namespace harbour::dds {

class qos_profile {
public:
    qos_profile(); // Cyclone's defaults (nothing set)
    qos_profile(const qos_profile& o);
    qos_profile& operator=(const qos_profile& o);
    qos_profile(qos_profile&& o) noexcept
        : q_(o.q_)
    {
        o.q_ = nullptr;
    }
    qos_profile& operator=(qos_profile&& o) noexcept;
    ~qos_profile();

    const dds_qos_t* get() const { return q_; }

    // max_blocking: how long a write may block on a full reliable history before failing.
    qos_profile& reliable(std::chrono::nanoseconds max_blocking = std::chrono::seconds(10));
    qos_profile& best_effort();
    qos_profile& keep_all();
    qos_profile& keep_last(std::int32_t depth);
    qos_profile& volatile_durability();
    // Late joiners get the last `depth_per_instance` samples of every instance (the writer keeps
    // them; Cyclone's transient-local retention is the durability-service history).
    qos_profile& transient_local(std::int32_t depth_per_instance);
    // Automatic liveliness with a finite lease: a writer whose process dies (even SIGKILL) is
    // reported not alive to its readers after `lease`.
    qos_profile& liveliness_automatic(std::chrono::nanoseconds lease);
    // Samples from one writer are delivered in write order with source timestamps.
    qos_profile& by_source_timestamp();

private:
    dds_qos_t* q_;
};

namespace qos {

// Lease of every harbour writer's automatic liveliness: a vanished commander is noticed within
// this (plus Cyclone's lease-check granularity), well inside the 0.5 s rpm-0 requirement.
inline constexpr std::chrono::milliseconds liveliness_lease{250};
// How many RunEvents per vessel a late-joining reader (logger, CLI) still receives.
inline constexpr std::int32_t event_history_depth = 1000;

// ShipState, ShipCommand, WaveForce: RELIABLE, KEEP_ALL (the logger sees every sample),
// VOLATILE, automatic liveliness with liveliness_lease.
qos_profile state_stream();
// The same profile for a writer used on Cyclone's receive thread (a data-available callback):
// a write never blocks there — blocking would stall the very thread that processes the
// acknowledgements it waits for. When the history holds too much unacknowledged data the write
// fails with DDS_RETCODE_TIMEOUT instead (writer::try_write, dds::outbox). Matches exactly like
// state_stream() (max_blocking_time is not a requested/offered policy).
qos_profile state_stream_nonblocking();
// RunControl, DockingGoal, ModelUpdate: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per instance.
qos_profile latched();
// latched() with KEEP_ALL history, for the run client's writers and the logger's readers of
// RunControl and DockingGoal. On the reader, run 2's START cannot replace run 1's in the cache
// while the logger is busy; on the writer, a START stays until every reliable reader has
// acknowledged it, so a datagram lost while the logger catches up (after a stall) is sent again
// instead of being replaced by the next run's. Late joiners still get each vessel's latest only
// (durability depth 1). Matches latched() on the other side: history is not a requested/offered
// policy.
qos_profile latched_record();
// RunEvent: RELIABLE, KEEP_ALL, TRANSIENT_LOCAL with event_history_depth per vessel.
qos_profile events();
// events() for a writer used on the receive thread (see state_stream_nonblocking()).
qos_profile events_nonblocking();
// Presence: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per instance (participant), automatic
// liveliness with liveliness_lease, so a process that stops running (SIGSTOP, a hang) is seen
// not alive within the lease while its participant is still there.
qos_profile presence();
// For observers that must never slow the lockstep or hold its writers (a dashboard): a
// BEST_EFFORT, KEEP_LAST `depth`, VOLATILE reader of ShipState, ShipCommand or WaveForce. It
// matches the state_stream() writers; they never wait for it, and it may miss samples.
qos_profile monitor(std::int32_t depth = 8);

} // namespace qos

} // namespace harbour::dds
