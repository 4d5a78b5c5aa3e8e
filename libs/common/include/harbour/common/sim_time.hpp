#pragma once
// Simulation time as its own type (after libcosim's time.hpp): an integer count of nanoseconds
// since the start of a run. It has no now(): wall-clock time cannot be mixed in by accident, and
// integer steps keep fixed-step co-simulation exact (0.1 s × 2000 steps is exactly 200 s).

#include <cstdint>
#include <compare>

namespace harbour::common {

class sim_duration {
public:
    constexpr sim_duration() = default;
    static constexpr sim_duration from_ns(std::int64_t ns) { return sim_duration {ns}; }
    // The most seconds a duration holds either way, a little inside the int64 nanoseconds
    // (±9.22e9 s, about 292 years).
    static constexpr double max_seconds = 9.2e9;
    // Whether from_seconds(s) can hold s: finite and within ±max_seconds.
    static constexpr bool representable(double s) { return s > -max_seconds && s < max_seconds; }
    // Rounds to the nearest nanosecond; s must be representable (checked by callers at the
    // edge: beyond it the conversion is undefined).
    static constexpr sim_duration from_seconds(double s)
    {
        return sim_duration {static_cast<std::int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5))};
    }
    constexpr std::int64_t ns() const { return ns_; }
    constexpr double seconds() const { return static_cast<double>(ns_) * 1e-9; }
    constexpr auto operator<=>(const sim_duration&) const = default;
    constexpr sim_duration operator+(sim_duration o) const { return sim_duration {ns_ + o.ns_}; }
    constexpr sim_duration operator-(sim_duration o) const { return sim_duration {ns_ - o.ns_}; }
    constexpr sim_duration operator*(std::int64_t k) const { return sim_duration {ns_ * k}; }

private:
    constexpr explicit sim_duration(std::int64_t ns) : ns_(ns) { }
    std::int64_t ns_ = 0;
};

// A point on a run's simulation clock: step k of a fixed step dt is at k·dt exactly.
class sim_time {
public:
    constexpr sim_time() = default;
    constexpr explicit sim_time(sim_duration since_start) : since_start_(since_start) { }
    static constexpr sim_time at_step(std::int64_t step, sim_duration dt)
    {
        return sim_time {dt * step};
    }
    constexpr double seconds() const { return since_start_.seconds(); }
    constexpr sim_duration since_start() const { return since_start_; }
    constexpr auto operator<=>(const sim_time&) const = default;
    constexpr sim_time operator+(sim_duration d) const { return sim_time {since_start_ + d}; }

private:
    sim_duration since_start_ {};
};

} // namespace harbour::common
