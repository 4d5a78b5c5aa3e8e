// plant_model agrees with an independent implementation of the model of docs/model.md within
// 1 cm and 0.01° over 150 s of arbitrary commands.
//
// The reference below shares no code and no formulation with libs/dynamics: its constants are
// typed in from the paper's Tables 1–2 and docs/model.md's calibration, the equations of motion
// are Fossen's matrix form M ν̇ + C_RB(ν) ν = τ solved numerically with Eigen (3×3 LU), the hull
// forces are Eq. (2) in its printed non-dimensional form (v' = v/U, r' = rL/U, times ½ρL²U²; U > 0
// is ensured by keeping the propellers turning), the kinematics a rotation matrix, and its own RK4
// at h = 0.001 s.

#include "harbour/dynamics/model.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace {

constexpr double pi = std::numbers::pi;

struct reference_boat {
    // The paper's boat (docs/model.md), typed in again on purpose.
    const double rho = 1025.0, L = 9.45, nabla = 5.172, xg = -1.77;
    const double m = rho * nabla;
    const double iz = m * std::pow(0.25 * L, 2);
    const double kt = 13.5e-5 * 0.4826 * m * (1.0 - 0.2) / (1.0 * 1.0 * 1.0);
    const double xp = -L / 2.0;
    Eigen::Matrix3d M;

    reference_boat()
    {
        M << m, 0, 0, //
            0, m, m * xg, //
            0, m * xg, iz + m * xg * xg;
    }

    // η = (x, y, ψ), ν = (u, v, r); returns d/dt of the 6-vector (η, ν).
    Eigen::Matrix<double, 6, 1> rate(
        const Eigen::Matrix<double, 6, 1>& s, double delta, double n) const
    {
        const double psi = s(2), u = s(3), v = s(4), r = s(5);
        const double U = std::sqrt(u * u + v * v);
        const double up = u / U, vp = v / U, rp = r * L / U; // non-dimensional
        const double q = 0.5 * rho * L * L * U * U;
        const double X = q
            * (-6.92e-3 * up * std::abs(up) - 1.84e-2 * vp * vp - 4.71e-2 * rp * rp
                + 4.69e-2 * vp * rp);
        const double Y = q
            * (-3.46e-2 * vp - 3.70e-2 * vp * std::abs(vp) + 2.27e-2 * rp
                - 1.05e-2 * rp * std::abs(rp) - 1.56e-2 * std::abs(vp) * rp
                + 2.91e-3 * vp * std::abs(rp));
        const double N = q * L
            * (-9.70e-3 * vp - 1.04e-2 * vp * std::abs(vp) - 3.05e-3 * rp
                - 2.79e-3 * rp * std::abs(rp) - 3.70e-2 * std::abs(vp) * rp
                + 8.08e-3 * vp * std::abs(rp));
        // Two outboards, thrust each k_T n, vectored by δ, at x_P.
        const double T = 2.0 * kt * n;
        Eigen::Vector3d tau(
            X + T * std::cos(delta), Y + T * std::sin(delta), N + xp * T * std::sin(delta));
        Eigen::Matrix3d C;
        C << 0, 0, -m * (xg * r + v), //
            0, 0, m * u, //
            m * (xg * r + v), -m * u, 0;
        const Eigen::Vector3d nu(u, v, r);
        const Eigen::Vector3d nu_dot = M.partialPivLu().solve(tau - C * nu);
        Eigen::Matrix3d R;
        R << std::cos(psi), -std::sin(psi), 0, //
            std::sin(psi), std::cos(psi), 0, //
            0, 0, 1;
        Eigen::Matrix<double, 6, 1> d;
        d << R * nu, nu_dot;
        return d;
    }

    Eigen::Matrix<double, 6, 1> rk4(
        Eigen::Matrix<double, 6, 1> s, double delta, double n, double duration, double h) const
    {
        const int steps = static_cast<int>(std::lround(duration / h));
        for (int i = 0; i < steps; ++i) {
            const auto k1 = rate(s, delta, n);
            const auto k2 = rate(s + 0.5 * h * k1, delta, n);
            const auto k3 = rate(s + 0.5 * h * k2, delta, n);
            const auto k4 = rate(s + h * k3, delta, n);
            s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        return s;
    }
};

TEST(CrossCheck, AgreesWithAnIndependentImplementationOver150s)
{
    const reference_boat ref;
    harbour::dynamics::plant_model model{harbour::dynamics::ship_params{}};
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> rudder_deg(-35.0, 35.0);
    std::uniform_real_distribution<double> rpm(300.0, 1200.0);
    std::uniform_int_distribution<int> hold_steps(5, 60); // each command held 0.5–6 s

    harbour::dynamics::state s{2.0, -1.0, 0.5, 0.8, 0.05, 0.01};
    Eigen::Matrix<double, 6, 1> e;
    e << s.x, s.y, s.psi, s.u, s.v, s.r;
    double delta = 0.0, n = 0.0;
    int left = 0;
    double worst_pos = 0.0, worst_psi_deg = 0.0, min_speed = 1e9;
    for (int k = 0; k < 1500; ++k) { // 150 s at Δt = 0.1 s
        if (left-- == 0) {
            delta = rudder_deg(rng) * pi / 180.0;
            n = rpm(rng);
            left = hold_steps(rng);
        }
        s = model.step(s, {delta, n}, {}, 0.1, 10); // h = 0.01 s
        e = ref.rk4(e, delta, n, 0.1, 0.001);
        worst_pos = std::max(worst_pos, std::hypot(s.x - e(0), s.y - e(1)));
        worst_psi_deg = std::max(worst_psi_deg, std::fabs(s.psi - e(2)) * 180.0 / pi);
        min_speed = std::min(min_speed, std::hypot(e(3), e(4)));
    }
    EXPECT_LT(worst_pos, 0.01) << "m";
    EXPECT_LT(worst_psi_deg, 0.01) << "deg";
    // Not trivially: the boat moved and turned a lot, and never stopped (U > 0 for Eq. 2).
    EXPECT_GT(std::hypot(s.x, s.y), 50.0);
    EXPECT_GT(min_speed, 0.2);
    RecordProperty("worst_position_error_m", std::to_string(worst_pos));
    RecordProperty("worst_heading_error_deg", std::to_string(worst_psi_deg));
    std::printf("cross-check over 150 s: worst position error %.3g m, heading %.3g deg\n",
        worst_pos, worst_psi_deg);
}

} // namespace
