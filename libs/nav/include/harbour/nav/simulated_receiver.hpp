#pragma once
// The simulated receiver: from the plant's true state, the NMEA 0183 sentences a GNSS receiver
// with a heading sensor, mounted on the boat, would send (docs/navigation.md, "Simulated
// receiver"). A position sample gives RMC, GGA and VTG of the antenna; a heading sample gives
// HDT (true heading) and ROT (rate of turn). Pure: no clock, no sockets; the caller says what
// time it is in simulation seconds and sends the lines wherever it likes.
//
// Frames: earth x north, y east (m) on the tangent plane at the datum; ψ from north towards
// east; body x0 forward, y0 starboard, origin at midship; r positive bow to starboard.

#include "harbour/dynamics/ship.hpp"
#include "harbour/nav/local_frame.hpp"
#include "harbour/nav/measurement.hpp"

#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

namespace harbour::nav {

// Gaussian noise added to what the receiver reports, independent sample to sample.
struct receiver_noise {
    double position_m = 0.0; // σ of the antenna position, each of north and east (m)
    double heading_deg = 0.0; // σ of the true heading (deg)
    // σ of the velocity over ground, each of its north and east components (m/s): SOG then has
    // about this σ when the boat moves faster than a few σ, and COG about σ/SOG (rad).
    double sog_mps = 0.0;
    double rot_deg_min = 0.0; // σ of the rate of turn (deg/min)
};

struct receiver_config {
    datum origin{}; // the harbour's datum: where x = y = 0
    // UTC at simulation time 0: the wall clock at the start of a real-time run, a fixed date in
    // tests. A sentence describing simulation time t carries UTC epoch + t.
    wall_time epoch{};
    double position_rate_hz = 1.0; // RMC + GGA + VTG samples per second (> 0)
    double heading_rate_hz = 10.0; // HDT + ROT samples per second (> 0)
    // The sentence describing time t is due at t + latency (s, ≥ 0): a receiver's processing and
    // the serial line.
    double latency_s = 0.0;
    double antenna_x_m = 0.0; // antenna ahead of midship, body x0 (m)
    double antenna_y_m = 0.0; // antenna to starboard of midship, body y0 (m)
    double antenna_height_m = 0.0; // antenna above the datum's height, written as GGA altitude (m)
    std::string position_talker = "GP"; // RMC, GGA, VTG
    // HDT. gpsd 3.22 reads GPHDT and HCHDT but drops HEHDT; harbour's reader takes any.
    std::string heading_talker = "HC";
    std::string rot_talker = "HC"; // ROT (gpsd ignores ROT whatever the talker)
    bool heading_output = true; // HDT at heading_rate_hz
    bool rot_output = true; // ROT at heading_rate_hz
    int fix_quality = 1; // GGA quality (1 GPS, 2 DGPS, 4 RTK fixed, ...)
    int satellites = 12; // GGA satellites in use
    double hdop = 0.8; // GGA HDOP (-)
    receiver_noise noise{};
    std::uint64_t seed = 1; // std::mt19937_64: the same seed gives the same sentences
};

// Throws common::input_error naming the field if `c` cannot describe a receiver: a non-positive
// or non-finite rate, a negative latency or σ, a non-finite lever arm, a bad talker or datum.
void check(const receiver_config& c);

// One NMEA sentence ("$…*HH\r\n") and the simulation time at which the receiver sends it.
struct timed_line {
    double due_s = 0.0; // simulation time (s): the sample's time + latency
    std::string line;
};

class simulated_receiver {
public:
    // Throws common::input_error if the config is invalid (check()).
    explicit simulated_receiver(receiver_config c);

    const receiver_config& config() const { return config_; }

    // The lines due by simulation time t (s), oldest first, given the boat's true state at t.
    // Samples fall on the grids k / position_rate_hz and k / heading_rate_hz (k integer, from the
    // first call's t on); a sample between the previous call and t is the state at t carried
    // back to the sample's time at its velocity and yaw rate (exact when the caller steps on the
    // grid). Samples older than one second before t are skipped, not made up. Throws
    // common::domain_error on a non-finite t or state, or t earlier than the previous call's.
    std::vector<timed_line> step(double t_s, const dynamics::state& s);

    // Lines made but not yet due (those waiting out the latency).
    std::size_t pending() const { return pending_.size(); }

private:
    void sample_position(double t_s, const dynamics::state& s);
    void sample_heading(double t_s, const dynamics::state& s);
    wall_time utc_at(double t_s) const;
    void push(double due_s, std::string line);

    receiver_config config_;
    local_frame frame_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> unit_normal_{0.0, 1.0};
    bool started_ = false;
    double last_t_s_ = 0.0;
    std::int64_t next_position_k_ = 0; // index on the position grid of the next sample
    std::int64_t next_heading_k_ = 0;
    std::deque<timed_line> pending_; // ordered by due_s
};

} // namespace harbour::nav
