// The paper's 3-DOF model and its RK4 integrator. docs/model.md derives every line.
//
// Hot path (derivative_ and the RK4 loop): plain doubles, every constant precomputed in the
// constructor, the propulsion and external force folded into three constants once per step
// (zero-order hold), no allocation, no virtual call.

#include "harbour/dynamics/model.hpp"

#include "harbour/common/error.hpp"

#include <cmath>
#include <string>

namespace harbour::dynamics {

namespace {

bool finite(double a)
{
    return std::isfinite(a);
}

void require(bool ok, const std::string& what)
{
    if (!ok) {
        throw common::input_error("ship parameters: " + what);
    }
}

void require_finite(double a, const char* name)
{
    require(finite(a), std::string(name) + " is not finite");
}

void check_finite(const state& s, const char* where)
{
    if (!(finite(s.x) && finite(s.y) && finite(s.psi) && finite(s.u) && finite(s.v)
            && finite(s.r))) {
        throw common::domain_error(std::string(where) + ": state is not finite (x "
            + std::to_string(s.x) + ", y " + std::to_string(s.y) + ", psi " + std::to_string(s.psi)
            + ", u " + std::to_string(s.u) + ", v " + std::to_string(s.v) + ", r "
            + std::to_string(s.r) + ")");
    }
}

void check_finite(const command& c, const char* where)
{
    if (!(finite(c.rudder_rad) && finite(c.rpm))) {
        throw common::domain_error(std::string(where) + ": command is not finite (rudder "
            + std::to_string(c.rudder_rad) + " rad, rpm " + std::to_string(c.rpm) + ")");
    }
}

void check_finite(const body_force& f, const char* where)
{
    if (!(finite(f.x_n) && finite(f.y_n) && finite(f.n_nm))) {
        throw common::domain_error(std::string(where) + ": external force is not finite (X "
            + std::to_string(f.x_n) + " N, Y " + std::to_string(f.y_n) + " N, N "
            + std::to_string(f.n_nm) + " N·m)");
    }
}

void validate(const ship_params& p)
{
    const double scalars[]
        = {p.rho, p.g, p.length_m, p.breadth_m, p.draft_m, p.displacement_m3, p.x_g_m, p.izz_kgm2};
    const char* names[] = {"rho", "g", "length", "breadth", "draft", "displacement", "x_g", "izz"};
    for (int i = 0; i < 8; ++i) {
        require_finite(scalars[i], names[i]);
    }
    require(p.rho > 0.0, "water density must be > 0");
    require(p.length_m > 0.0, "length must be > 0");
    require(p.breadth_m > 0.0, "breadth must be > 0");
    require(p.draft_m > 0.0, "draft must be > 0");
    require(p.displacement_m3 > 0.0, "displacement (hence mass) must be > 0");
    require(p.izz_kgm2 >= 0.0, "izz must be >= 0 (0 selects m (0.25 L)^2)");
    const auto& h = p.hull;
    const double hull[] = {h.x0, h.xvv, h.xrr, h.xvr, h.yv, h.yvv, h.yr, h.yrr, h.yabsvr, h.yvabsr,
        h.nv, h.nvv, h.nr, h.nrr, h.nabsvr, h.nvabsr};
    for (double c : hull) {
        require_finite(c, "a hull coefficient");
    }
    require_finite(p.prop.pitch_m, "propeller pitch");
    require_finite(p.prop.apparent_slip, "apparent slip");
    require_finite(p.prop.ship_constant, "ship constant C");
    require_finite(p.prop.wake_factor, "wake factor");
    require_finite(p.prop.x_p_m, "x_p");
    require(p.prop.ship_constant != 0.0, "ship constant C must be non-zero");
    require(p.prop.wake_factor > 0.0, "wake factor must be > 0");
    require(p.prop.motors >= 1, "motors must be >= 1");
    require_finite(p.k_t(), "k_T");
    require(p.k_t() >= 0.0, "k_T must be >= 0 (check pitch and slip)");
    require_finite(p.lim.rudder_max_rad, "rudder limit");
    require_finite(p.lim.rpm_min, "rpm_min");
    require_finite(p.lim.rpm_max, "rpm_max");
    require(p.lim.rudder_max_rad >= 0.0, "rudder limit must be >= 0");
    require(p.lim.rpm_min <= p.lim.rpm_max, "rpm_min must be <= rpm_max");
    require_finite(p.added.x_udot, "added mass x_udot");
    require_finite(p.added.y_vdot, "added mass y_vdot");
    require_finite(p.added.n_rdot, "added mass n_rdot");
    require(p.added.x_udot >= 0.0 && p.added.y_vdot >= 0.0 && p.added.n_rdot >= 0.0,
        "added-mass terms must be >= 0 (they are -X_udot, -Y_vdot, -N_rdot)");
}

} // namespace

plant_model::plant_model(ship_params params)
    : params_(params)
{
    validate(params_);
    const ship_params& p = params_;
    const double m = p.mass_kg();
    const double length = p.length_m;
    const double half_rho = 0.5 * p.rho;
    length_ = length;
    force_scale_ = half_rho * length * length;
    moment_scale_ = force_scale_ * length;

    mass_surge_ = m + p.added.x_udot;
    mass_sway_ = m + p.added.y_vdot;
    m_xg_ = m * p.x_g_m;
    inv_mass_surge_ = 1.0 / mass_surge_;
    // Sway-yaw block of the mass matrix [[m+m_y, m x_G], [m x_G, I_zz + m x_G² + J_z]]; its
    // determinant is positive for any real hull (I_zz > 0), so the inverse always exists.
    const double a = mass_sway_;
    const double b = m_xg_;
    const double d = p.izz() + m * p.x_g_m * p.x_g_m + p.added.n_rdot;
    const double det = a * d - b * b;
    require(det > 0.0 && finite(det), "sway-yaw mass matrix is singular");
    inv_aa_ = d / det;
    inv_ab_ = -b / det;
    inv_bb_ = a / det;
    k_t_total_ = p.k_t() * static_cast<double>(p.prop.motors);
    x_p_ = p.prop.x_p_m;
}

applied_command plant_model::limit(const command& c) const
{
    check_finite(c, "plant_model::limit");
    applied_command out;
    out.cmd = c;
    const double dmax = params_.lim.rudder_max_rad;
    if (c.rudder_rad > dmax) {
        out.cmd.rudder_rad = dmax;
        out.rudder_clamped = true;
    } else if (c.rudder_rad < -dmax) {
        out.cmd.rudder_rad = -dmax;
        out.rudder_clamped = true;
    }
    if (c.rpm > params_.lim.rpm_max) {
        out.cmd.rpm = params_.lim.rpm_max;
        out.rpm_clamped = true;
    } else if (c.rpm < params_.lim.rpm_min) {
        out.cmd.rpm = params_.lim.rpm_min;
        out.rpm_clamped = true;
    }
    return out;
}

plant_model::held_force plant_model::hold(const command& c, const body_force& f) const
{
    // Eq. (3)-(4): every motor at the same rpm and angle, so the thrusts add; positive δ pushes
    // the stern to starboard (x_P < 0), i.e. turns the bow to port.
    const double thrust = k_t_total_ * c.rpm;
    const double side = thrust * std::sin(c.rudder_rad);
    return held_force{thrust * std::cos(c.rudder_rad) + f.x_n, side + f.y_n, x_p_ * side + f.n_nm};
}

state_rate plant_model::derivative_(const state& s, const held_force& h) const
{
    const double u = s.u;
    const double v = s.v;
    const double r = s.r;
    const double rl = r * length_; // r L (m/s), the dimensional form of r' U
    const double speed = std::sqrt(u * u + v * v);
    const double abs_v = std::fabs(v);
    const double abs_rl = std::fabs(rl);
    const auto& c = params_.hull;

    // Eq. (2) multiplied out by U² (docs/model.md): finite at U = 0, |v'|r' reading.
    const double x_h = force_scale_
        * (c.x0 * u * std::fabs(u) + c.xvv * v * v + c.xrr * rl * rl + c.xvr * v * rl);
    const double y_h = force_scale_
        * (c.yv * v * speed + c.yvv * v * abs_v + c.yr * rl * speed + c.yrr * rl * abs_rl
            + c.yabsvr * abs_v * rl + c.yvabsr * v * abs_rl);
    const double n_h = moment_scale_
        * (c.nv * v * speed + c.nvv * v * abs_v + c.nr * rl * speed + c.nrr * rl * abs_rl
            + c.nabsvr * abs_v * rl + c.nvabsr * v * abs_rl);

    // Eq. (1) in standard form with the inertial terms moved to the right-hand side.
    const double rhs_x = x_h + h.x + mass_sway_ * v * r + m_xg_ * r * r;
    const double rhs_y = y_h + h.y - mass_surge_ * u * r;
    const double rhs_n = n_h + h.n - m_xg_ * u * r;

    const double cos_psi = std::cos(s.psi);
    const double sin_psi = std::sin(s.psi);
    state_rate d;
    d.x = u * cos_psi - v * sin_psi;
    d.y = u * sin_psi + v * cos_psi;
    d.psi = r;
    d.u = rhs_x * inv_mass_surge_;
    d.v = inv_aa_ * rhs_y + inv_ab_ * rhs_n;
    d.r = inv_ab_ * rhs_y + inv_bb_ * rhs_n;
    return d;
}

state_rate plant_model::derivative(const state& s, const command& c, const body_force& f) const
{
    check_finite(s, "plant_model::derivative");
    check_finite(c, "plant_model::derivative");
    check_finite(f, "plant_model::derivative");
    const state_rate d = derivative_(s, hold(c, f));
    if (!(finite(d.x) && finite(d.y) && finite(d.psi) && finite(d.u) && finite(d.v)
            && finite(d.r))) {
        throw common::domain_error("plant_model::derivative: non-finite rate");
    }
    return d;
}

namespace {
inline state advance(const state& s, const state_rate& d, double h)
{
    return state{s.x + h * d.x, s.y + h * d.y, s.psi + h * d.psi, s.u + h * d.u, s.v + h * d.v,
        s.r + h * d.r};
}
} // namespace

state plant_model::step(
    const state& s, const command& c, const body_force& f, double dt_s, int substeps)
{
    check_finite(s, "plant_model::step");
    check_finite(f, "plant_model::step");
    if (!(finite(dt_s) && dt_s > 0.0)) {
        throw common::domain_error(
            "plant_model::step: dt must be finite and > 0 s, got " + std::to_string(dt_s));
    }
    if (substeps < 1) {
        throw common::domain_error(
            "plant_model::step: substeps must be >= 1, got " + std::to_string(substeps));
    }
    const applied_command a = limit(c); // throws on a non-finite command
    ++counters_.commands;
    counters_.rudder += a.rudder_clamped ? 1u : 0u;
    counters_.rpm += a.rpm_clamped ? 1u : 0u;

    const held_force held = hold(a.cmd, f);
    const double h = dt_s / static_cast<double>(substeps);
    const double half_h = 0.5 * h;
    const double sixth_h = h / 6.0;
    state x = s;
    for (int i = 0; i < substeps; ++i) {
        const state_rate k1 = derivative_(x, held);
        const state_rate k2 = derivative_(advance(x, k1, half_h), held);
        const state_rate k3 = derivative_(advance(x, k2, half_h), held);
        const state_rate k4 = derivative_(advance(x, k3, h), held);
        // Written so that negating every odd quantity negates the result bit for bit (the
        // mirror-symmetry test relies on it): only sums and products, no mixed-parity terms.
        x.x += sixth_h * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x);
        x.y += sixth_h * (k1.y + 2.0 * k2.y + 2.0 * k3.y + k4.y);
        x.psi += sixth_h * (k1.psi + 2.0 * k2.psi + 2.0 * k3.psi + k4.psi);
        x.u += sixth_h * (k1.u + 2.0 * k2.u + 2.0 * k3.u + k4.u);
        x.v += sixth_h * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v);
        x.r += sixth_h * (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r);
    }
    if (!(finite(x.x) && finite(x.y) && finite(x.psi) && finite(x.u) && finite(x.v)
            && finite(x.r))) {
        throw common::domain_error("plant_model::step: the integration diverged (non-finite "
                                   "state after a step of "
            + std::to_string(dt_s) + " s)");
    }
    return x;
}

} // namespace harbour::dynamics
