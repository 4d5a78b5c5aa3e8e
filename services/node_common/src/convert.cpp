#include "harbour/node/convert.hpp"

#include <algorithm>
#include <cstring>

namespace harbour::node {

namespace {

protocol::event_kind kind_of(harbour_msg_EventKind k)
{
    switch (k) {
    case harbour_msg_EVENT_STARTED:
        return protocol::event_kind::started;
    case harbour_msg_EVENT_DOCKED:
        return protocol::event_kind::docked;
    case harbour_msg_EVENT_TIMEOUT:
        return protocol::event_kind::timeout;
    case harbour_msg_EVENT_ABORTED:
        return protocol::event_kind::aborted;
    case harbour_msg_EVENT_FAULT:
        return protocol::event_kind::fault;
    case harbour_msg_EVENT_STOPPED:
        return protocol::event_kind::stopped;
    case harbour_msg_EVENT_LOGGED:
        return protocol::event_kind::logged;
    }
    return protocol::event_kind::aborted;
}

harbour_msg_EventKind kind_of(protocol::event_kind k)
{
    switch (k) {
    case protocol::event_kind::started:
        return harbour_msg_EVENT_STARTED;
    case protocol::event_kind::docked:
        return harbour_msg_EVENT_DOCKED;
    case protocol::event_kind::timeout:
        return harbour_msg_EVENT_TIMEOUT;
    case protocol::event_kind::aborted:
        return harbour_msg_EVENT_ABORTED;
    case protocol::event_kind::fault:
        return harbour_msg_EVENT_FAULT;
    case protocol::event_kind::stopped:
        return harbour_msg_EVENT_STOPPED;
    case protocol::event_kind::logged:
        return harbour_msg_EVENT_LOGGED;
    }
    return harbour_msg_EVENT_ABORTED;
}

protocol::command_source source_of(harbour_msg_CommandSource s)
{
    switch (s) {
    case harbour_msg_COMMANDER_PILOT:
        return protocol::command_source::pilot;
    case harbour_msg_COMMANDER_ANN:
        return protocol::command_source::ann;
    case harbour_msg_COMMANDER_MANUAL:
        return protocol::command_source::manual;
    }
    return protocol::command_source::pilot;
}

harbour_msg_CommandSource source_of(protocol::command_source s)
{
    switch (s) {
    case protocol::command_source::pilot:
        return harbour_msg_COMMANDER_PILOT;
    case protocol::command_source::ann:
        return harbour_msg_COMMANDER_ANN;
    case protocol::command_source::manual:
        return harbour_msg_COMMANDER_MANUAL;
    }
    return harbour_msg_COMMANDER_PILOT;
}

protocol::state_source state_source_of(harbour_msg_StateSource s)
{
    switch (s) {
    case harbour_msg_SOURCE_SIMULATION:
        return protocol::state_source::simulation;
    case harbour_msg_SOURCE_GNSS:
        return protocol::state_source::gnss;
    case harbour_msg_SOURCE_REPLAY:
        return protocol::state_source::replay;
    }
    return protocol::state_source::simulation;
}

harbour_msg_StateSource state_source_of(protocol::state_source s)
{
    switch (s) {
    case protocol::state_source::simulation:
        return harbour_msg_SOURCE_SIMULATION;
    case protocol::state_source::gnss:
        return harbour_msg_SOURCE_GNSS;
    case protocol::state_source::replay:
        return harbour_msg_SOURCE_REPLAY;
    }
    return harbour_msg_SOURCE_SIMULATION;
}

template <std::size_t N> void copy_id(const std::string& s, char (&field)[N])
{
    dds::set_string(field, s);
}

} // namespace

waves::wave_params to_domain(const harbour_msg_WaveParams& m, std::uint64_t seed)
{
    waves::wave_params p;
    p.model = std::string(dds::get_string(m.model));
    p.amplitude_m = m.amplitude_m;
    // 0 selects the default λ/L; anything else (negative, NaN) goes to validation as it is.
    p.wavelength_m = m.wavelength_m;
    p.direction_rad = m.direction_rad;
    p.phase_rad = m.phase_rad;
    p.reflection = m.reflection;
    p.hs_m = m.hs_m;
    p.tp_s = m.tp_s;
    p.gamma = m.gamma;
    p.components = m.components > 100000 ? 100001 : static_cast<int>(m.components);
    p.table_path = std::string(dds::get_string(m.table_path));
    p.seed = seed;
    return p;
}

void to_wire(const waves::wave_params& p, harbour_msg_WaveParams& m)
{
    dds::set_string(m.model, p.model);
    m.amplitude_m = p.amplitude_m;
    m.wavelength_m = p.wavelength_m;
    m.direction_rad = p.direction_rad;
    m.phase_rad = p.phase_rad;
    m.reflection = p.reflection;
    m.hs_m = p.hs_m;
    m.tp_s = p.tp_s;
    m.gamma = p.gamma;
    m.components = p.components > 0 ? static_cast<std::uint32_t>(p.components) : 0u;
    dds::set_string(m.table_path, p.table_path);
}

protocol::run_control to_domain(const harbour_msg_RunControl& m)
{
    protocol::run_control d;
    d.vessel = std::string(dds::get_string(m.vessel_id));
    d.run_id = m.run_id;
    d.action = m.action == harbour_msg_ACTION_STOP ? protocol::run_action::stop
        : m.action == harbour_msg_ACTION_RESET     ? protocol::run_action::reset
                                                   : protocol::run_action::start;
    d.initial = dynamics::state{m.x0, m.y0, m.psi0, m.u0, m.v0, m.r0};
    d.condition = m.condition == harbour_msg_CONDITION_WAVES ? protocol::sea_condition::waves
                                                             : protocol::sea_condition::calm;
    d.waves = to_domain(m.waves, m.seed);
    d.seed = m.seed;
    d.dt_s = m.dt;
    d.substeps = m.substeps > 100000 ? 100001 : static_cast<int>(m.substeps);
    d.mode = m.mode == harbour_msg_MODE_REALTIME ? protocol::step_mode::realtime
                                                 : protocol::step_mode::lockstep;
    d.warp = m.warp;
    d.time_limit_s = m.time_limit_s;
    d.step_timeout_s = m.step_timeout_s;
    d.commander = std::string(dds::get_string(m.commander));
    return d;
}

void to_wire(const protocol::run_control& d, harbour_msg_RunControl& m)
{
    m = harbour_msg_RunControl{};
    copy_id(d.vessel, m.vessel_id);
    m.run_id = d.run_id;
    m.action = d.action == protocol::run_action::stop ? harbour_msg_ACTION_STOP
        : d.action == protocol::run_action::reset     ? harbour_msg_ACTION_RESET
                                                      : harbour_msg_ACTION_START;
    m.x0 = d.initial.x;
    m.y0 = d.initial.y;
    m.psi0 = d.initial.psi;
    m.u0 = d.initial.u;
    m.v0 = d.initial.v;
    m.r0 = d.initial.r;
    if (d.condition == protocol::sea_condition::waves) {
        m.condition = harbour_msg_CONDITION_WAVES;
        to_wire(d.waves, m.waves);
    } else {
        m.condition = harbour_msg_CONDITION_CALM;
        dds::set_string(m.waves.model, "calm");
    }
    m.seed = d.seed;
    m.dt = d.dt_s;
    m.substeps = d.substeps > 0 ? static_cast<std::uint32_t>(d.substeps) : 0u;
    m.mode = d.mode == protocol::step_mode::realtime ? harbour_msg_MODE_REALTIME
                                                     : harbour_msg_MODE_LOCKSTEP;
    m.warp = d.warp;
    m.time_limit_s = d.time_limit_s;
    m.step_timeout_s = d.step_timeout_s;
    copy_id(d.commander, m.commander);
}

protocol::goal_sample to_domain(const harbour_msg_DockingGoal& m)
{
    return protocol::goal_sample{std::string(dds::get_string(m.vessel_id)), m.run_id,
        guidance::docking_goal{
            m.x, m.y, m.psi, m.tolerance, m.tolerance_x, m.tolerance_y, m.tolerance_psi}};
}

void to_wire(const protocol::goal_sample& d, harbour_msg_DockingGoal& m)
{
    m = harbour_msg_DockingGoal{};
    copy_id(d.vessel, m.vessel_id);
    m.run_id = d.run_id;
    m.x = d.goal.x_m;
    m.y = d.goal.y_m;
    m.psi = d.goal.psi_rad;
    m.tolerance = d.goal.tolerance;
    m.tolerance_x = d.goal.tolerance_x_m;
    m.tolerance_y = d.goal.tolerance_y_m;
    m.tolerance_psi = d.goal.tolerance_psi_rad;
}

protocol::state_sample to_domain(const harbour_msg_ShipState& m)
{
    protocol::state_sample d;
    d.vessel = std::string(dds::get_string(m.vessel_id));
    d.run_id = m.run_id;
    d.step = m.step;
    d.t_s = m.t;
    d.s = dynamics::state{m.x, m.y, m.psi, m.u, m.v, m.r};
    d.source = state_source_of(m.source);
    d.valid = m.valid;
    d.lat_deg = m.lat_deg;
    d.lon_deg = m.lon_deg;
    d.fix_quality = m.fix_quality;
    d.measured_ns = m.measured_ns;
    d.h_accuracy_m = m.h_accuracy_m;
    d.datum_lat_deg = m.datum_lat_deg;
    d.datum_lon_deg = m.datum_lon_deg;
    return d;
}

void to_wire(const protocol::state_sample& d, harbour_msg_ShipState& m)
{
    m = harbour_msg_ShipState{};
    copy_id(d.vessel, m.vessel_id);
    m.run_id = d.run_id;
    m.step = d.step;
    m.t = d.t_s;
    m.x = d.s.x;
    m.y = d.s.y;
    m.psi = d.s.psi;
    m.u = d.s.u;
    m.v = d.s.v;
    m.r = d.s.r;
    m.source = state_source_of(d.source);
    m.valid = d.valid;
    m.lat_deg = d.lat_deg;
    m.lon_deg = d.lon_deg;
    m.fix_quality = d.fix_quality;
    m.measured_ns = d.measured_ns;
    m.h_accuracy_m = d.h_accuracy_m;
    m.datum_lat_deg = d.datum_lat_deg;
    m.datum_lon_deg = d.datum_lon_deg;
}

protocol::command_sample to_domain(const harbour_msg_ShipCommand& m)
{
    protocol::command_sample d;
    d.vessel = std::string(dds::get_string(m.vessel_id));
    d.run_id = m.run_id;
    d.step = m.step;
    d.t_s = m.t;
    d.c = dynamics::command{m.rudder, m.rpm};
    d.source = source_of(m.source);
    return d;
}

void to_wire(const protocol::command_sample& d, harbour_msg_ShipCommand& m)
{
    m = harbour_msg_ShipCommand{};
    copy_id(d.vessel, m.vessel_id);
    m.run_id = d.run_id;
    m.step = d.step;
    m.t = d.t_s;
    m.rudder = d.c.rudder_rad;
    m.rpm = d.c.rpm;
    m.source = source_of(d.source);
}

protocol::wave_sample to_domain(const harbour_msg_WaveForce& m)
{
    protocol::wave_sample d;
    d.vessel = std::string(dds::get_string(m.vessel_id));
    d.run_id = m.run_id;
    d.step = m.step;
    d.t_s = m.t;
    d.mean = dynamics::body_force{m.x_n, m.y_n, m.n_nm};
    d.eta_surge_m = m.eta_surge_m;
    d.eta_sway_m = m.eta_sway_m;
    d.eta_yaw_rad = m.eta_yaw_rad;
    return d;
}

void to_wire(const protocol::wave_sample& d, harbour_msg_WaveForce& m)
{
    m = harbour_msg_WaveForce{};
    copy_id(d.vessel, m.vessel_id);
    m.run_id = d.run_id;
    m.step = d.step;
    m.t = d.t_s;
    m.x_n = d.mean.x_n;
    m.y_n = d.mean.y_n;
    m.n_nm = d.mean.n_nm;
    m.eta_surge_m = d.eta_surge_m;
    m.eta_sway_m = d.eta_sway_m;
    m.eta_yaw_rad = d.eta_yaw_rad;
}

protocol::run_event to_domain(const harbour_msg_RunEvent& m)
{
    protocol::run_event d;
    d.vessel = std::string(dds::get_string(m.vessel_id));
    d.run_id = m.run_id;
    d.kind = kind_of(m.kind);
    d.step = m.step;
    d.t_s = m.t;
    d.s = dynamics::state{m.x, m.y, m.psi, m.u, m.v, m.r};
    d.origin = std::string(dds::get_string(m.origin));
    d.reason = std::string(dds::get_string(m.reason));
    return d;
}

void to_wire(const protocol::run_event& d, harbour_msg_RunEvent& m)
{
    m = harbour_msg_RunEvent{};
    copy_id(d.vessel, m.vessel_id);
    m.run_id = d.run_id;
    m.kind = kind_of(d.kind);
    m.step = d.step;
    m.t = d.t_s;
    m.x = d.s.x;
    m.y = d.s.y;
    m.psi = d.s.psi;
    m.u = d.s.u;
    m.v = d.s.v;
    m.r = d.s.r;
    dds::set_string_truncated(m.origin, d.origin);
    dds::set_string_truncated(m.reason, d.reason);
}

protocol::presence to_domain(const harbour_msg_Presence& m)
{
    protocol::presence p;
    std::copy(std::begin(m.participant), std::end(m.participant), p.id.begin());
    p.name = std::string(dds::get_string(m.name));
    p.roles = m.roles;
    p.vessel = std::string(dds::get_string(m.vessel_id));
    p.endpoints = m.endpoints;
    const std::uint32_t n = std::min<std::uint32_t>(m.matches._length, 64);
    for (std::uint32_t i = 0; i < n && m.matches._buffer != nullptr; ++i) {
        protocol::peer_match pm;
        std::copy(std::begin(m.matches._buffer[i].peer), std::end(m.matches._buffer[i].peer),
            pm.peer.begin());
        pm.endpoints = m.matches._buffer[i].endpoints;
        p.matches.push_back(pm);
    }
    p.model_id = std::string(dds::get_string(m.model_id));
    p.model_version = m.model_version;
    return p;
}

void to_wire(const protocol::presence& p, std::vector<harbour_msg_PeerMatch>& buffer,
    harbour_msg_Presence& m)
{
    m = harbour_msg_Presence{};
    std::copy(p.id.begin(), p.id.end(), std::begin(m.participant));
    dds::set_string_truncated(m.name, p.name);
    m.roles = p.roles;
    copy_id(p.vessel, m.vessel_id);
    m.endpoints = p.endpoints;
    buffer.clear();
    for (const auto& pm : p.matches) {
        if (buffer.size() == 64) {
            break; // the IDL bound; a domain with more peers than that is not a harbour one
        }
        harbour_msg_PeerMatch w{};
        std::copy(pm.peer.begin(), pm.peer.end(), std::begin(w.peer));
        w.endpoints = pm.endpoints;
        buffer.push_back(w);
    }
    m.matches._maximum = static_cast<std::uint32_t>(buffer.size());
    m.matches._length = static_cast<std::uint32_t>(buffer.size());
    m.matches._buffer = buffer.data();
    m.matches._release = false;
    dds::set_string_truncated(m.model_id, p.model_id);
    m.model_version = p.model_version;
}

protocol::peer_id to_peer(const dds_guid_t& g)
{
    protocol::peer_id id{};
    static_assert(sizeof g.v == 16);
    std::memcpy(id.data(), g.v, 16);
    return id;
}

std::vector<protocol::peer_id> to_peers(const std::vector<dds_guid_t>& g)
{
    std::vector<protocol::peer_id> out;
    out.reserve(g.size());
    for (const auto& x : g) {
        out.push_back(to_peer(x));
    }
    return out;
}

} // namespace harbour::node
