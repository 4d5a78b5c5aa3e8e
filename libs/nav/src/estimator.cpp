#include "harbour/nav/estimator.hpp"

#include "harbour/common/error.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>

namespace harbour::nav {

namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;
// Headings kept for the rate whatever their rate (a 50 Hz compass over 2 s needs 100).
constexpr std::size_t max_headings = 512;

double seconds(wall_clock::duration d)
{
    return std::chrono::duration<double>(d).count();
}

void check_positive(double value, const char* name)
{
    if (!(value > 0.0) || !std::isfinite(value)) {
        throw common::input_error(std::string("estimator: ") + name
            + " must be a finite number > 0, got " + std::to_string(value));
    }
}

// The body-to-earth rotation R(ψ): body x0 forward, y0 starboard → earth x north, y east.
Eigen::Matrix2d body_to_earth(double psi_rad)
{
    const double c = std::cos(psi_rad), s = std::sin(psi_rad);
    Eigen::Matrix2d r;
    r << c, -s, s, c;
    return r;
}

} // namespace

double wrap_two_pi(double a)
{
    double w = std::fmod(a, two_pi);
    if (w < 0.0) {
        w += two_pi;
    }
    return w >= two_pi ? 0.0 : w; // fmod of a tiny negative can round up to 2π
}

double wrap_pi(double a)
{
    double w = std::fmod(a + std::numbers::pi, two_pi);
    if (w <= 0.0) {
        w += two_pi;
    }
    return w - std::numbers::pi;
}

std::optional<dynamics::state> estimate::state() const
{
    if (!pose.valid || !velocity.valid) {
        return std::nullopt;
    }
    return dynamics::state{
        pose.x_m, pose.y_m, pose.psi_rad, velocity.u_mps, velocity.v_mps, velocity.r_rad_s};
}

estimator::estimator(local_frame frame, estimator_settings settings)
    : frame_(std::move(frame))
    , settings_(settings)
{
    check_positive(settings_.position_max_age_s, "position_max_age_s");
    check_positive(settings_.heading_max_age_s, "heading_max_age_s");
    check_positive(settings_.velocity_max_age_s, "velocity_max_age_s");
    check_positive(settings_.yaw_rate_max_age_s, "yaw_rate_max_age_s");
    check_positive(settings_.course_min_speed_mps, "course_min_speed_mps");
    check_positive(settings_.heading_rate_window_s, "heading_rate_window_s");
    check_positive(settings_.heading_rate_min_span_s, "heading_rate_min_span_s");
    check_positive(settings_.uere_m, "uere_m");
    if (settings_.heading_rate_min_span_s > settings_.heading_rate_window_s) {
        throw common::input_error(
            "estimator: heading_rate_min_span_s must not exceed heading_rate_window_s");
    }
    if (!std::isfinite(settings_.antenna.x_m) || !std::isfinite(settings_.antenna.y_m)) {
        throw common::input_error("estimator: the antenna's lever arm is not finite");
    }
}

void estimator::add(const measurement& m)
{
    std::visit([this](const auto& v) { add(v); }, m);
}

void estimator::add(const position_fix& f)
{
    if (!std::isfinite(f.lat_deg) || !std::isfinite(f.lon_deg)
        || (f.alt_m && !std::isfinite(*f.alt_m))
        || (f.hdop && !(std::isfinite(*f.hdop) && *f.hdop >= 0.0))
        || (f.h_accuracy_m && !(std::isfinite(*f.h_accuracy_m) && *f.h_accuracy_m >= 0.0))) {
        ++counters_.non_finite;
        return;
    }
    if (f.quality <= 0) {
        ++counters_.no_fix;
        return;
    }
    if (fix_ && f.at < fix_->at) {
        ++counters_.out_of_order;
        return;
    }
    local_point p;
    try {
        p = frame_.forward(f.lat_deg, f.lon_deg);
    } catch (const common::domain_error&) {
        ++counters_.outside_frame;
        return;
    }
    fix_ = f;
    fix_local_ = p;
    ++counters_.accepted;
}

void estimator::add(const ground_velocity& g)
{
    if (!std::isfinite(g.sog_mps) || g.sog_mps < 0.0 || (g.cog_rad && !std::isfinite(*g.cog_rad))) {
        ++counters_.non_finite;
        return;
    }
    if (velocity_ && g.at < velocity_->at) {
        ++counters_.out_of_order;
        return;
    }
    velocity_ = g;
    if (velocity_->cog_rad) {
        velocity_->cog_rad = wrap_two_pi(*velocity_->cog_rad);
    }
    ++counters_.accepted;
}

void estimator::add(const heading& h)
{
    if (!std::isfinite(h.psi_rad)) {
        ++counters_.non_finite;
        return;
    }
    if (!headings_.empty() && h.at < headings_.back().at) {
        ++counters_.out_of_order;
        return;
    }
    if (!headings_.empty() && h.at == headings_.back().at) {
        headings_.back().psi_rad = wrap_two_pi(h.psi_rad);
    } else {
        headings_.push_back({h.at, wrap_two_pi(h.psi_rad)});
    }
    // Keep the window behind the newest heading only.
    const auto window = std::chrono::duration_cast<wall_clock::duration>(
        std::chrono::duration<double>(settings_.heading_rate_window_s));
    while (headings_.size() > max_headings
        || (headings_.size() > 1 && headings_.front().at < headings_.back().at - window)) {
        headings_.pop_front();
    }
    ++counters_.accepted;
}

void estimator::add(const yaw_rate& r)
{
    if (!std::isfinite(r.r_rad_s)) {
        ++counters_.non_finite;
        return;
    }
    if (rate_ && r.at < rate_->at) {
        ++counters_.out_of_order;
        return;
    }
    rate_ = r;
    ++counters_.accepted;
}

bool estimator::fresh(wall_time t, wall_time now, double max_age_s) const
{
    const double age = seconds(now - t);
    return age >= 0.0 && age <= max_age_s;
}

std::optional<estimator::rate_value> estimator::heading_rate(wall_time now) const
{
    if (headings_.size() < 2 || !fresh(headings_.back().at, now, settings_.heading_max_age_s)) {
        return std::nullopt;
    }
    const wall_time t0 = headings_.front().at;
    const double span = seconds(headings_.back().at - t0);
    if (span < settings_.heading_rate_min_span_s) {
        return std::nullopt;
    }
    // Unwrap: each step is the shortest turn between successive headings (a boat turns less
    // than 180° between two samples), so 359° → 1° is +2°, not −358°.
    const auto n = static_cast<Eigen::Index>(headings_.size());
    Eigen::VectorXd t(n), psi(n);
    t(0) = 0.0;
    psi(0) = headings_.front().psi_rad;
    for (Eigen::Index i = 1; i < n; ++i) {
        const auto& h = headings_[static_cast<std::size_t>(i)];
        const auto& prev = headings_[static_cast<std::size_t>(i - 1)];
        t(i) = seconds(h.at - t0);
        psi(i) = psi(i - 1) + wrap_pi(h.psi_rad - prev.psi_rad);
    }
    // Least-squares slope: Σ(t − t̄)(ψ − ψ̄) / Σ(t − t̄)².
    const Eigen::VectorXd dt = t.array() - t.mean();
    const Eigen::VectorXd dpsi = psi.array() - psi.mean();
    const double den = dt.squaredNorm();
    if (!(den > 0.0)) {
        return std::nullopt;
    }
    return rate_value{dt.dot(dpsi) / den, t0, rate_source::heading_difference};
}

estimate estimator::at(wall_time now) const
{
    estimate e;
    e.now = now;
    const estimator_settings& s = settings_;
    const bool velocity_fresh = velocity_ && fresh(velocity_->at, now, s.velocity_max_age_s);
    const bool course_usable
        = velocity_ && velocity_->cog_rad && velocity_->sog_mps >= s.course_min_speed_mps;

    // ψ: a fresh heading, else the course when moving fast enough for it to mean something.
    struct psi_value {
        double psi_rad;
        wall_time at;
        heading_source from;
    };
    std::optional<psi_value> psi;
    if (!headings_.empty() && fresh(headings_.back().at, now, s.heading_max_age_s)) {
        psi = psi_value{headings_.back().psi_rad, headings_.back().at, heading_source::heading};
    } else if (velocity_fresh && course_usable) {
        psi = psi_value{*velocity_->cog_rad, velocity_->at, heading_source::course};
    }

    // r: a fresh rate of turn, else the slope of the recent headings.
    std::optional<rate_value> r;
    if (rate_ && fresh(rate_->at, now, s.yaw_rate_max_age_s)) {
        r = rate_value{rate_->r_rad_s, rate_->at, rate_source::yaw_rate};
    } else {
        r = heading_rate(now);
    }

    const Eigen::Vector2d arm{s.antenna.x_m, s.antenna.y_m};

    if (fix_) {
        geo_estimate& g = e.geo;
        g.at = fix_->at;
        g.valid = fresh(fix_->at, now, s.position_max_age_s);
        g.lat_deg = fix_->lat_deg;
        g.lon_deg = fix_->lon_deg;
        g.alt_m = fix_->alt_m;
        g.quality = fix_->quality;
        g.hdop = fix_->hdop;
        if (fix_->h_accuracy_m) {
            g.h_accuracy_m = fix_->h_accuracy_m;
        } else if (fix_->hdop) {
            g.h_accuracy_m = *fix_->hdop * s.uere_m;
        }

        pose_estimate& p = e.pose;
        p.h_accuracy_m = g.h_accuracy_m;
        p.at = fix_->at;
        const Eigen::Vector2d antenna{fix_local_.x_m, fix_local_.y_m};
        Eigen::Vector2d mid = antenna;
        if (psi) {
            // p_mid = p_ant − R(ψ) a
            mid = antenna - body_to_earth(psi->psi_rad) * arm;
            p.psi_rad = psi->psi_rad;
            p.psi_from = psi->from;
            p.at = std::min(p.at, psi->at);
        }
        p.x_m = mid.x();
        p.y_m = mid.y();
        p.valid = g.valid && psi.has_value();
    } else if (psi) {
        e.pose.psi_rad = psi->psi_rad;
        e.pose.psi_from = psi->from;
        e.pose.at = psi->at;
    }

    if (velocity_) {
        velocity_estimate& v = e.velocity;
        v.at = velocity_->at;
        const double sog = velocity_->sog_mps;
        // The antenna's velocity in the body frame.
        double u_ant = sog, v_ant = 0.0;
        if (psi && course_usable) {
            const double beta = *velocity_->cog_rad - psi->psi_rad; // course minus heading
            u_ant = sog * std::cos(beta);
            v_ant = sog * std::sin(beta);
            v.course_used = true;
        }
        v.u_mps = u_ant;
        v.v_mps = v_ant;
        if (psi) {
            v.at = std::min(v.at, psi->at);
        }
        if (r) {
            // v_ant = v_mid + ω × a with ω = r about body z (down): ω × a = (−r a_y, r a_x).
            v.u_mps = u_ant + r->r_rad_s * arm.y();
            v.v_mps = v_ant - r->r_rad_s * arm.x();
            v.r_rad_s = r->r_rad_s;
            v.r_from = r->from;
            v.lever_arm_corrected = true;
            v.at = std::min(v.at, r->at);
        }
        v.valid = velocity_fresh && psi.has_value() && r.has_value();
    } else if (r) {
        e.velocity.r_rad_s = r->r_rad_s;
        e.velocity.r_from = r->from;
        e.velocity.at = r->at;
    }
    return e;
}

} // namespace harbour::nav
