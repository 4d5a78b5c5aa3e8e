#include "harbour/nav/simulated_receiver.hpp"

#include "harbour/common/error.hpp"
#include "harbour/nmea/writer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>

namespace harbour::nav {
namespace {

constexpr double deg_per_rad = 180.0 / std::numbers::pi;
constexpr double mps_per_knot = 1852.0 / 3600.0;
// Grid times are k / rate in floating point; a call at t counts a sample at t + this as due.
constexpr double time_slack_s = 1e-9;
// Samples further back than this before a call are skipped, not carried back from its state.
constexpr double max_carry_back_s = 1.0;
// Below this speed over ground (m/s) the receiver leaves COG empty, as course is undefined.
constexpr double min_cog_speed_mps = 1e-3;

void need(bool ok, const std::string& what)
{
    if (!ok) {
        throw common::input_error("simulated receiver: " + what);
    }
}

void check_talker(const std::string& talker, const char* field)
{
    try {
        (void)nmea::out::format_hdt(talker, {0.0});
    } catch (const common::input_error& e) {
        throw common::input_error(std::string("simulated receiver: ") + field + ": " + e.what());
    }
}

} // namespace

void check(const receiver_config& c)
{
    check_datum(c.origin);
    need(std::isfinite(c.position_rate_hz) && c.position_rate_hz > 0.0,
        "position_rate_hz must be finite and > 0");
    need(std::isfinite(c.heading_rate_hz) && c.heading_rate_hz > 0.0,
        "heading_rate_hz must be finite and > 0");
    need(std::isfinite(c.latency_s) && c.latency_s >= 0.0, "latency_s must be finite and >= 0");
    need(std::isfinite(c.antenna_x_m) && std::isfinite(c.antenna_y_m)
            && std::isfinite(c.antenna_height_m),
        "antenna lever arm must be finite");
    need(c.fix_quality >= 0 && c.fix_quality <= 9, "fix_quality must be in 0..9");
    need(c.satellites >= 0 && c.satellites <= 99, "satellites must be in 0..99");
    need(std::isfinite(c.hdop) && c.hdop >= 0.0 && c.hdop < 100.0, "hdop must be in [0, 100)");
    const auto& n = c.noise;
    for (const double sigma : {n.position_m, n.heading_deg, n.sog_mps, n.rot_deg_min}) {
        need(std::isfinite(sigma) && sigma >= 0.0, "noise sigmas must be finite and >= 0");
    }
    check_talker(c.position_talker, "position_talker");
    check_talker(c.heading_talker, "heading_talker");
    check_talker(c.rot_talker, "rot_talker");
}

simulated_receiver::simulated_receiver(receiver_config c)
    : config_((check(c), std::move(c)))
    , frame_(config_.origin)
    , rng_(config_.seed)
{
}

wall_time simulated_receiver::utc_at(double t_s) const
{
    return config_.epoch
        + std::chrono::duration_cast<wall_clock::duration>(std::chrono::duration<double>(t_s));
}

void simulated_receiver::push(double due_s, std::string line)
{
    // Stable in due time: sentences of one sample keep their order (RMC, GGA, VTG).
    const auto at = std::upper_bound(pending_.begin(), pending_.end(), due_s,
        [](double d, const timed_line& l) { return d < l.due_s; });
    pending_.insert(at, timed_line{due_s, std::move(line)});
}

void simulated_receiver::sample_position(double t_s, const dynamics::state& s)
{
    const double c = std::cos(s.psi), sn = std::sin(s.psi);
    const double ax = config_.antenna_x_m, ay = config_.antenna_y_m;
    // Antenna = midship + R(ψ)·a; its body velocity = (u, v) + r × a with r about the down axis.
    double north = s.x + c * ax - sn * ay;
    double east = s.y + sn * ax + c * ay;
    const double ub = s.u - s.r * ay;
    const double vb = s.v + s.r * ax;
    double v_north = c * ub - sn * vb;
    double v_east = sn * ub + c * vb;
    // Always four draws per sample, whatever the σ, so the stream depends on the seed only.
    const auto& n = config_.noise;
    north += n.position_m * unit_normal_(rng_);
    east += n.position_m * unit_normal_(rng_);
    v_north += n.sog_mps * unit_normal_(rng_);
    v_east += n.sog_mps * unit_normal_(rng_);

    // On the datum's tangent plane at its height (the water surface); 1e6 m out at most.
    const geo_point geo = frame_.reverse(north, east);
    const double lat = geo.lat_deg, lon = geo.lon_deg;
    const double speed = std::hypot(v_north, v_east);
    std::optional<double> cog;
    if (speed >= min_cog_speed_mps) {
        cog = std::atan2(v_east, v_north) * deg_per_rad;
    }
    const auto utc = utc_at(t_s);
    const double due = t_s + config_.latency_s;
    const auto& talker = config_.position_talker;

    nmea::out::rmc rmc;
    rmc.utc = utc;
    rmc.lat_deg = lat;
    rmc.lon_deg = lon;
    rmc.sog_kn = speed / mps_per_knot;
    rmc.cog_deg = cog;
    push(due, nmea::out::format_rmc(talker, rmc));

    nmea::out::gga gga;
    gga.utc = utc;
    gga.lat_deg = lat;
    gga.lon_deg = lon;
    gga.quality = config_.fix_quality;
    gga.satellites = config_.satellites;
    gga.hdop = config_.hdop;
    // No geoid separation (an empty field, read as zero): the altitude is the datum's
    // ellipsoidal height plus the antenna's. Writing "0.000,M" too would make the sentence
    // longer than the standard's 82 characters, which strict readers (harbour's) refuse.
    gga.altitude_m = config_.origin.alt_m + config_.antenna_height_m;
    push(due, nmea::out::format_gga(talker, gga));

    nmea::out::vtg vtg;
    vtg.cog_deg = cog;
    vtg.sog_kn = rmc.sog_kn;
    push(due, nmea::out::format_vtg(talker, vtg));
}

void simulated_receiver::sample_heading(double t_s, const dynamics::state& s)
{
    const auto& n = config_.noise;
    const double heading_deg = s.psi * deg_per_rad + n.heading_deg * unit_normal_(rng_);
    const double rot_deg_min = s.r * deg_per_rad * 60.0 + n.rot_deg_min * unit_normal_(rng_);
    const double due = t_s + config_.latency_s;
    if (config_.heading_output) {
        push(due, nmea::out::format_hdt(config_.heading_talker, {heading_deg}));
    }
    if (config_.rot_output) {
        push(due, nmea::out::format_rot(config_.rot_talker, {rot_deg_min, true}));
    }
}

std::vector<timed_line> simulated_receiver::step(double t_s, const dynamics::state& s)
{
    if (!std::isfinite(t_s) || !std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.psi)
        || !std::isfinite(s.u) || !std::isfinite(s.v) || !std::isfinite(s.r)) {
        throw common::domain_error("simulated receiver: non-finite time or state");
    }
    // The tangent plane stops meaning anything this far out (local_frame::max_range_m).
    if (std::fabs(s.x) > local_frame::max_range_m / 2
        || std::fabs(s.y) > local_frame::max_range_m / 2) {
        throw common::domain_error("simulated receiver: boat more than 500 km from the datum");
    }
    if (started_ && t_s < last_t_s_) {
        throw common::domain_error("simulated receiver: time went backwards");
    }
    const auto first_k = [&](double rate, double from_s) {
        return static_cast<std::int64_t>(std::ceil(from_s * rate - time_slack_s * rate));
    };
    if (!started_) {
        next_position_k_ = first_k(config_.position_rate_hz, t_s);
        next_heading_k_ = first_k(config_.heading_rate_hz, t_s);
        started_ = true;
    }
    last_t_s_ = t_s;

    const double xdot = s.u * std::cos(s.psi) - s.v * std::sin(s.psi);
    const double ydot = s.u * std::sin(s.psi) + s.v * std::cos(s.psi);
    const auto at = [&](double tk) {
        const double dt = tk - t_s; // ≤ 0: back to the sample's time
        dynamics::state k = s;
        k.x += xdot * dt;
        k.y += ydot * dt;
        k.psi += s.r * dt;
        return k;
    };
    const auto run = [&](std::int64_t& next_k, double rate, auto&& sample) {
        next_k = std::max(next_k, first_k(rate, t_s - max_carry_back_s));
        for (;;) {
            const double tk = static_cast<double>(next_k) / rate;
            if (tk > t_s + time_slack_s) {
                break;
            }
            sample(tk, at(tk));
            ++next_k;
        }
    };
    run(next_position_k_, config_.position_rate_hz,
        [this](double tk, const dynamics::state& k) { sample_position(tk, k); });
    run(next_heading_k_, config_.heading_rate_hz,
        [this](double tk, const dynamics::state& k) { sample_heading(tk, k); });

    std::vector<timed_line> due;
    while (!pending_.empty() && pending_.front().due_s <= t_s + time_slack_s) {
        due.push_back(std::move(pending_.front()));
        pending_.pop_front();
    }
    return due;
}

} // namespace harbour::nav
