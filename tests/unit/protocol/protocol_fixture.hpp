#pragma once
// A simulated world for the run protocol's unit tests: a clock the test moves, a peer table with a
// plant, a commander, a wave provider and a logger whose matches the test can break, and helpers
// to build samples. No DDS, no threads, no sleeping.

#include "harbour/protocol/peers.hpp"
#include "harbour/protocol/types.hpp"

#include <chrono>
#include <numbers>
#include <string>

namespace harbour::protocol::test {

inline constexpr double deg = std::numbers::pi / 180.0;

inline peer_id make_id(std::uint8_t n)
{
    peer_id id{};
    id[0] = n;
    id[15] = n;
    return id;
}

struct sim_clock {
    wall_time now{std::chrono::seconds(1000)};
    void advance(double s) { now += seconds(s); }
};

// Who is who in the simulated domain.
struct world {
    peer_id plant = make_id(1);
    peer_id pilot = make_id(2);
    peer_id logger = make_id(3);
    peer_id wave = make_id(4);
    peer_table table{plant};

    presence announce(peer_id id, role r, const std::string& name)
    {
        presence p;
        p.id = id;
        p.name = name;
        p.roles = role_bit(r);
        return p;
    }

    // A participant leaves: no endpoint of the plant is matched with it any more.
    void leave(const peer_id& id)
    {
        namespace ep = endpoint;
        for (const auto bit : {ep::state_writer, ep::command_reader, ep::wave_reader,
                 ep::event_writer, ep::event_reader}) {
            std::vector<peer_id> keep;
            for (const auto& m : table.own_matches()) {
                if ((m.endpoints & bit) != 0 && m.peer != id) {
                    keep.push_back(m.peer);
                }
            }
            table.set_own(bit, keep);
        }
    }

    // Every link of a run up, both ways: plant ⇄ pilot, plant ⇄ wave, and the logger hearing
    // all three.
    void link_all()
    {
        namespace ep = endpoint;
        table.set_own(ep::state_writer, {pilot, logger, wave});
        table.set_own(ep::command_reader, {pilot});
        table.set_own(ep::wave_reader, {wave});
        table.set_own(ep::event_writer, {pilot, logger, wave});
        auto p = announce(pilot, role::commander, "pilot");
        p.matches = {{plant, ep::state_reader | ep::command_writer}, {logger, ep::command_writer}};
        table.announce(p);
        auto l = announce(logger, role::logger, "logger");
        l.matches
            = {{plant, ep::state_reader}, {pilot, ep::command_reader}, {wave, ep::wave_reader}};
        table.announce(l);
        auto w = announce(wave, role::wave, "wave");
        w.matches = {{plant, ep::state_reader | ep::wave_writer}, {logger, ep::wave_writer}};
        table.announce(w);
    }
};

inline run_control start_of(std::uint32_t run_id, double heading_deg = 0.0,
    step_mode mode = step_mode::lockstep, sea_condition sea = sea_condition::calm)
{
    run_control rc;
    rc.vessel = "boat1";
    rc.run_id = run_id;
    rc.action = run_action::start;
    rc.initial.psi = heading_deg * deg;
    rc.condition = sea;
    rc.mode = mode;
    rc.time_limit_s = 400.0;
    rc.step_timeout_s = 2.0;
    rc.commander = "pilot";
    if (sea == sea_condition::waves) {
        rc.waves.model = "regular";
    }
    return rc;
}

inline command_sample command_for(const state_sample& s, double rudder_rad, double rpm)
{
    command_sample c;
    c.vessel = s.vessel;
    c.run_id = s.run_id;
    c.step = s.step;
    c.t_s = s.t_s;
    c.c = {rudder_rad, rpm};
    return c;
}

inline run_event event_of(const state_sample& s, event_kind kind, const std::string& origin)
{
    run_event e;
    e.vessel = s.vessel;
    e.run_id = s.run_id;
    e.kind = kind;
    e.step = s.step;
    e.t_s = s.t_s;
    e.s = s.s;
    e.origin = origin;
    return e;
}

} // namespace harbour::protocol::test
