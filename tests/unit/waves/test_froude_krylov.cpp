// The regular model's first-order force against brute-force quadrature of the incident-wave
// pressure over the wetted box, its symmetry, the head-sea zero of the surge force at λ/L = 0.5,
// the drift and the wave-frequency displacement.

#include "harbour/waves/froude_krylov.hpp"
#include "harbour/waves/models.hpp"
#include "harbour/waves/random.hpp"
#include "quadrature.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace harbour::waves {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

common::sim_time at_seconds(double s)
{
    return common::sim_time(common::sim_duration::from_seconds(s));
}

// −∫ p n dS and ∫ (ξ f_y − η f_x) dS over the four vertical faces of the box at `pose`, with the
// pressure p = ρ g a e^{kz} cos(k (X cosχ + Y sinχ) − ω t + φ) evaluated at each earth point.
force3 quadrature_force(const hull_box& h, const wave_params& p, const ship_pose& pose, double t)
{
    const double lambda = wavelength_of(p, h);
    const double k = 2.0 * pi / lambda;
    const double omega = std::sqrt(h.g * k);
    const double hx = h.length_m / 2, hy = h.breadth_m / 2;
    const auto g = test::gauss_legendre(20);
    auto pressure = [&](double xi, double eta, double z) {
        const double X = pose.x_m + xi * std::cos(pose.psi_rad) - eta * std::sin(pose.psi_rad);
        const double Y = pose.y_m + xi * std::sin(pose.psi_rad) + eta * std::cos(pose.psi_rad);
        return h.rho * h.g * p.amplitude_m * std::exp(k * z)
            * std::cos(k * (X * std::cos(p.direction_rad) + Y * std::sin(p.direction_rad))
                - omega * t + p.phase_rad);
    };
    // ∫∫ p dS and ∫∫ s p dS over a face parametrised by s ∈ [−half, half] and z ∈ [−T, 0].
    auto face = [&](auto point, double half, double& area_p, double& moment_p) {
        area_p = test::integrate(
            [&](double s) {
                return test::integrate(
                    [&](double z) { return point(s, z); }, -h.draft_m, 0.0, 4, g);
            },
            -half, half, 12, g);
        moment_p = test::integrate(
            [&](double s) {
                return s
                    * test::integrate([&](double z) { return point(s, z); }, -h.draft_m, 0.0, 4, g);
            },
            -half, half, 12, g);
    };
    double bow = 0, bow_m = 0, stern = 0, stern_m = 0, stbd = 0, stbd_m = 0, port = 0, port_m = 0;
    face([&](double eta, double z) { return pressure(hx, eta, z); }, hy, bow, bow_m);
    face([&](double eta, double z) { return pressure(-hx, eta, z); }, hy, stern, stern_m);
    face([&](double xi, double z) { return pressure(xi, hy, z); }, hx, stbd, stbd_m);
    face([&](double xi, double z) { return pressure(xi, -hy, z); }, hx, port, port_m);
    force3 f;
    f.x_n = -bow + stern; // outward normals +x at the bow, −x at the stern
    f.y_n = -stbd + port; // +y at starboard, −y at port
    f.n_nm = bow_m - stern_m // −η f_x on the bow (f_x = −p) and stern (f_x = +p)
        - stbd_m + port_m; // ξ f_y on starboard (f_y = −p) and port (f_y = +p)
    return f;
}

double rel_error(double closed, double quad, double scale)
{
    // Relative to the value itself; only values ~1e−9 of the force scale fall back to the scale.
    return std::abs(closed - quad) / std::max(std::abs(quad), 1e-9 * scale);
}

TEST(froude_krylov, closed_form_matches_quadrature_of_the_pressure_integral)
{
    const hull_box h;
    random_source rng(20240611);
    double worst = 0.0;
    for (int i = 0; i < 25; ++i) {
        wave_params p;
        p.amplitude_m = rng.uniform(0.05, 0.5);
        p.wavelength_over_l = rng.uniform(0.25, 3.0);
        p.direction_rad = rng.uniform(-pi, pi);
        p.phase_rad = rng.uniform(0, 2 * pi);
        const regular_waves model(p, h);
        const ship_pose pose{rng.uniform(-100, 100), rng.uniform(-100, 100), rng.uniform(-pi, pi)};
        const double t = rng.uniform(0, 300);
        const auto closed = model.evaluate(pose, {}, at_seconds(t)).first_order;
        const auto quad = quadrature_force(h, p, pose, t);
        const double scale = h.rho * h.g * p.amplitude_m * h.length_m * h.breadth_m * h.draft_m;
        const double ex = rel_error(closed.x_n, quad.x_n, scale);
        const double ey = rel_error(closed.y_n, quad.y_n, scale);
        const double en = rel_error(closed.n_nm, quad.n_nm, scale * h.length_m);
        EXPECT_LT(ex, 1e-6) << "case " << i << " X closed " << closed.x_n << " quad " << quad.x_n;
        EXPECT_LT(ey, 1e-6) << "case " << i << " Y closed " << closed.y_n << " quad " << quad.y_n;
        EXPECT_LT(en, 1e-6) << "case " << i << " N closed " << closed.n_nm << " quad " << quad.n_nm;
        worst = std::max({worst, ex, ey, en});
    }
    char text[32];
    std::snprintf(text, sizeof text, "%.3e", worst);
    RecordProperty("worst_relative_error", text);
}

TEST(froude_krylov, long_wave_surge_force_is_the_undisturbed_water_acceleration_times_box_mass)
{
    // λ = 40 L following sea at midship phase θ: X → ρ g a k L B T sin θ (the water's horizontal
    // acceleration a ω² sin θ times the box's displaced mass), to O(kL, kT).
    const hull_box h;
    const double k = 2 * pi / (40 * h.length_m);
    const double theta = 0.7;
    const auto f = froude_krylov_box(h, 0.1, k, 0.0, theta);
    const double expected
        = h.rho * h.g * 0.1 * k * h.length_m * h.breadth_m * h.draft_m * std::sin(theta);
    EXPECT_NEAR(f.x_n / expected, 1.0, 0.01);
    EXPECT_NEAR(f.y_n, 0.0, 1e-9 * std::abs(expected));
}

TEST(froude_krylov, port_starboard_mirror_flips_sway_and_yaw_only)
{
    const hull_box h;
    random_source rng(7);
    for (int i = 0; i < 20; ++i) {
        wave_params p;
        p.wavelength_over_l = rng.uniform(0.3, 2.0);
        p.direction_rad = rng.uniform(-pi, pi);
        p.drift_yaw_lever = 0.4; // so that the drift moment is non-zero and mirrored too
        wave_params q = p;
        q.direction_rad = -p.direction_rad;
        const regular_waves a(p, h), b(q, h);
        const ship_pose pose{rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-pi, pi)};
        const ship_velocity vel{rng.uniform(0, 2), rng.uniform(-0.3, 0.3), rng.uniform(-0.1, 0.1)};
        const auto t = at_seconds(rng.uniform(0, 100));
        const auto ra = a.evaluate(pose, vel, t);
        const auto rb = b.evaluate(
            {pose.x_m, -pose.y_m, -pose.psi_rad}, {vel.u_mps, -vel.v_mps, -vel.r_radps}, t);
        const double tol = 1e-9 * 1e4;
        EXPECT_NEAR(ra.first_order.x_n, rb.first_order.x_n, tol);
        EXPECT_NEAR(ra.first_order.y_n, -rb.first_order.y_n, tol);
        EXPECT_NEAR(ra.first_order.n_nm, -rb.first_order.n_nm, tol);
        EXPECT_NEAR(ra.mean.x_n, rb.mean.x_n, tol);
        EXPECT_NEAR(ra.mean.y_n, -rb.mean.y_n, tol);
        EXPECT_NEAR(ra.mean.n_nm, -rb.mean.n_nm, tol);
        EXPECT_NEAR(ra.eta.surge_m, rb.eta.surge_m, 1e-12);
        EXPECT_NEAR(ra.eta.sway_m, -rb.eta.sway_m, 1e-12);
        EXPECT_NEAR(ra.eta.yaw_rad, -rb.eta.yaw_rad, 1e-12);
        EXPECT_NEAR(ra.encounter_angle_rad, -rb.encounter_angle_rad, 1e-12);
    }
}

TEST(froude_krylov, head_seas_at_half_ship_length_give_no_surge_force_but_drift_remains)
{
    const hull_box h;
    wave_params p; // defaults: a = 0.1 m, λ/L = 0.5, waves towards 195°
    const regular_waves model(p, h);
    const ship_pose on_approach{40.0, 20.0, 15.0 * deg}; // heading along the berth: β = 180°
    random_source rng(3);
    double max_x = 0.0;
    for (int i = 0; i < 50; ++i) {
        const auto r
            = model.evaluate(on_approach, {1.0, 0.0, 0.0}, at_seconds(rng.uniform(0, 100)));
        max_x = std::max(max_x, std::abs(r.first_order.x_n));
        EXPECT_NEAR(std::abs(r.encounter_angle_rad), pi, 1e-12);
        // Drift: ½ ρ g a² C_r B pushing the bow back.
        EXPECT_NEAR(r.mean.x_n, -0.5 * h.rho * h.g * 0.01 * 0.5 * h.breadth_m, 1e-9);
        EXPECT_NEAR(r.mean.y_n, 0.0, 1e-9);
        EXPECT_NEAR(r.mean.n_nm, 0.0, 1e-9);
    }
    EXPECT_LT(max_x, 1e-9);
    // Off that wavelength the same sea does push: the zero is the λ/L = 0.5 cancellation.
    p.wavelength_over_l = 0.7;
    const regular_waves other(p, h);
    double max_other = 0.0;
    for (int i = 0; i < 50; ++i) {
        const auto r = other.evaluate(on_approach, {}, at_seconds(0.1 * i));
        max_other = std::max(max_other, std::abs(r.first_order.x_n));
    }
    EXPECT_GT(max_other, 100.0);
}

TEST(froude_krylov, encounter_frequency_follows_the_ship_motion)
{
    const hull_box h;
    const wave_params p;
    const regular_waves model(p, h);
    const double k = model.wavenumber_radpm(), w = model.omega_radps();
    const auto head = model.evaluate({0, 0, 15 * deg}, {1.5, 0, 0}, at_seconds(0));
    EXPECT_NEAR(head.encounter_frequency_radps, w + k * 1.5, 1e-12);
    const auto following = model.evaluate({0, 0, 195 * deg}, {1.5, 0, 0}, at_seconds(0));
    EXPECT_NEAR(following.encounter_frequency_radps, w - k * 1.5, 1e-12);
    // The force seen by a ship moving with the motion oscillates at ω_e: after one encounter
    // period along the track the first-order force repeats.
    const ship_pose start{5, 3, 40 * deg};
    const ship_velocity vel{1.2, 0.1, 0};
    const double t0 = 0.3;
    const auto r0 = model.evaluate(start, vel, at_seconds(t0));
    const double te = 2 * pi / r0.encounter_frequency_radps;
    const double ve_x = vel.u_mps * std::cos(start.psi_rad) - vel.v_mps * std::sin(start.psi_rad);
    const double ve_y = vel.u_mps * std::sin(start.psi_rad) + vel.v_mps * std::cos(start.psi_rad);
    auto later = [&](double dt) {
        return model.evaluate({start.x_m + ve_x * dt, start.y_m + ve_y * dt, start.psi_rad}, vel,
            at_seconds(t0 + dt));
    };
    const auto r1 = later(te);
    EXPECT_NEAR(r0.first_order.x_n, r1.first_order.x_n, 1e-3); // forces are ~kN
    EXPECT_NEAR(r0.first_order.y_n, r1.first_order.y_n, 1e-3);
    EXPECT_NEAR(r0.first_order.y_n, -later(te / 2).first_order.y_n, 1e-3);
    EXPECT_GT(std::abs(r0.first_order.y_n), 100.0);
}

TEST(froude_krylov, wave_frequency_displacement_opposes_the_force)
{
    const hull_box h;
    wave_params p;
    p.direction_rad = 0.0;
    p.wavelength_over_l = 1.3;
    const regular_waves model(p, h);
    const auto inertia = inertia_of(h);
    const auto r = model.evaluate({0, 0, 30 * deg}, {0.5, 0, 0}, at_seconds(1.0));
    const double w2 = r.encounter_frequency_radps * r.encounter_frequency_radps;
    EXPECT_NEAR(r.eta.surge_m, -r.first_order.x_n / (inertia.surge_kg * w2), 1e-12);
    // Sway and yaw through the coupled 2×2 inertia: M [η2, η6] = −[Y, N]/ω².
    EXPECT_NEAR(inertia.sway_kg * r.eta.sway_m + inertia.sway_yaw_kgm * r.eta.yaw_rad,
        -r.first_order.y_n / w2, 1e-9);
    EXPECT_NEAR(inertia.sway_yaw_kgm * r.eta.sway_m + inertia.yaw_kgm2 * r.eta.yaw_rad,
        -r.first_order.n_nm / w2, 1e-9);
    EXPECT_GT(std::abs(r.eta.sway_m), 1e-3); // a 30° oblique sea moves the boat visibly
}

TEST(froude_krylov, drift_yaw_moment_vanishes_for_face_centre_reflection_and_turns_bow_away)
{
    const hull_box h;
    for (double b = -180; b <= 180; b += 7.5) {
        EXPECT_NEAR(mean_drift(h, 0.1, 0.5, b * deg).n_nm, 0.0, 1e-12);
    }
    // Waves from the port bow (travelling towards starboard and aft): the bow goes to starboard.
    const auto f = mean_drift(h, 0.1, 0.5, 150 * deg, 0.5);
    EXPECT_GT(f.n_nm, 0.0);
    EXPECT_GT(f.y_n, 0.0);
    EXPECT_LT(f.x_n, 0.0);
}

TEST(froude_krylov, helpers_are_stable_near_zero)
{
    EXPECT_DOUBLE_EQ(sinc(0.0), 1.0);
    for (double x : {1e-6, 1e-4, 1e-3, 0.1, 2.0}) {
        EXPECT_NEAR(sinc(x), std::sin(x) / x, 1e-15);
    }
    for (double k : {1e-8, 1e-5, 2e-4, 1e-2, 1.0, 5.0}) {
        const double h = 4.725;
        const auto g = test::gauss_legendre(30);
        const double quad
            = test::integrate([&](double s) { return s * std::sin(k * s); }, -h, h, 8, g);
        EXPECT_NEAR(first_moment_sin(k, h), quad, 1e-12 * std::max(1.0, std::abs(quad)));
    }
}

} // namespace
} // namespace harbour::waves
