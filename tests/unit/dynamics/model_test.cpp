// Behaviour of plant_model a user relies on: RK4's fourth order, exact port/starboard mirror
// symmetry, a coasting boat only slows, limits clamp and count, non-finite input is an error,
// the model is finite at rest, and the optional added mass behaves as inertia.

#include "harbour/common/error.hpp"
#include "harbour/dynamics/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace {

using harbour::common::domain_error;
using harbour::dynamics::body_force;
using harbour::dynamics::command;
using harbour::dynamics::plant_model;
using harbour::dynamics::ship_params;
using harbour::dynamics::state;

constexpr double deg = std::numbers::pi / 180.0;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

double distance(const state& a, const state& b)
{
    // Position error (m) plus heading error as arc length at L (m): the quantities a user sees.
    return std::hypot(a.x - b.x, a.y - b.y) + 9.45 * std::fabs(a.psi - b.psi);
}

// A hard manoeuvre in which u, v and r keep their signs (so |v|, |r| and U are smooth along the
// path and RK4's order is not spoilt by a kink): a tightening port turn with a sway drift.
TEST(Rk4, FourthOrderConvergence)
{
    plant_model model{ship_params{}};
    const state s0{0.0, 0.0, 0.3, 1.5, 0.15, -3.0 * deg};
    const command c{30.0 * deg, 1000.0};
    const double t_end = 20.0;
    // Fine-step reference: h = 0.25 ms (80000 substeps); its own error is ~1e-16 m.
    const state fine = model.step(s0, c, {}, t_end, 80000);
    ASSERT_GT(fine.v, 0.0);
    ASSERT_LT(fine.r, 0.0);
    std::vector<double> errors;
    for (int n : {200, 400, 800, 1600}) { // h = 0.1, 0.05, 0.025, 0.0125 s
        errors.push_back(distance(model.step(s0, c, {}, t_end, n), fine));
    }
    for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
        const double ratio = errors[i] / errors[i + 1];
        EXPECT_GT(ratio, 15.0) << "h halved from " << t_end / (200 << i) << " s: errors "
                               << errors[i] << " → " << errors[i + 1];
        EXPECT_LT(ratio, 17.5) << "h halved from " << t_end / (200 << i) << " s: errors "
                               << errors[i] << " → " << errors[i + 1];
    }
    // And the default h = 0.01 s is far inside the 1 cm bar.
    EXPECT_LT(distance(model.step(s0, c, {}, t_end, 2000), fine), 1e-6);
}

state mirrored(const state& s)
{
    return state{s.x, -s.y, -s.psi, s.u, -s.v, -s.r};
}

// δ → −δ (and a mirrored start and wave force) mirrors y, ψ, v, r: bit for bit, since the
// arithmetic uses only operations that commute exactly with negation (docs/model.md).
TEST(Symmetry, PortStarboardMirrorIsExact)
{
    plant_model model{ship_params{}};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> rudder(-35.0 * deg, 35.0 * deg);
    std::uniform_real_distribution<double> rpm(0.0, 1200.0);
    std::uniform_real_distribution<double> force(-200.0, 200.0);
    state a{3.0, 1.25, 0.4, 0.8, -0.2, 2.0 * deg};
    state b = mirrored(a);
    command c;
    body_force f;
    for (int k = 0; k < 1500; ++k) { // 150 s, a new random command every second
        if (k % 10 == 0) {
            c = {rudder(rng), rpm(rng)};
            f = {force(rng), force(rng), 10.0 * force(rng)};
        }
        a = model.step(a, c, f, 0.1, 10);
        b = model.step(b, {-c.rudder_rad, c.rpm}, {f.x_n, -f.y_n, -f.n_nm}, 0.1, 10);
        ASSERT_EQ(b.x, a.x) << "step " << k;
        ASSERT_EQ(b.y, -a.y) << "step " << k;
        ASSERT_EQ(b.psi, -a.psi) << "step " << k;
        ASSERT_EQ(b.u, a.u) << "step " << k;
        ASSERT_EQ(b.v, -a.v) << "step " << k;
        ASSERT_EQ(b.r, -a.r) << "step " << k;
    }
    // The trajectory really went somewhere asymmetric (else the test proves nothing).
    EXPECT_GT(std::fabs(a.y), 1.0);
    EXPECT_GT(std::fabs(a.psi), 0.1);
}

// Straight ahead, a symmetric hull gives exactly no sway or yaw.
TEST(Symmetry, StraightAheadStaysStraight)
{
    plant_model model{ship_params{}};
    state s{};
    for (int k = 0; k < 600; ++k) {
        s = model.step(s, {0.0, 900.0}, {}, 0.1, 10);
    }
    EXPECT_EQ(s.y, 0.0);
    EXPECT_EQ(s.psi, 0.0);
    EXPECT_EQ(s.v, 0.0);
    EXPECT_EQ(s.r, 0.0);
    EXPECT_GT(s.x, 60.0);
}

// rpm 0: the boat only slows down. Straight: u falls monotonically and never reverses. From the
// steady turns a docking pilot uses (|δ| ≤ 20°), the speed over ground and the kinetic energy
// fall at every step. In a full-lock (35°) turn the paper's coefficients drive the midship
// point astern, where their even surge terms push rather than brake (docs/model.md,
// "Passivity"): the speed over ground rises by up to 6.5 % for a second, then decays for good.
TEST(Coasting, OnlySlows)
{
    plant_model model{ship_params{}};
    state s{0, 0, 0, 2.0, 0, 0};
    for (int k = 0; k < 1200; ++k) {
        const state next = model.step(s, {0.0, 0.0}, {}, 0.1, 10);
        ASSERT_LT(next.u, s.u) << "t = " << 0.1 * k;
        ASSERT_GT(next.u, 0.0) << "quadratic drag never reverses the boat";
        ASSERT_GT(next.x, s.x);
        s = next;
    }
    EXPECT_LT(s.u, 0.2);

    const ship_params p;
    const double m = p.mass_kg(), mxg = m * p.x_g_m, iz = p.izz() + m * p.x_g_m * p.x_g_m;
    // Kinetic energy ½ νᵀ M ν of the rigid body about midship (J).
    const auto energy = [&](const state& a) {
        return 0.5 * (m * a.u * a.u + m * a.v * a.v + 2.0 * mxg * a.v * a.r + iz * a.r * a.r);
    };
    for (double rudder_deg : {5.0, -10.0, 20.0, 35.0}) {
        for (double rpm : {300.0, 600.0, 1200.0}) {
            state c{};
            for (int k = 0; k < 3000; ++k) {
                c = model.step(c, {rudder_deg * deg, rpm}, {}, 0.1, 10);
            }
            const double speed0 = std::hypot(c.u, c.v);
            double speed = speed0, e = energy(c), fastest = speed0;
            for (int k = 0; k < 1200; ++k) { // 120 s with the rudder held, engines off
                c = model.step(c, {rudder_deg * deg, 0.0}, {}, 0.1, 10);
                const double now = std::hypot(c.u, c.v), e_now = energy(c);
                if (std::fabs(rudder_deg) <= 20.0) {
                    ASSERT_LT(now, speed) << rudder_deg << " deg, " << rpm << " rpm, t " << 0.1 * k;
                    ASSERT_LT(e_now, e) << rudder_deg << " deg, " << rpm << " rpm, t " << 0.1 * k;
                }
                fastest = std::max(fastest, now);
                speed = now;
                e = e_now;
            }
            if (std::fabs(rudder_deg) <= 20.0) {
                EXPECT_EQ(fastest, speed0) << rudder_deg << " deg, " << rpm << " rpm";
                EXPECT_LT(speed, 0.2 * speed0) << rudder_deg << " deg, " << rpm << " rpm";
            } else {
                // Measured: +6.5 % at most, whatever the rpm (the equations are homogeneous).
                EXPECT_LT(fastest, 1.07 * speed0) << rudder_deg << " deg, " << rpm << " rpm";
                EXPECT_LT(speed, 0.35 * speed0) << rudder_deg << " deg, " << rpm << " rpm";
            }
        }
    }
}

TEST(Limits, CommandsBeyondLimitsAreClampedAndCounted)
{
    plant_model model{ship_params{}};
    const auto a = model.limit({50.0 * deg, 1500.0});
    EXPECT_TRUE(a.rudder_clamped);
    EXPECT_TRUE(a.rpm_clamped);
    EXPECT_DOUBLE_EQ(a.cmd.rudder_rad, 35.0 * deg);
    EXPECT_EQ(a.cmd.rpm, 1200.0);
    const auto b = model.limit({-50.0 * deg, -10.0});
    EXPECT_DOUBLE_EQ(b.cmd.rudder_rad, -35.0 * deg);
    EXPECT_EQ(b.cmd.rpm, 0.0);
    const auto inside = model.limit({10.0 * deg, 600.0});
    EXPECT_FALSE(inside.rudder_clamped || inside.rpm_clamped);
    EXPECT_EQ(inside.cmd.rpm, 600.0);

    // step() uses the clamped command (same trajectory as commanding the limit) and counts.
    plant_model ref{ship_params{}};
    state s{}, r{};
    for (int k = 0; k < 50; ++k) {
        s = model.step(s, {k < 20 ? 80.0 * deg : 5.0 * deg, k < 30 ? 5000.0 : 600.0}, {}, 0.1, 10);
        r = ref.step(r,
            {k < 20 ? model.params().lim.rudder_max_rad : 5.0 * deg, k < 30 ? 1200.0 : 600.0}, {},
            0.1, 10);
    }
    EXPECT_EQ(s.x, r.x);
    EXPECT_EQ(s.psi, r.psi);
    EXPECT_EQ(model.counters().commands, 50u);
    EXPECT_EQ(model.counters().rudder, 20u);
    EXPECT_EQ(model.counters().rpm, 30u);
    EXPECT_EQ(ref.counters().rudder, 0u);
    model.reset_counters();
    EXPECT_EQ(model.counters().commands, 0u);
}

TEST(Domain, NonFiniteInputIsAnErrorNotANanTrajectory)
{
    plant_model model{ship_params{}};
    const state ok{};
    for (double bad : {nan, inf, -inf}) {
        EXPECT_THROW(model.step({bad, 0, 0, 0, 0, 0}, {0, 600}, {}, 0.1, 10), domain_error);
        EXPECT_THROW(model.step({0, 0, 0, 0, 0, bad}, {0, 600}, {}, 0.1, 10), domain_error);
        EXPECT_THROW(model.step(ok, {bad, 600}, {}, 0.1, 10), domain_error);
        EXPECT_THROW(model.step(ok, {0, bad}, {}, 0.1, 10), domain_error);
        EXPECT_THROW(model.step(ok, {0, 600}, {0, bad, 0}, 0.1, 10), domain_error);
        EXPECT_THROW(model.step(ok, {0, 600}, {}, bad, 10), domain_error);
        EXPECT_THROW(model.derivative({0, 0, bad, 0, 0, 0}, {0, 0}, {}), domain_error);
        EXPECT_THROW(model.derivative(ok, {0, 0}, {0, 0, bad}), domain_error);
        EXPECT_THROW(model.limit({bad, 0}), domain_error);
    }
    EXPECT_THROW(model.step(ok, {0, 600}, {}, 0.0, 10), domain_error);
    EXPECT_THROW(model.step(ok, {0, 600}, {}, 0.1, 0), domain_error);
    // A finite but absurd force makes the integration blow up: reported, not returned.
    EXPECT_THROW(
        model.step({0, 0, 0, 1, 0, 0}, {0, 600}, {1e300, 1e300, 1e300}, 0.1, 10), domain_error);
    // Refused commands are not counted; the one applied before the blow-up is.
    EXPECT_EQ(model.counters().commands, 1u);
}

TEST(Domain, FiniteAtRest)
{
    plant_model model{ship_params{}};
    const auto still = model.derivative({}, {0.0, 0.0}, {});
    EXPECT_EQ(still.u, 0.0);
    EXPECT_EQ(still.v, 0.0);
    EXPECT_EQ(still.r, 0.0);
    const auto push = model.derivative({}, {20.0 * deg, 600.0}, {});
    const double thrust = 2.0 * model.params().k_t() * 600.0;
    EXPECT_NEAR(push.u, thrust * std::cos(20.0 * deg) / model.params().mass_kg(), 1e-12);
    EXPECT_GT(push.v, 0.0); // the stern is pushed to starboard
    EXPECT_LT(push.r, 0.0); // and the bow turns to port
    EXPECT_TRUE(std::isfinite(push.v) && std::isfinite(push.r));
}

TEST(Params, UnphysicalParametersAreRefused)
{
    auto with = [](auto edit) {
        ship_params p;
        edit(p);
        return p;
    };
    using harbour::common::input_error;
    EXPECT_THROW(plant_model(with([](ship_params& p) { p.displacement_m3 = -1; })), input_error);
    EXPECT_THROW(plant_model(with([](ship_params& p) { p.rho = 0; })), input_error);
    EXPECT_THROW(plant_model(with([](ship_params& p) { p.length_m = nan; })), input_error);
    EXPECT_THROW(plant_model(with([](ship_params& p) { p.izz_kgm2 = -5; })), input_error);
    EXPECT_THROW(plant_model(with([](ship_params& p) { p.added.y_vdot = -5; })), input_error);
    EXPECT_THROW(plant_model(with([](ship_params& p) { p.lim.rpm_min = 2000; })), input_error);
    EXPECT_THROW(plant_model(with([](ship_params& p) { p.prop.motors = 0; })), input_error);
    EXPECT_THROW(plant_model(with([](ship_params& p) { p.hull.nr = inf; })), input_error);
    EXPECT_NO_THROW(plant_model(ship_params{}));
}

// Added mass is inertia only: the boat accelerates and turns more slowly but settles at the
// same straight-line speed (the surge added mass does not enter the steady balance).
TEST(AddedMass, SlowsTheResponseNotTheSteadySpeed)
{
    ship_params heavy;
    heavy.added = {0.05 * heavy.mass_kg(), 0.6 * heavy.mass_kg(), 0.4 * heavy.izz()};
    plant_model base{ship_params{}};
    plant_model with_added{heavy};
    state a{}, b{};
    for (int k = 0; k < 100; ++k) {
        a = base.step(a, {0.0, 600.0}, {}, 0.1, 10);
        b = with_added.step(b, {0.0, 600.0}, {}, 0.1, 10);
    }
    EXPECT_LT(b.u, a.u);
    for (int k = 0; k < 3000; ++k) {
        a = base.step(a, {0.0, 600.0}, {}, 0.1, 10);
        b = with_added.step(b, {0.0, 600.0}, {}, 0.1, 10);
    }
    EXPECT_NEAR(b.u, a.u, 1e-9);
    // Turning: the first second of yaw is slower with the added yaw inertia.
    state ta{0, 0, 0, 1.0, 0, 0}, tb = ta;
    ta = base.step(ta, {30.0 * deg, 600.0}, {}, 1.0, 100);
    tb = with_added.step(tb, {30.0 * deg, 600.0}, {}, 1.0, 100);
    EXPECT_LT(std::fabs(tb.r), std::fabs(ta.r));
}

} // namespace
