#pragma once
// One waitset per run loop (Cyclone examples/roundtrip/pong.c): read conditions on the readers,
// a guard condition for shutdown and other wake-ups, and optionally readers or writers themselves
// as status conditions (after entity::set_status_mask, e.g. DDS_LIVELINESS_CHANGED_STATUS).

#include "harbour/dds/entity.hpp"

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <span>
#include <vector>

namespace harbour::dds {

// A wait with no deadline.
inline constexpr std::chrono::nanoseconds forever = std::chrono::nanoseconds::max();

// Triggers while the reader holds samples in the given states (DDS_ANY_STATE by default: any
// sample at all, which suits a loop that takes everything).
class read_condition : public entity {
public:
    explicit read_condition(const entity& reader, std::uint32_t mask = DDS_ANY_STATE);
};

// Triggered by hand, from any thread (not from a signal handler: see signals.hpp).
class guard_condition : public entity {
public:
    explicit guard_condition(const participant& pp);
    void trigger() const;
    void reset() const;
    bool triggered() const;
    // Returns whether it was triggered and resets it.
    bool take() const;
};

class waitset : public entity {
public:
    explicit waitset(const participant& pp);

    // `token` is returned by wait() when `e` triggers.
    void attach(const entity& e, dds_attach_t token) { attach(e.handle(), token); }
    void detach(const entity& e) { detach(e.handle()); }
    void attach(dds_entity_t e, dds_attach_t token);
    void detach(dds_entity_t e);

    // Blocks until at least one attached entity is triggered or `timeout` passes. Returns the
    // tokens of the triggered ones (empty on timeout); valid until the next wait. Throws
    // dds::error.
    std::span<const dds_attach_t> wait(std::chrono::nanoseconds timeout);
    // Same with an absolute deadline on Cyclone's clock (dds_time()).
    std::span<const dds_attach_t> wait_until(dds_time_t deadline);

private:
    std::vector<dds_attach_t> triggered_;
};

// Converts a relative timeout to Cyclone's duration, saturating at DDS_INFINITY.
dds_duration_t to_duration(std::chrono::nanoseconds d);

} // namespace harbour::dds
