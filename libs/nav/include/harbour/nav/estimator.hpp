#pragma once
// The navigation estimator: turns timestamped fixes, ground velocities, headings and yaw rates of
// the GNSS antenna into the plant's ship state at midship (x, y, ψ, u, v, r; docs/navigation.md,
// "The estimator"). No filter state and no extrapolation: each answer is made from the latest
// measurement of each kind, says which parts are valid and how old the oldest input behind each
// part is, so the consumer judges the age. Deterministic: no threads, no clock of its own; the
// caller passes `now`.
//
// Frames: earth x north, y east (the harbour's local frame), ψ from north towards east; body x0
// forward, y0 starboard, origin at midship; r positive bow to starboard. SI units, radians.

#include "harbour/dynamics/ship.hpp"
#include "harbour/nav/local_frame.hpp"
#include "harbour/nav/measurement.hpp"

#include <cstdint>
#include <deque>
#include <optional>

namespace harbour::nav {

struct estimator_settings {
    // Where the antenna sits from midship (m, body frame); the ship file's [antenna] table.
    dynamics::antenna_position antenna{};
    // Oldest a measurement may be, by its own time against `now`, for the part resting on it to
    // be valid (s).
    double position_max_age_s = 1.0;
    double heading_max_age_s = 1.0;
    double velocity_max_age_s = 1.0;
    double yaw_rate_max_age_s = 1.0;
    // Below this speed over ground the course is noise (m/s): it neither orients the velocity nor
    // stands in for a missing heading.
    double course_min_speed_mps = 0.3;
    // The yaw rate from headings: least-squares slope of the unwrapped headings of the last
    // window (s), when they span at least min_span (s). Two seconds hold three headings of a 1 Hz
    // gyro and smooth the 0.1° steps of a 10 Hz compass.
    double heading_rate_window_s = 2.0;
    double heading_rate_min_span_s = 0.5;
    // User equivalent range error (m, 1σ): accuracy = HDOP · UERE when a fix gives no accuracy of
    // its own. About 5 m suits an autonomous single-frequency receiver.
    double uere_m = 5.0;
};

// Where ψ came from.
enum class heading_source {
    none, // no fresh heading, and the course could not stand in
    heading, // a heading measurement (gyro, GNSS compass, corrected magnetic compass)
    course, // no fresh heading: the course over ground above course_min_speed_mps (v is then 0)
};

// Where r came from.
enum class rate_source {
    none,
    yaw_rate, // a rate-of-turn measurement
    heading_difference, // the slope of the recent headings
};

// Midship pose in the local frame.
struct pose_estimate {
    bool valid = false; // a fresh fix of quality > 0 and a ψ
    wall_time at{}; // measurement time of the oldest input it rests on (fix, heading)
    double x_m = 0.0; // midship, north of the datum (m)
    double y_m = 0.0; // midship, east of the datum (m)
    double psi_rad = 0.0; // true heading, from north towards east (rad, [0, 2π))
    heading_source psi_from = heading_source::none;
    std::optional<double> h_accuracy_m; // 1σ horizontal accuracy of the fix (m), if known
};

// Body-frame velocity of midship.
struct velocity_estimate {
    bool valid = false; // a fresh ground velocity, a ψ and an r
    wall_time at{}; // measurement time of the oldest input it rests on (velocity, ψ, r)
    double u_mps = 0.0; // surge, body x0 forward (m/s)
    double v_mps = 0.0; // sway, body y0 starboard (m/s)
    double r_rad_s = 0.0; // yaw rate, positive bow to starboard (rad/s)
    // False below course_min_speed_mps (or without a course): then u = SOG, v = 0 — the boat is
    // taken to move where it points.
    bool course_used = false;
    rate_source r_from = rate_source::none;
    // True when r was known, so that the antenna's turning velocity r × a was taken off.
    bool lever_arm_corrected = false;
};

// The antenna's fix as the receiver gave it.
struct geo_estimate {
    bool valid = false; // fresh and of quality > 0
    wall_time at{}; // measurement time of the fix
    double lat_deg = 0.0; // WGS-84 latitude of the antenna (deg)
    double lon_deg = 0.0; // WGS-84 longitude of the antenna (deg)
    std::optional<double> alt_m; // height above mean sea level (m)
    int quality = 0; // GGA fix quality (position_fix::quality)
    std::optional<double> hdop; // (-)
    std::optional<double> h_accuracy_m; // 1σ horizontal accuracy (m): the fix's own, or HDOP·UERE
};

struct estimate {
    wall_time now{}; // the time asked for
    pose_estimate pose;
    velocity_estimate velocity;
    geo_estimate geo;

    // The plant's state when both pose and velocity are valid.
    std::optional<dynamics::state> state() const;
};

// Measurements the estimator did not use, by reason.
struct estimator_counters {
    std::uint64_t accepted = 0;
    std::uint64_t non_finite = 0; // a NaN or infinite field, or a negative speed
    std::uint64_t out_of_order = 0; // older than the latest of its kind
    std::uint64_t no_fix = 0; // a position fix of quality 0
    std::uint64_t outside_frame = 0; // a fix the local frame refused (too far from the datum)
};

class estimator {
public:
    // Throws common::input_error on settings that are not positive where they must be, or a
    // non-finite lever arm.
    explicit estimator(local_frame frame, estimator_settings settings = {});

    const local_frame& frame() const { return frame_; }
    const estimator_settings& settings() const { return settings_; }

    // Takes a measurement; never throws on bad values, counts them instead (counters()).
    // A measurement as old as the latest of its kind replaces it; an older one is dropped.
    void add(const measurement& m);
    void add(const position_fix& f);
    void add(const ground_velocity& g);
    void add(const heading& h);
    void add(const yaw_rate& r);

    // The state from the latest measurements, judged fresh or stale against `now`. A measurement
    // later than `now` counts as stale (the clocks disagree).
    estimate at(wall_time now) const;

    const estimator_counters& counters() const { return counters_; }

private:
    struct stamped_heading {
        wall_time at{};
        double psi_rad = 0.0;
    };
    struct rate_value {
        double r_rad_s = 0.0;
        wall_time at{}; // oldest input
        rate_source from = rate_source::none;
    };
    std::optional<rate_value> heading_rate(wall_time now) const;
    bool fresh(wall_time t, wall_time now, double max_age_s) const;

    local_frame frame_;
    estimator_settings settings_;
    std::optional<position_fix> fix_;
    local_point fix_local_{}; // the antenna of fix_ in the local frame
    std::optional<ground_velocity> velocity_;
    std::optional<yaw_rate> rate_;
    std::deque<stamped_heading> headings_; // the window behind the latest heading, oldest first
    estimator_counters counters_{};
};

// Wraps an angle to [0, 2π).
double wrap_two_pi(double a);
// Wraps an angle to (−π, π].
double wrap_pi(double a);

} // namespace harbour::nav
