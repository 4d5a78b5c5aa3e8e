// The JONSWAP sea: its significant wave height over a long record, its determinism, and its
// forces.

#include "harbour/waves/models.hpp"
#include "harbour/waves/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace harbour::waves {
namespace {

constexpr double pi = std::numbers::pi;

common::sim_time at_seconds(double s)
{
    return common::sim_time(common::sim_duration::from_seconds(s));
}

// 4 · standard deviation of ζ at one point over `duration` s sampled every dt s.
double significant_height(const wave_model& m, double x, double y, double duration, double dt)
{
    double sum = 0, sum2 = 0;
    const int n = static_cast<int>(duration / dt);
    for (int i = 0; i < n; ++i) {
        const double z = m.elevation(x, y, at_seconds(i * dt));
        sum += z;
        sum2 += z * z;
    }
    const double mean = sum / n;
    return 4.0 * std::sqrt(sum2 / n - mean * mean);
}

struct sea {
    double hs, tp, gamma;
    int components;
    std::uint64_t seed;
};

class jonswap_record : public ::testing::TestWithParam<sea> { };

TEST_P(jonswap_record, significant_wave_height_is_within_5_percent_of_hs)
{
    const auto s = GetParam();
    wave_params p;
    p.model = "irregular";
    p.hs_m = s.hs;
    p.tp_s = s.tp;
    p.gamma = s.gamma;
    p.components = s.components;
    p.seed = s.seed;
    const auto model = make_wave_model(p);
    // Two hours of record, 200 peak periods at the least.
    const double hs
        = significant_height(*model, 12.0, -7.0, std::max(7200.0, 200 * s.tp), s.tp / 20);
    EXPECT_NEAR(hs / s.hs, 1.0, 0.05) << "realised Hs " << hs << " m";
}

INSTANTIATE_TEST_SUITE_P(seas, jonswap_record,
    ::testing::Values(sea{0.2, 1.74, 3.3, 64, 1}, sea{0.2, 1.74, 3.3, 64, 2},
        sea{0.5, 3.0, 1.0, 100, 99}, sea{1.0, 6.0, 7.0, 200, 12345}));

TEST(jonswap, spectrum_integrates_to_hs_squared_over_16_and_peaks_at_tp)
{
    const jonswap_spectrum s(0.3, 2.5, 3.3);
    const double wp = 2 * pi / 2.5;
    double m0 = 0.0, best = 0.0, w_best = 0.0;
    const double dw = 1e-4;
    for (double w = 0.2 * wp; w < 30 * wp; w += dw) {
        const double d = s.density(w);
        m0 += d * dw;
        if (d > best) {
            best = d;
            w_best = w;
        }
    }
    EXPECT_NEAR(m0, 0.3 * 0.3 / 16, 1e-3 * 0.3 * 0.3 / 16);
    EXPECT_NEAR(w_best, wp, 1e-3);
}

TEST(jonswap, same_seed_gives_identical_forces_and_another_seed_does_not)
{
    wave_params p;
    p.model = "irregular";
    p.seed = 42;
    const auto a = make_wave_model(p), b = make_wave_model(p);
    p.seed = 43;
    const auto c = make_wave_model(p);
    bool differs = false;
    for (int i = 0; i < 200; ++i) {
        const ship_pose pose{0.3 * i, 0.1 * i, 0.2};
        const ship_velocity vel{1.0, 0.05, 0.01};
        const auto t = at_seconds(0.1 * i);
        const auto ra = a->evaluate(pose, vel, t), rb = b->evaluate(pose, vel, t),
                   rc = c->evaluate(pose, vel, t);
        EXPECT_EQ(ra.first_order.x_n, rb.first_order.x_n);
        EXPECT_EQ(ra.first_order.y_n, rb.first_order.y_n);
        EXPECT_EQ(ra.first_order.n_nm, rb.first_order.n_nm);
        EXPECT_EQ(ra.eta.surge_m, rb.eta.surge_m);
        EXPECT_EQ(ra.eta.sway_m, rb.eta.sway_m);
        EXPECT_EQ(ra.eta.yaw_rad, rb.eta.yaw_rad);
        EXPECT_EQ(ra.mean.x_n, rb.mean.x_n);
        differs = differs || ra.first_order.y_n != rc.first_order.y_n;
    }
    EXPECT_TRUE(differs);
}

TEST(jonswap, drift_is_that_of_the_sea_energy_and_first_order_forces_are_nonzero)
{
    const hull_box h;
    wave_params p;
    p.model = "irregular";
    p.hs_m = 0.2;
    const irregular_waves sea(p, h);
    double a2 = 0.0;
    for (const auto& c : sea.components()) {
        a2 += c.amplitude_m * c.amplitude_m;
    }
    // Σ a_i²/2 is the variance of ζ, close to Hs²/16 (99.6 % of the energy is in the band).
    EXPECT_NEAR(a2 / 2, p.hs_m * p.hs_m / 16, 0.03 * p.hs_m * p.hs_m / 16);
    const auto r = sea.evaluate({0, 0, 15 * pi / 180}, {1, 0, 0}, at_seconds(5));
    EXPECT_NEAR(r.mean.x_n, -0.5 * h.rho * h.g * a2 * p.reflection * h.breadth_m, 1e-6);
    double max_y = 0.0;
    for (int i = 0; i < 100; ++i) {
        max_y = std::max(
            max_y, std::abs(sea.evaluate({0, 0, 0.5}, {}, at_seconds(0.1 * i)).first_order.y_n));
    }
    EXPECT_GT(max_y, 100.0);
}

TEST(random_source, is_reproducible_and_uniform)
{
    random_source a(5), b(5), c(6);
    double sum = 0.0;
    const int n = 100000;
    bool differs = false;
    for (int i = 0; i < n; ++i) {
        const double x = a.uniform01();
        EXPECT_EQ(x, b.uniform01());
        differs = differs || x != c.uniform01();
        ASSERT_GE(x, 0.0);
        ASSERT_LT(x, 1.0);
        sum += x;
    }
    EXPECT_TRUE(differs);
    EXPECT_NEAR(sum / n, 0.5, 0.005);
}

} // namespace
} // namespace harbour::waves
