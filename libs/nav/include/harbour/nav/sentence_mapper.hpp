#pragma once
// From decoded NMEA sentences (harbour::nmea) to the estimator's measurements
// (docs/navigation.md, "The estimator"): which sentences count as a fix, a velocity, a heading or
// a rate of turn, the unit conversions, magnetic to true, and the time each measurement gets.
// Deterministic, no clock of its own: the caller passes the receive time of every sentence.

#include "harbour/nav/measurement.hpp"
#include "harbour/nmea/sentences.hpp"

#include <cstdint>
#include <optional>
#include <vector>

namespace harbour::nav {

// Knots to metres per second, exactly: 1 kn = 1852 m / 3600 s.
inline constexpr double mps_per_knot = 1852.0 / 3600.0;

enum class time_source {
    // Every measurement is stamped with the receive time the caller passes (live use).
    receive,
    // Offline replay: the sentence's own UTC (the date from the latest RMC or ZDA). A sentence
    // without a time (HDT, HDG, ROT, VTG, ...) gets the latest UTC plus the receive time elapsed
    // since the sentence that carried it; a caller without receive times passes one constant,
    // and such sentences share the latest UTC. Until a date is known nothing is stamped (counted
    // as no_time).
    sentence_utc,
};

// Sentences that gave no measurement, by reason.
struct mapper_counters {
    std::uint64_t measurements = 0; // measurements produced
    std::uint64_t no_fix = 0; // RMC/GLL status not A, GGA quality 0, mode N, or no lat/lon
    std::uint64_t no_velocity = 0; // RMC/VTG without a speed, or not valid
    std::uint64_t invalid_heading = 0; // an empty heading, THS not A/E, PASHR without 'T'
    std::uint64_t no_variation = 0; // HDM (or HDG without variation) and no variation known yet
    std::uint64_t invalid_rate = 0; // ROT empty or status not A
    std::uint64_t no_time = 0; // sentence_utc: no date (or no time) known yet
};

class sentence_mapper {
public:
    explicit sentence_mapper(time_source time = time_source::receive);

    // Appends what `s` measures to `out`: nothing, one measurement, or two (a valid RMC gives a
    // fix and a ground velocity). `received` is the receive time on the host's UTC wall clock.
    // ZDA only sets the date; unknown types give nothing. Never throws on bad values.
    void map(const nmea::sentence& s, wall_time received, std::vector<measurement>& out);
    std::vector<measurement> map(const nmea::sentence& s, wall_time received);

    // The latest magnetic variation known (deg, east positive), from a valid RMC or an HDG.
    std::optional<double> variation_deg() const { return variation_deg_; }
    const mapper_counters& counters() const { return counters_; }

private:
    // The measurement time of `s` (nullopt: cannot be stamped yet).
    std::optional<wall_time> stamp(const nmea::sentence& s, wall_time received);

    time_source time_;
    std::optional<nmea::utc_date> date_;
    std::optional<wall_time> last_utc_; // the latest UTC stamped from a sentence's own time
    wall_time last_utc_received_{}; // the receive time of that sentence
    std::optional<double> variation_deg_;
    mapper_counters counters_{};
};

} // namespace harbour::nav
