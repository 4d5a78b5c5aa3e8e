// samples_fuzz_seeds OUT_DIR MODEL_JSON: writes the seed corpus of samples_fuzz into OUT_DIR.
// Every sample is built as the services build theirs (protocol values through node::to_wire, a
// ModelUpdate as the trainer fills one with MODEL_JSON, a model file harbour train wrote) and
// serialized by Cyclone (samples_codec.hpp). Each one is checked on the way: decoded the way the
// fuzzer decodes it and serialized again, it must give the same bytes, or nothing is written and
// the exit status is 1 (the fuzzer's decoding would not be what a reader does). Bad usage: 2.
//
// The seeds: one record of every kind alone; a lockstep run in calm water (the participants'
// presence, START, goal, states and commands, DOCKED); the same in regular and irregular waves
// (with the wave forces); a real-time run with the commander's writer lost; a model update
// answered by the controller; a run held for a stalled logger and one whose logger leaves; a
// STOP and a RESET; a wave table run.

#include "harbour/node/convert.hpp"
#include "samples_codec.hpp"

#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fz = harbour::fuzz;
namespace protocol = harbour::protocol;
namespace node = harbour::node;

constexpr protocol::peer_id id_of(std::uint8_t b)
{
    protocol::peer_id id{};
    for (auto& x : id) {
        x = b;
    }
    return id;
}
// As samples_fuzz.cpp: the plant, the pilot, the controller, the wave provider, a logger.
constexpr protocol::peer_id plant_id = id_of(0x11);
constexpr protocol::peer_id pilot_id = id_of(0x22);
constexpr protocol::peer_id controller_id = id_of(0x23);
constexpr protocol::peer_id wave_id = id_of(0x33);
constexpr protocol::peer_id logger_id = id_of(0x44);

constexpr const char* vessel = "boat1";
constexpr std::int64_t utc_start_ns = 1'700'000'000'000'000'000;

// Advance indices (samples_codec.cpp advance_of): 0 none, 3 100 ms, 5 1 s, 6 2.5 s, 7 10 s.
constexpr unsigned no_wait = 0, wait_100ms = 3, wait_1s = 5, wait_10s = 7;

class seed {
public:
    explicit seed(const fz::cdr_codec& codec)
        : codec_(codec)
    {
    }

    template <class T>
    seed& add(fz::sample_kind k, const T& m, unsigned advance = no_wait,
        fz::instance_state inst = fz::instance_state::alive)
    {
        const auto bytes = codec_.encode(k, &m);
        T back{};
        if (!codec_.decode(k, bytes, &back)) {
            throw std::runtime_error(std::string("a valid ") + fz::name_of(k)
                + " does not decode: the fuzzer's decoding is not a reader's");
        }
        const auto again = codec_.encode(k, &back);
        fz::cdr_codec::release(k, &back);
        if (again != bytes) {
            throw std::runtime_error(std::string("a ") + fz::name_of(k)
                + " does not serialize back to the same bytes after decoding");
        }
        fz::append_record(bytes_, k, inst, advance, bytes);
        return *this;
    }

    seed& state(const protocol::state_sample& s, unsigned advance = no_wait)
    {
        harbour_msg_ShipState m;
        node::to_wire(s, m);
        return add(fz::sample_kind::state, m, advance);
    }
    seed& command(const protocol::command_sample& c, unsigned advance = no_wait,
        fz::instance_state inst = fz::instance_state::alive)
    {
        harbour_msg_ShipCommand m;
        node::to_wire(c, m);
        return add(fz::sample_kind::command, m, advance, inst);
    }
    seed& wave(const protocol::wave_sample& w, unsigned advance = no_wait)
    {
        harbour_msg_WaveForce m;
        node::to_wire(w, m);
        return add(fz::sample_kind::wave, m, advance);
    }
    seed& control(const protocol::run_control& rc, unsigned advance = no_wait)
    {
        harbour_msg_RunControl m;
        node::to_wire(rc, m);
        return add(fz::sample_kind::control, m, advance);
    }
    seed& goal(const protocol::goal_sample& g, unsigned advance = no_wait)
    {
        harbour_msg_DockingGoal m;
        node::to_wire(g, m);
        return add(fz::sample_kind::goal, m, advance);
    }
    seed& event(const protocol::run_event& e, unsigned advance = no_wait)
    {
        harbour_msg_RunEvent m;
        node::to_wire(e, m);
        return add(fz::sample_kind::event, m, advance);
    }
    seed& presence(const protocol::presence& p, unsigned advance = no_wait,
        fz::instance_state inst = fz::instance_state::alive)
    {
        std::vector<harbour_msg_PeerMatch> buffer;
        harbour_msg_Presence m;
        node::to_wire(p, buffer, m);
        return add(fz::sample_kind::presence, m, advance, inst);
    }
    seed& model(const std::string& vessel_id, const std::string& model_id, std::uint32_t version,
        const std::string& json, unsigned advance = no_wait)
    {
        harbour_msg_ModelUpdate m{};
        harbour::dds::set_string(m.vessel_id, vessel_id);
        harbour::dds::set_string(m.model_id, model_id);
        m.version = version;
        m.train_mse = 0.12;
        m.test_mse = 0.15;
        std::string text = json; // the sample points into it while it is serialized
        m.model_json = text.data();
        return add(fz::sample_kind::model, m, advance);
    }

    const std::vector<std::uint8_t>& bytes() const { return bytes_; }

private:
    const fz::cdr_codec& codec_;
    std::vector<std::uint8_t> bytes_;
};

protocol::presence presence_of(const protocol::peer_id& id, const std::string& name,
    protocol::role r, std::vector<protocol::peer_match> matches)
{
    protocol::presence p;
    p.id = id;
    p.name = name;
    p.roles = protocol::role_bit(r);
    for (const auto& m : matches) {
        p.endpoints |= m.endpoints;
    }
    p.matches = std::move(matches);
    return p;
}

// Everyone a lockstep run of the plant needs, matched both ways with it and with each other
// (the plant's own side is set by the fuzzer).
void participants(seed& s)
{
    namespace ep = protocol::endpoint;
    const auto commander = [&](const protocol::peer_id& id, const char* name) {
        s.presence(presence_of(id, name, protocol::role::commander,
            {{plant_id, ep::state_reader | ep::command_writer | ep::event_writer},
                {logger_id, ep::command_writer | ep::event_writer}}));
    };
    commander(pilot_id, "pilot");
    commander(controller_id, "controller");
    s.presence(presence_of(wave_id, "wave", protocol::role::wave,
        {{plant_id, ep::state_reader | ep::wave_writer | ep::event_writer},
            {logger_id, ep::wave_writer}}));
    s.presence(presence_of(logger_id, "logger", protocol::role::logger,
        {{plant_id, ep::state_reader | ep::event_reader | ep::control_writer},
            {pilot_id, ep::command_reader | ep::event_reader},
            {controller_id, ep::command_reader | ep::event_reader}, {wave_id, ep::wave_reader}}));
}

protocol::run_control start(std::uint32_t run_id, const std::string& commander)
{
    protocol::run_control rc;
    rc.vessel = vessel;
    rc.run_id = run_id;
    rc.action = protocol::run_action::start;
    rc.initial = harbour::dynamics::state{0.0, 0.0, 0.3, 2.0, 0.0, 0.0};
    rc.seed = 7;
    rc.commander = commander;
    rc.waves.model = "calm";
    return rc;
}

protocol::goal_sample goal(std::uint32_t run_id)
{
    protocol::goal_sample g;
    g.vessel = vessel;
    g.run_id = run_id;
    g.goal.x_m = 75.0;
    g.goal.y_m = 35.0;
    g.goal.psi_rad = 0.2617993877991494;
    g.goal.tolerance = 0.05;
    return g;
}

protocol::state_sample state_at(std::uint32_t run_id, std::int64_t k, double dt = 0.1)
{
    protocol::state_sample s;
    s.vessel = vessel;
    s.run_id = run_id;
    s.step = k;
    s.t_s = static_cast<double>(k) * dt;
    const double t = s.t_s;
    s.s = harbour::dynamics::state{2.0 * t, 0.6 * t, 0.3, 2.0, 0.05, 0.01};
    return s;
}

protocol::command_sample command_at(std::uint32_t run_id, std::int64_t k,
    protocol::command_source src = protocol::command_source::pilot)
{
    protocol::command_sample c;
    c.vessel = vessel;
    c.run_id = run_id;
    c.step = k;
    c.t_s = static_cast<double>(k) * 0.1;
    c.c = harbour::dynamics::command{0.05, 600.0};
    c.source = src;
    return c;
}

protocol::wave_sample wave_at(std::uint32_t run_id, std::int64_t k)
{
    protocol::wave_sample w;
    w.vessel = vessel;
    w.run_id = run_id;
    w.step = k;
    w.t_s = static_cast<double>(k) * 0.1;
    w.mean = harbour::dynamics::body_force{-120.0, 35.0, 80.0};
    w.eta_surge_m = 0.02;
    w.eta_sway_m = -0.01;
    w.eta_yaw_rad = 0.003;
    return w;
}

protocol::run_event event_of(std::uint32_t run_id, protocol::event_kind kind, std::int64_t k,
    const std::string& origin, const std::string& reason)
{
    protocol::run_event e;
    e.vessel = vessel;
    e.run_id = run_id;
    e.kind = kind;
    e.step = k;
    e.t_s = static_cast<double>(k) * 0.1;
    e.s = state_at(run_id, k).s;
    e.origin = origin;
    e.reason = reason;
    return e;
}

// A lockstep exchange of `steps` steps: state k, (wave force k), command k.
void exchange(seed& s, std::uint32_t run_id, int steps, bool waves,
    protocol::command_source src = protocol::command_source::pilot)
{
    for (int k = 0; k < steps; ++k) {
        s.state(state_at(run_id, k), wait_100ms);
        if (waves) {
            s.wave(wave_at(run_id, k));
        }
        s.command(command_at(run_id, k, src));
    }
}

void write(const std::filesystem::path& dir, const std::string& name, const seed& s)
{
    std::ofstream out(dir / name, std::ios::binary);
    out.write(reinterpret_cast<const char*>(s.bytes().data()),
        static_cast<std::streamsize>(s.bytes().size()));
    if (!out) {
        throw std::runtime_error("cannot write " + (dir / name).string());
    }
}

void generate(const std::filesystem::path& dir, const std::string& model_json)
{
    const fz::cdr_codec codec;
    namespace ep = protocol::endpoint;

    // Every kind alone.
    write(dir, "one_state", seed(codec).state(state_at(1, 0)));
    write(dir, "one_command", seed(codec).command(command_at(1, 0)));
    write(dir, "one_wave", seed(codec).wave(wave_at(1, 0)));
    write(dir, "one_control", seed(codec).control(start(1, "pilot")));
    write(dir, "one_goal", seed(codec).goal(goal(1)));
    write(dir, "one_event",
        seed(codec).event(event_of(1, protocol::event_kind::docked, 3, "pilot", "")));
    write(dir, "one_model", seed(codec).model(vessel, "calm", 1, model_json));
    {
        seed s(codec);
        s.presence(presence_of(pilot_id, "pilot", protocol::role::commander,
            {{plant_id, ep::state_reader | ep::command_writer}}));
        write(dir, "one_presence", s);
    }

    // Lockstep in calm water, docked by the pilot.
    {
        seed s(codec);
        participants(s);
        s.control(start(1, "pilot")).goal(goal(1));
        exchange(s, 1, 4, false);
        s.event(event_of(1, protocol::event_kind::docked, 3, "pilot", ""));
        s.state(state_at(1, 4));
        write(dir, "lockstep_calm", s);
    }
    // Lockstep in regular waves.
    {
        seed s(codec);
        participants(s);
        auto rc = start(2, "pilot");
        rc.condition = protocol::sea_condition::waves;
        rc.waves = harbour::waves::wave_params{};
        rc.waves.model = "regular";
        rc.waves.amplitude_m = 0.3;
        rc.waves.wavelength_m = 4.7;
        rc.waves.direction_rad = 1.2;
        s.control(rc).goal(goal(2));
        exchange(s, 2, 4, true);
        s.event(event_of(2, protocol::event_kind::fault, 3, "pilot", "policy failed"));
        write(dir, "lockstep_regular_waves", s);
    }
    // Lockstep in irregular waves.
    {
        seed s(codec);
        participants(s);
        auto rc = start(3, "pilot");
        rc.condition = protocol::sea_condition::waves;
        rc.waves = harbour::waves::wave_params{};
        rc.waves.model = "irregular";
        rc.waves.hs_m = 0.4;
        rc.waves.tp_s = 3.0;
        rc.waves.components = 32;
        s.control(rc).goal(goal(3));
        exchange(s, 3, 3, true);
        write(dir, "lockstep_irregular_waves", s);
    }
    // A wave table on the provider's host.
    {
        seed s(codec);
        auto rc = start(4, "pilot");
        rc.condition = protocol::sea_condition::waves;
        rc.waves = harbour::waves::wave_params{};
        rc.waves.model = "table";
        rc.waves.table_path = "waves/forces.csv";
        s.control(rc).state(state_at(4, 0));
        write(dir, "table_waves", s);
    }
    // Real time, the controller answering with states stamped on the UTC clock; its writer is
    // lost, then time runs on.
    {
        seed s(codec);
        auto rc = start(5, "controller");
        rc.mode = protocol::step_mode::realtime;
        rc.warp = 1.0;
        s.control(rc).goal(goal(5));
        for (int k = 0; k < 4; ++k) {
            auto st = state_at(5, k);
            st.source = protocol::state_source::gnss;
            st.valid = protocol::valid_pose | protocol::valid_velocity | protocol::valid_geo;
            st.lat_deg = 59.43;
            st.lon_deg = 10.46;
            st.fix_quality = 4;
            st.measured_ns = utc_start_ns + 100'000'000 * (k + 1);
            st.h_accuracy_m = 0.02;
            s.state(st, wait_100ms);
            s.command(command_at(5, k, protocol::command_source::ann));
        }
        s.command(command_at(5, 4, protocol::command_source::ann), wait_100ms,
            fz::instance_state::not_alive);
        s.goal(goal(5), wait_1s);
        s.event(event_of(5, protocol::event_kind::docked, 12, "controller", ""), wait_1s);
        write(dir, "realtime_commander_lost", s);
    }
    // A model update for every vessel, then a lockstep run the controller answers with it.
    {
        seed s(codec);
        participants(s);
        s.model("", "calm", 1, model_json);
        s.control(start(6, "controller")).goal(goal(6));
        exchange(s, 6, 3, false, protocol::command_source::ann);
        s.model(vessel, "calm", 2, model_json);
        s.state(state_at(6, 3), wait_100ms);
        write(dir, "model_update_controller", s);
    }
    // A run held while its logger stalls, then aborted when the logger leaves; a START that
    // never gets ready and times out.
    {
        seed s(codec);
        participants(s);
        s.control(start(7, "pilot")).goal(goal(7));
        exchange(s, 7, 2, false);
        s.presence(presence_of(logger_id, "logger", protocol::role::logger, {}), wait_1s,
            fz::instance_state::not_alive);
        s.goal(goal(7), wait_10s);
        s.presence(presence_of(logger_id, "logger", protocol::role::logger, {}), wait_1s,
            fz::instance_state::gone);
        s.control(start(8, "pilot"), wait_1s);
        s.goal(goal(8), wait_10s);
        write(dir, "logger_stalled_then_gone", s);
    }
    // A commander that never answers (ABORTED), then STOP and RESET.
    {
        seed s(codec);
        participants(s);
        s.control(start(9, "pilot")).goal(goal(9));
        s.state(state_at(9, 0), wait_10s);
        auto stop = start(10, "pilot");
        s.control(stop, wait_1s);
        stop.action = protocol::run_action::stop;
        s.control(stop, wait_100ms);
        stop.action = protocol::run_action::reset;
        s.control(stop, wait_100ms);
        write(dir, "abort_stop_reset", s);
    }
}

} // namespace

int main(int argc, char** argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: samples_fuzz_seeds OUT_DIR MODEL_JSON\n");
        return 2;
    }
    std::ifstream in(argv[2], std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "samples_fuzz_seeds: cannot read the model file %s\n", argv[2]);
        return 2;
    }
    const std::string model_json(
        (std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
        std::filesystem::create_directories(argv[1]);
        generate(argv[1], model_json);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "samples_fuzz_seeds: %s\n", e.what());
        return 1;
    }
    return 0;
}
