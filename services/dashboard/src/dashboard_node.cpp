// The dashboard's DDS side and its page protocol (docs/dashboard.md). Threads: the node loop
// (readers, the push/command timer) and the HTTP server's thread (page messages, opens); both
// work under the node's lock. Frames leave through http_server::broadcast/send, which only queue.

#include "harbour/dashboard/dashboard_node.hpp"

#include "harbour/dds/dds.hpp"
#include "harbour/logstore/reader.hpp"
#include "harbour/node/convert.hpp"
#include "harbour/node/presence.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <map>
#include <optional>

namespace harbour::dashboard {

namespace {
using clock = std::chrono::steady_clock;
using json = nlohmann::json;
// Text from the domain (a RunEvent's reason) need not be UTF-8: replaced, never thrown on.
constexpr auto bad_utf8 = json::error_handler_t::replace;

constexpr double rad_per_deg = 0.017453292519943295;
// The node's timer period: states are pushed and commands published on this grid (s).
constexpr auto tick = std::chrono::milliseconds(10);
// How long the stream readers' conditions rest after each take (s): a quarter of the push period.
constexpr auto batch = std::chrono::milliseconds(12);

const char* source_name(harbour_msg_StateSource s)
{
    switch (s) {
    case harbour_msg_SOURCE_SIMULATION:
        return "simulation";
    case harbour_msg_SOURCE_GNSS:
        return "gnss";
    case harbour_msg_SOURCE_REPLAY:
        return "replay";
    }
    return "unknown";
}

const char* source_name(harbour_msg_CommandSource s)
{
    switch (s) {
    case harbour_msg_COMMANDER_PILOT:
        return "pilot";
    case harbour_msg_COMMANDER_ANN:
        return "ann";
    case harbour_msg_COMMANDER_MANUAL:
        return "manual";
    }
    return "unknown";
}

bool terminal(harbour_msg_EventKind k)
{
    return k != harbour_msg_EVENT_STARTED && k != harbour_msg_EVENT_LOGGED;
}

double seconds(clock::duration d)
{
    return std::chrono::duration<double>(d).count();
}

// A refused page message: what() goes back to the page.
struct refusal : std::runtime_error {
    using std::runtime_error::runtime_error;
};

double number(const json& m, const char* key)
{
    const auto it = m.find(key);
    if (it == m.end() || !it->is_number()) {
        throw refusal(std::string("'") + key + "' must be a number");
    }
    const double v = it->get<double>();
    if (!std::isfinite(v)) {
        throw refusal(std::string("'") + key + "' must be finite");
    }
    return v;
}

std::optional<double> optional_number(const json& m, const char* key)
{
    if (!m.contains(key)) {
        return std::nullopt;
    }
    return number(m, key);
}

std::string text(const json& m, const char* key)
{
    const auto it = m.find(key);
    if (it == m.end() || !it->is_string()) {
        throw refusal(std::string("'") + key + "' must be a string");
    }
    return it->get<std::string>();
}

} // namespace

struct dashboard_node::impl {
    dashboard_options opt;
    dds::node n;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::topic<harbour_msg_ShipState> t_view;
    dds::topic<harbour_msg_ShipCommand> t_command;
    dds::topic<harbour_msg_ShipCommand> t_shadow;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::topic<harbour_msg_DockingGoal> t_goal;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::reader<harbour_msg_ShipState> r_state; // the state view
    std::optional<dds::reader<harbour_msg_ShipState>> r_full; // ShipState, --watch-states only
    std::optional<dds::reader<harbour_msg_ShipCommand>> r_command; // --watch-commands only
    dds::reader<harbour_msg_ShipCommand> r_shadow;
    dds::reader<harbour_msg_RunEvent> r_event;
    dds::reader<harbour_msg_DockingGoal> r_goal;
    dds::reader<harbour_msg_RunControl> r_control;
    dds::writer<harbour_msg_ShipCommand> w_command;
    dds::writer<harbour_msg_DockingGoal> w_goal;
    dds::writer<harbour_msg_RunControl> w_control;
    dds::read_condition c_state, c_shadow, c_event, c_goal, c_control;
    std::optional<dds::read_condition> c_command, c_full;
    node::presence_link presence;
    std::unique_ptr<http_server> http;
    dashboard_counters count;

    struct vessel {
        std::optional<harbour_msg_ShipState> state;
        clock::time_point state_arrived{};
        bool state_pending = false;
        clock::time_point last_push{};
        std::optional<harbour_msg_ShipCommand> command;
        bool command_pending = false;
        // Newest shadow command per commander source (pilot, ann, manual).
        std::array<std::optional<harbour_msg_ShipCommand>, 3> shadow;
        std::array<bool, 3> shadow_pending{};
        std::optional<json> goal;
        std::uint32_t max_run = 0; // highest run id seen for the vessel
        std::uint32_t run_id = 0; // the run this dashboard started and commands
        bool live = false; // that run has not ended
        std::optional<json> run; // the newest RunControl START seen, as its page message
        // The last run this dashboard started, to start again on reset.
        std::optional<protocol::run_control> last_start;
        std::optional<protocol::goal_sample> last_goal;
        bool restart_pending = false; // reset: start last_start again once the old run ended
        std::string mode = "manual";
        double rudder_rad = 0.0;
        double rpm = 0.0;
        bool active = false; // manual input within the dead-man time
        clock::time_point last_manual{};
        clock::time_point next_command{};
    };
    std::map<std::string, vessel> vessels;

    explicit impl(dashboard_options o)
        : opt(std::move(o))
        , n(opt.domain, opt.dds_config)
        , t_state(n.pp())
        , t_view(n.pp(), dds::state_view_topic_name)
        , t_command(n.pp())
        , t_shadow(n.pp(), dds::shadow_command_topic_name)
        , t_event(n.pp())
        , t_goal(n.pp())
        , t_control(n.pp())
        , r_state(n.pp(), t_view, dds::qos::monitor())
        , r_shadow(n.pp(), t_shadow, dds::qos::monitor())
        , r_event(n.pp(), t_event, dds::qos::events())
        , r_goal(n.pp(), t_goal, dds::qos::latched())
        , r_control(n.pp(), t_control, dds::qos::latched())
        , w_command(n.pp(), t_command, dds::qos::state_stream_nonblocking())
        , w_goal(n.pp(), t_goal, dds::qos::latched())
        , w_control(n.pp(), t_control, dds::qos::latched())
        , c_state(r_state)
        , c_shadow(r_shadow)
        , c_event(r_event)
        , c_goal(r_goal)
        , c_control(r_control)
        // A monitor only: never counted as a commander or a recorder a run waits for.
        , presence(n, opt.name, protocol::role_bit(protocol::role::monitor), "")
    {
        for (const auto& v : opt.vessels) {
            vessels[v];
        }
        // The streams are taken in batches, at most every batch period: a lockstep run's
        // thousands of samples a second would otherwise wake this process as often and take
        // CPU from the plant and its commander. The monitor readers keep the newest 8 per vessel.
        n.on_trigger(c_state, [this] {
            take_states(r_state);
            n.pause(c_state, clock::now() + batch);
        });
        if (opt.watch_states) {
            r_full.emplace(n.pp(), t_state, dds::qos::monitor());
            c_full.emplace(*r_full);
            n.on_trigger(*c_full, [this] {
                take_states(*r_full);
                n.pause(*c_full, clock::now() + batch);
            });
        }
        if (opt.watch_commands) {
            r_command.emplace(n.pp(), t_command, dds::qos::monitor());
            c_command.emplace(*r_command);
            n.on_trigger(*c_command, [this] {
                take_commands();
                n.pause(*c_command, clock::now() + batch);
            });
        }
        n.on_trigger(c_shadow, [this] {
            take_shadows();
            n.pause(c_shadow, clock::now() + batch);
        });
        n.on_trigger(c_event, [this] { take_events(); });
        n.on_trigger(c_goal, [this] { take_goals(); });
        n.on_trigger(c_control, [this] { take_controls(); });
        n.on_timer([this](clock::time_point now) { on_tick(now); },
            [] { return std::optional<clock::time_point>(clock::now() + tick); });

        http_callbacks cb;
        cb.on_open = [this](page_id id) {
            auto lock = n.lock();
            ++count.pages_opened;
            return greeting(id);
        };
        cb.on_message = [this](page_id id, std::string_view frame) {
            try {
                const json m = parse(frame);
                const std::string type = text(m, "type");
                if (type == "runs" || type == "replay") {
                    // Read without the node's lock: a long run takes a while to read and the
                    // DDS loop must not wait for it. The log is only read, never written.
                    std::string answer = type == "runs" ? runs_answer() : replay_answer(m);
                    http->send(id, std::move(answer));
                    auto lock = n.lock();
                    ++count.messages_in;
                    count.replays_sent += type == "replay" ? 1 : 0;
                    return;
                }
                auto lock = n.lock();
                handle(type, m);
                ++count.messages_in;
            } catch (const refusal& e) {
                auto lock = n.lock();
                refuse(id, e.what());
            } catch (const std::exception& e) {
                auto lock = n.lock();
                refuse(id, std::string("not accepted: ") + e.what());
            }
            n.wake();
        };
        cb.on_oversized = [this](page_id id, std::size_t bytes) {
            auto lock = n.lock();
            refuse(id,
                "frame of " + std::to_string(bytes) + " bytes refused (at most "
                    + std::to_string(opt.http.max_frame_bytes) + ")");
        };
        cb.on_close = [](page_id) {};
        http = std::make_unique<http_server>(opt.http, std::move(cb));
    }

    ~impl()
    {
        http->stop();
        n.close();
    }

    // Under the lock.
    void refuse(page_id id, const std::string& what)
    {
        ++count.refused;
        spdlog::warn("page {}: {}", id, what);
        http->send(id,
            json{{"type", "error"}, {"what", what}, {"refused", count.refused}}.dump(
                -1, ' ', false, bad_utf8));
    }

    json manual_json(const std::string& id, const vessel& v) const
    {
        return json{{"type", "manual"}, {"vessel", id}, {"rudder", v.rudder_rad},
            {"rpm", v.active ? v.rpm : 0.0}, {"active", v.active}, {"mode", v.mode}};
    }

    std::vector<std::string> greeting(page_id)
    {
        json names = json::array();
        for (const auto& [id, v] : vessels) {
            names.push_back(id);
        }
        std::vector<std::string> out;
        out.push_back(json{{"type", "hello"}, {"vessels", names},
            {"ship",
                {{"length_m", opt.ship.length_m}, {"beam_m", opt.ship.breadth_m},
                    {"rudder_max_rad", opt.ship.lim.rudder_max_rad},
                    {"rpm_min", opt.ship.lim.rpm_min}, {"rpm_max", opt.ship.lim.rpm_max}}},
            {"log", opt.db_path.empty() ? json(nullptr) : json(opt.db_path)}}
                          .dump(-1, ' ', false, bad_utf8));
        for (const auto& [id, v] : vessels) {
            out.push_back(manual_json(id, v).dump(-1, ' ', false, bad_utf8));
            if (v.goal) {
                out.push_back(v.goal->dump());
            }
            if (v.run) {
                out.push_back(v.run->dump());
            }
        }
        return out;
    }

    void broadcast_manual(const std::string& id, const vessel& v)
    {
        http->broadcast(manual_json(id, v).dump(-1, ' ', false, bad_utf8));
    }

    // ---- DDS side (loop thread, under the lock) ----

    void seen_run(vessel& v, std::uint32_t run) { v.max_run = std::max(v.max_run, run); }

    void take_states(dds::reader<harbour_msg_ShipState>& r)
    {
        const auto now = clock::now();
        r.take_each([&](const harbour_msg_ShipState& m, const dds_sample_info_t&) {
            ++count.states_in;
            auto& v = vessels[std::string(dds::get_string(m.vessel_id))];
            seen_run(v, m.run_id);
            v.state = m;
            v.state_arrived = now;
            v.state_pending = true;
        });
    }

    void take_commands()
    {
        r_command->take_each([&](const harbour_msg_ShipCommand& m, const dds_sample_info_t&) {
            auto& v = vessels[std::string(dds::get_string(m.vessel_id))];
            v.command = m;
            v.command_pending = true;
        });
    }

    void take_shadows()
    {
        r_shadow.take_each([&](const harbour_msg_ShipCommand& m, const dds_sample_info_t&) {
            const std::string id(dds::get_string(m.vessel_id));
            auto& v = vessels[id];
            const auto s = static_cast<std::size_t>(m.source);
            if (s >= v.shadow.size()) {
                return;
            }
            v.shadow[s] = m;
            v.shadow_pending[s] = true;
            // In ann or pilot mode the dashboard is the run's commander and passes that
            // commander's answer on as the real command.
            const bool relay = (v.mode == "ann" && m.source == harbour_msg_COMMANDER_ANN)
                || (v.mode == "pilot" && m.source == harbour_msg_COMMANDER_PILOT);
            if (relay && v.live && m.run_id == v.run_id) {
                harbour_msg_ShipCommand c = m;
                n.send(w_command, c);
                ++count.commands_out;
                own_command(v, c);
            }
        });
    }

    void take_events()
    {
        r_event.take_each([&](const harbour_msg_RunEvent& m, const dds_sample_info_t&) {
            const std::string id(dds::get_string(m.vessel_id));
            auto& v = vessels[id];
            seen_run(v, m.run_id);
            const bool ended_ours = m.run_id == v.run_id && terminal(m.kind);
            if (v.live && ended_ours) {
                v.live = false;
                spdlog::info("{} run {}: {} ({})", id, m.run_id, dds::event_kind_name(m.kind),
                    dds::get_string(m.reason));
            }
            http->broadcast(json{{"type", "event"}, {"vessel", id}, {"run_id", m.run_id},
                {"kind", dds::event_kind_name(m.kind)}, {"t", m.t}, {"step", m.step},
                {"origin", std::string(dds::get_string(m.origin))},
                {"reason", std::string(dds::get_string(m.reason))}}
                                .dump(-1, ' ', false, bad_utf8));
            if (ended_ours && v.restart_pending) {
                v.restart_pending = false;
                start_run(id, v, *v.last_start, *v.last_goal);
            }
        });
    }

    void take_goals()
    {
        r_goal.take_each([&](const harbour_msg_DockingGoal& m, const dds_sample_info_t&) {
            const std::string id(dds::get_string(m.vessel_id));
            auto& v = vessels[id];
            v.goal = json{{"type", "goal"}, {"vessel", id}, {"run_id", m.run_id}, {"x", m.x},
                {"y", m.y}, {"psi", m.psi}, {"tolerance", m.tolerance}};
            http->broadcast(v.goal->dump());
        });
    }

    void take_controls()
    {
        r_control.take_each([&](const harbour_msg_RunControl& m, const dds_sample_info_t&) {
            const std::string id(dds::get_string(m.vessel_id));
            auto& v = vessels[id];
            seen_run(v, m.run_id);
            if (m.action != harbour_msg_ACTION_START) {
                return;
            }
            json waves = nullptr;
            if (m.condition == harbour_msg_CONDITION_WAVES) {
                waves = waves_json(m.waves);
            }
            v.run = json{{"type", "run"}, {"vessel", id}, {"run_id", m.run_id},
                {"condition", m.condition == harbour_msg_CONDITION_WAVES ? "waves" : "calm"},
                {"mode", m.mode == harbour_msg_MODE_REALTIME ? "realtime" : "lockstep"},
                {"warp", m.warp}, {"x0", m.x0}, {"y0", m.y0}, {"psi0", m.psi0},
                {"commander", std::string(dds::get_string(m.commander))}, {"waves", waves}};
            http->broadcast(v.run->dump());
        });
    }

    static json waves_json(const harbour_msg_WaveParams& w)
    {
        return json{{"model", std::string(dds::get_string(w.model))},
            {"direction_rad", w.direction_rad}, {"amplitude_m", w.amplitude_m},
            {"wavelength_m", w.wavelength_m}, {"hs_m", w.hs_m}, {"tp_s", w.tp_s}};
    }

    json command_json(const harbour_msg_ShipCommand& c, bool shadow) const
    {
        return json{{"type", "command"}, {"vessel", std::string(dds::get_string(c.vessel_id))},
            {"run_id", c.run_id}, {"step", c.step}, {"rudder", c.rudder}, {"rpm", c.rpm},
            {"source", source_name(c.source)}, {"shadow", shadow}, {"t", c.t}};
    }

    void on_tick(clock::time_point now)
    {
        const auto push_period = std::chrono::duration_cast<clock::duration>(
            std::chrono::duration<double>(opt.push_period_s));
        const auto command_period = std::chrono::duration_cast<clock::duration>(
            std::chrono::duration<double>(opt.command_period_s));
        const auto deadman = std::chrono::duration<double>(opt.deadman_s);
        // What this tick pushes goes to the pages as one frame: a browser's cost is per frame
        // more than per byte, and a tick has up to five messages per vessel.
        std::vector<std::string> frames;
        for (auto& [id, v] : vessels) {
            if (v.active && now - v.last_manual > deadman) {
                v.active = false;
                ++count.deadman_trips;
                spdlog::warn("{}: no manual input for {:.1f} s: rpm 0, rudder held at {:.1f}°", id,
                    opt.deadman_s, v.rudder_rad / rad_per_deg);
                broadcast_manual(id, v);
            }
            if (v.mode == "manual" && v.live && now >= v.next_command) {
                publish_manual(id, v);
                v.next_command = now + command_period;
            }
            if (now - v.last_push < push_period) {
                continue;
            }
            bool pushed = false;
            if (v.state_pending) {
                const auto& s = *v.state;
                double age = seconds(now - v.state_arrived);
                if (s.measured_ns > 0) {
                    age = std::max(0.0, static_cast<double>(dds_time() - s.measured_ns) * 1e-9);
                }
                frames.push_back(json{{"type", "state"}, {"vessel", id}, {"run_id", s.run_id},
                    {"step", s.step}, {"t", s.t}, {"x", s.x}, {"y", s.y}, {"psi", s.psi},
                    {"u", s.u}, {"v", s.v}, {"r", s.r}, {"valid", s.valid},
                    {"source", source_name(s.source)},
                    {"age_s", age}}.dump(-1, ' ', false, bad_utf8));
                v.state_pending = false;
                ++count.states_pushed;
                pushed = true;
            }
            if (v.command_pending) {
                frames.push_back(command_json(*v.command, false).dump(-1, ' ', false, bad_utf8));
                v.command_pending = false;
                pushed = true;
            }
            for (std::size_t i = 0; i < v.shadow.size(); ++i) {
                if (v.shadow_pending[i]) {
                    frames.push_back(
                        command_json(*v.shadow[i], true).dump(-1, ' ', false, bad_utf8));
                    v.shadow_pending[i] = false;
                    pushed = true;
                }
            }
            if (pushed) {
                v.last_push = now;
            }
        }
        if (frames.size() == 1) {
            http->broadcast(std::move(frames.front()));
        } else if (frames.size() > 1) {
            std::string batch = R"({"type":"batch","messages":[)";
            for (std::size_t i = 0; i < frames.size(); ++i) {
                batch.append(i == 0 ? "" : ",").append(frames[i]);
            }
            http->broadcast(batch.append("]}"));
        }
    }

    void publish_manual(const std::string& id, vessel& v)
    {
        harbour_msg_ShipCommand c{};
        dds::set_string(c.vessel_id, id);
        c.run_id = v.run_id;
        if (v.state && v.state->run_id == v.run_id) {
            c.step = v.state->step;
            c.t = v.state->t;
        }
        c.rudder = v.rudder_rad;
        // The dead-man: without recent input the propeller stops and the rudder stays.
        c.rpm = v.active ? v.rpm : 0.0;
        c.source = harbour_msg_COMMANDER_MANUAL;
        n.send(w_command, c);
        ++count.commands_out;
        own_command(v, c);
    }

    // What this node commanded goes to the pages as a command seen on ShipCommand (with
    // --watch-commands it also comes back from the reader; either way the newest is sent).
    void own_command(vessel& v, const harbour_msg_ShipCommand& c)
    {
        v.command = c;
        v.command_pending = true;
    }

    // ---- page side (HTTP thread, under the lock) ----

    std::pair<std::string, vessel*> vessel_of(const json& m)
    {
        const std::string id = text(m, "vessel");
        if (id.empty() || id.size() > 31) {
            throw refusal("'vessel' must have 1..31 characters");
        }
        return {id, &vessels[id]};
    }

    static json parse(std::string_view frame)
    {
        json m = json::parse(frame.begin(), frame.end(), nullptr, false);
        if (m.is_discarded()) {
            throw refusal("malformed JSON");
        }
        if (!m.is_object()) {
            throw refusal("a message is a JSON object");
        }
        return m;
    }

    void handle(const std::string& type, const json& m)
    {
        if (type == "manual") {
            on_manual(m);
        } else if (type == "takeover") {
            on_takeover(m);
        } else if (type == "start") {
            on_start(m);
        } else if (type == "stop") {
            on_stop(m);
        } else if (type == "reset") {
            on_reset(m);
        } else {
            throw refusal("unknown message type '" + type + "'");
        }
    }

    void on_manual(const json& m)
    {
        auto [id, vp] = vessel_of(m);
        const double rudder = number(m, "rudder");
        const double rpm = number(m, "rpm");
        const auto& lim = opt.ship.lim;
        if (std::abs(rudder) > lim.rudder_max_rad + 1e-9) {
            throw refusal(
                fmt::format("rudder {} rad beyond the ship's ±{} rad", rudder, lim.rudder_max_rad));
        }
        if (rpm < lim.rpm_min - 1e-9 || rpm > lim.rpm_max + 1e-9) {
            throw refusal(
                fmt::format("rpm {} outside the ship's {}..{}", rpm, lim.rpm_min, lim.rpm_max));
        }
        auto& v = *vp;
        // A person moving the sliders takes the boat over.
        const bool changed
            = v.mode != "manual" || !v.active || v.rudder_rad != rudder || v.rpm != rpm;
        v.mode = "manual";
        v.rudder_rad = std::clamp(rudder, -lim.rudder_max_rad, lim.rudder_max_rad);
        v.rpm = std::clamp(rpm, lim.rpm_min, lim.rpm_max);
        v.active = true;
        v.last_manual = clock::now();
        if (changed) {
            broadcast_manual(id, v);
            if (v.live) {
                publish_manual(id, v); // at once, not at the next period
                v.next_command = clock::now()
                    + std::chrono::duration_cast<clock::duration>(
                        std::chrono::duration<double>(opt.command_period_s));
            }
        }
    }

    void on_takeover(const json& m)
    {
        auto [id, vp] = vessel_of(m);
        const std::string mode = text(m, "mode");
        if (mode != "manual" && mode != "ann" && mode != "pilot") {
            throw refusal("'mode' must be manual, ann or pilot");
        }
        auto& v = *vp;
        v.mode = mode;
        v.active = false; // manual starts from rpm 0 until the sliders move
        spdlog::info("{}: {} in command", id, mode);
        broadcast_manual(id, v);
    }

    void on_start(const json& m)
    {
        auto [id, vp] = vessel_of(m);
        auto& v = *vp;
        protocol::run_control rc;
        rc.vessel = id;
        rc.action = protocol::run_action::start;
        rc.initial.x = number(m, "x");
        rc.initial.y = number(m, "y");
        rc.initial.psi = number(m, "psi");
        for (double q : {rc.initial.x, rc.initial.y}) {
            if (std::abs(q) > 1e5) {
                throw refusal("initial position beyond 100 km");
            }
        }
        const std::string cond = m.contains("condition") ? text(m, "condition") : "calm";
        if (cond == "calm") {
            rc.condition = protocol::sea_condition::calm;
        } else if (cond == "waves") {
            rc.condition = protocol::sea_condition::waves;
        } else {
            throw refusal("'condition' must be calm or waves");
        }
        rc.mode = protocol::step_mode::realtime;
        rc.warp = optional_number(m, "warp").value_or(1.0);
        if (rc.warp < 0.1 || rc.warp > 100.0) {
            throw refusal("'warp' must be in 0.1..100");
        }
        rc.time_limit_s = opt.time_limit_s;
        rc.commander = opt.name;
        protocol::goal_sample g;
        g.vessel = id;
        g.goal.x_m = optional_number(m, "goal_x").value_or(g.goal.x_m);
        g.goal.y_m = optional_number(m, "goal_y").value_or(g.goal.y_m);
        g.goal.psi_rad = optional_number(m, "goal_psi").value_or(g.goal.psi_rad);
        for (double q : {g.goal.x_m, g.goal.y_m}) {
            if (std::abs(q) > 1e5) {
                throw refusal("berth beyond 100 km");
            }
        }
        // A head sea at the berth unless told otherwise, as in the shipped scenarios.
        rc.waves.direction_rad
            = optional_number(m, "wave_direction").value_or(g.goal.psi_rad + 3.141592653589793);
        if (rc.condition == protocol::sea_condition::waves) {
            g.goal.tolerance = 0.10;
        }
        v.last_start = rc;
        v.last_goal = g;
        v.restart_pending = false;
        if (v.live) {
            // A new start replaces the run going on, once the plant has ended it.
            send_stop(id, v);
            v.restart_pending = true;
            broadcast_manual(id, v);
            return;
        }
        start_run(id, v, rc, g);
    }

    void start_run(
        const std::string& id, vessel& v, protocol::run_control rc, protocol::goal_sample g)
    {
        const std::string cond = rc.condition == protocol::sea_condition::waves ? "waves" : "calm";
        rc.run_id = v.max_run + 1;
        g.run_id = rc.run_id;
        v.max_run = rc.run_id;
        v.run_id = rc.run_id;
        v.live = true;
        v.active = false;
        v.next_command = clock::now();
        harbour_msg_DockingGoal wg{};
        node::to_wire(g, wg);
        harbour_msg_RunControl wc{};
        node::to_wire(rc, wc);
        n.send(w_goal, wg);
        n.send(w_control, wc);
        ++count.runs_started;
        spdlog::info("{} run {}: START real time (warp {}) from ({:.1f} m, {:.1f} m, {:.1f}°), "
                     "{}, {} in command",
            id, rc.run_id, rc.warp, rc.initial.x, rc.initial.y, rc.initial.psi / rad_per_deg, cond,
            v.mode);
        broadcast_manual(id, v);
    }

    // Back to the last start: the run going on is stopped and, once its end is seen, the same
    // start is made again as a new run; the sliders go back to zero.
    void on_reset(const json& m)
    {
        auto [id, vp] = vessel_of(m);
        auto& v = *vp;
        if (!v.last_start) {
            throw refusal("no run of '" + id + "' started here to reset");
        }
        v.rudder_rad = 0.0;
        v.rpm = 0.0;
        v.active = false;
        if (v.live) {
            send_stop(id, v);
            v.restart_pending = true;
            broadcast_manual(id, v);
            return;
        }
        start_run(id, v, *v.last_start, *v.last_goal);
    }

    void on_stop(const json& m)
    {
        auto [id, vp] = vessel_of(m);
        auto& v = *vp;
        if (v.run_id == 0) {
            throw refusal("no run of '" + id + "' started here");
        }
        v.restart_pending = false;
        send_stop(id, v);
        broadcast_manual(id, v);
    }

    void send_stop(const std::string& id, vessel& v)
    {
        protocol::run_control rc;
        rc.vessel = id;
        rc.run_id = v.run_id;
        rc.action = protocol::run_action::stop;
        rc.mode = protocol::step_mode::realtime;
        rc.commander = opt.name;
        harbour_msg_RunControl wc{};
        node::to_wire(rc, wc);
        n.send(w_control, wc);
        v.live = false;
        v.active = false;
        spdlog::info("{} run {}: STOP", id, rc.run_id);
    }

    // ---- the log (HTTP thread, without the lock: only opt and http are used) ----

    logstore::reader open_log() const
    {
        if (opt.db_path.empty()) {
            throw refusal("no log: start the dashboard with --db FILE");
        }
        try {
            return logstore::reader(opt.db_path);
        } catch (const std::exception& e) {
            throw refusal(std::string("log: ") + e.what());
        }
    }

    static json or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

    static json waves_of(const logstore::run_info& r)
    {
        if (r.wave_json.empty()) {
            return nullptr;
        }
        const json w = json::parse(r.wave_json, nullptr, false);
        if (!w.is_object()) {
            return nullptr;
        }
        json out = json::object();
        for (const char* k :
            {"model", "direction_rad", "amplitude_m", "wavelength_m", "hs_m", "tp_s"}) {
            if (w.contains(k)) {
                out[k] = w[k];
            }
        }
        return out;
    }

    std::string runs_answer() const
    {
        const auto log = open_log();
        json runs = json::array();
        try {
            for (const auto& r : log.runs()) {
                runs.push_back(json{{"vessel", r.vessel_id}, {"run_id", r.run_id},
                    {"condition", r.condition}, {"mode", r.mode}, {"commander", r.commander},
                    {"outcome", r.outcome ? json(*r.outcome) : json(nullptr)},
                    {"time_s", or_null(r.time_s)},
                    {"steps", r.steps ? json(*r.steps) : json(nullptr)},
                    {"complete", r.complete ? json(*r.complete) : json(nullptr)},
                    {"source", r.source ? json(*r.source) : json(nullptr)}, {"x0", r.x0},
                    {"y0", r.y0}, {"psi0", r.psi0}, {"goal_x", or_null(r.goal_x)},
                    {"goal_y", or_null(r.goal_y)}, {"goal_psi", or_null(r.goal_psi)}});
            }
        } catch (const std::exception& e) {
            throw refusal(std::string("log: ") + e.what());
        }
        return json{{"type", "runs"}, {"log", opt.db_path}, {"runs", runs}}.dump(
            -1, ' ', false, bad_utf8);
    }

    std::string replay_answer(const json& m) const
    {
        const std::string vessel = text(m, "vessel");
        const double run = number(m, "run_id");
        if (run < 0 || run > 9.0e15 || run != std::floor(run)) {
            throw refusal("'run_id' must be a whole number ≥ 0");
        }
        const auto run_id = static_cast<std::int64_t>(run);
        const auto log = open_log();
        std::optional<logstore::run_info> info;
        std::vector<logstore::step_row> steps;
        try {
            info = log.run(vessel, run_id);
            if (info) {
                steps = log.steps(vessel, run_id);
            }
        } catch (const std::exception& e) {
            throw refusal(std::string("log: ") + e.what());
        }
        if (!info) {
            throw refusal("no run " + vessel + "/" + std::to_string(run_id) + " in the log");
        }
        const std::size_t every = std::max<std::size_t>(
            1, (steps.size() + opt.replay_max_samples - 1) / opt.replay_max_samples);
        json t = json::array(), x = json::array(), y = json::array(), psi = json::array(),
             u = json::array(), v = json::array(), r = json::array(), rudder = json::array(),
             rpm = json::array();
        for (std::size_t i = 0; i < steps.size(); i += every) {
            const auto& s = steps[i].state;
            t.push_back(s.t);
            x.push_back(s.x);
            y.push_back(s.y);
            psi.push_back(s.psi);
            u.push_back(s.u);
            v.push_back(s.v);
            r.push_back(s.r);
            const auto& c = steps[i].command;
            rudder.push_back(c ? json(c->rudder) : json(nullptr));
            rpm.push_back(c ? json(c->rpm) : json(nullptr));
        }
        json goal = nullptr;
        if (info->goal_x && info->goal_y && info->goal_psi) {
            goal = json{{"x", *info->goal_x}, {"y", *info->goal_y}, {"psi", *info->goal_psi},
                {"tolerance", info->tolerance.value_or(0.05)}};
        }
        return json{{"type", "replay"}, {"vessel", vessel}, {"run_id", run_id},
            {"condition", info->condition},
            {"outcome", info->outcome ? json(*info->outcome) : json(nullptr)}, {"goal", goal},
            {"waves", waves_of(*info)}, {"decimated", every}, {"t", t}, {"x", x}, {"y", y},
            {"psi", psi}, {"u", u}, {"v", v}, {"r", r}, {"rudder", rudder}, {"rpm", rpm}}
            .dump(-1, ' ', false, bad_utf8);
    }

    std::string summary() const
    {
        return fmt::format(
            "{} summary: pages {}, messages in {} (refused {}), states in {} "
            "(pushed {}), commands out {}, dead-man trips {}, runs started {}, replays {}",
            opt.name, count.pages_opened, count.messages_in, count.refused, count.states_in,
            count.states_pushed, count.commands_out, count.deadman_trips, count.runs_started,
            count.replays_sent);
    }
};

dashboard_node::dashboard_node(dashboard_options options)
    : impl_(std::make_unique<impl>(std::move(options)))
{
}

dashboard_node::~dashboard_node() = default;

unsigned short dashboard_node::http_port() const
{
    return impl_->http->port();
}

void dashboard_node::run()
{
    auto& m = *impl_;
    spdlog::info("dashboard '{}' on domain {}: http://{}:{}/ (www {})", m.opt.name, m.opt.domain,
        m.opt.http.address, m.http->port(), m.opt.http.www_dir);
    m.presence.start();
    m.n.run();
    spdlog::info("{}", summary());
}

void dashboard_node::stop()
{
    impl_->n.stop();
}

const dds::guard_condition& dashboard_node::wake_guard() const
{
    return impl_->n.wake_guard();
}

dashboard_counters dashboard_node::counters() const
{
    auto lock = impl_->n.lock();
    return impl_->count;
}

std::string dashboard_node::summary() const
{
    auto lock = impl_->n.lock();
    return impl_->summary();
}

} // namespace harbour::dashboard
