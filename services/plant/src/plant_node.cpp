// The plant's DDS edge. Hot path (lockstep, listener dispatch): Cyclone's receive thread takes the
// ShipCommand → plant_vessel integrates → the next ShipState goes out through the outbox; no
// thread hop. Real-time steps are timed by a thread of their own that sleeps until the next due
// step (the loop's waitset timeout is coarser); everything else runs on the node's loop thread.

#include "harbour/plant/plant_node.hpp"

#include "harbour/nmea_out/nmea_out.hpp"
#include "harbour/node/convert.hpp"
#include "harbour/node/outlet.hpp"
#include "harbour/node/presence.hpp"
#include "harbour/node/state_view.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <condition_variable>
#include <thread>

namespace harbour::plant {

namespace {
namespace ep = protocol::endpoint;
using clock = std::chrono::steady_clock;
} // namespace

struct plant_node::impl {
    plant_options opt;
    protocol::plant_settings settings;
    dds::node n;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::topic<harbour_msg_ShipCommand> t_command;
    dds::topic<harbour_msg_WaveForce> t_wave;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::reader<harbour_msg_RunControl> r_control;
    dds::reader<harbour_msg_ShipCommand> r_command;
    dds::reader<harbour_msg_WaveForce> r_wave;
    dds::reader<harbour_msg_RunEvent> r_event;
    dds::writer<harbour_msg_ShipState> w_state;
    dds::writer<harbour_msg_RunEvent> w_event;
    // The simulated receiver: the true state's topic, the sentences' way out, one receiver per
    // vessel and run (none without opt.receiver).
    std::optional<dds::topic<harbour_msg_ShipState>> t_truth;
    std::optional<dds::writer<harbour_msg_ShipState>> w_truth;
    std::unique_ptr<nmea_out::output> nmea;
    struct vessel_receiver {
        std::uint32_t run_id = 0;
        std::unique_ptr<nav::simulated_receiver> rx;
    };
    std::map<std::string, vessel_receiver, std::less<>> receivers;
    std::uint64_t nmea_lines = 0;
    dds::read_condition c_control, c_command, c_wave, c_event;
    node::presence_link presence;
    node::outlet out;
    // Watchers' copy of ShipState (none when the states come from harbour-nav).
    std::optional<node::state_view> view;
    // Everything below is used under the node's lock.
    protocol::plant_counters counters;
    std::vector<std::unique_ptr<protocol::plant_vessel>> vessels;
    protocol::actions acts;
    // Real-time stepping.
    std::condition_variable rt_wake;
    bool rt_stop = false;
    std::thread rt_thread;

    explicit impl(plant_options o)
        : opt(std::move(o))
        , n(opt.domain, opt.dds_config)
        , t_control(n.pp())
        , t_state(n.pp())
        , t_command(n.pp())
        , t_wave(n.pp())
        , t_event(n.pp())
        , r_control(n.pp(), t_control, dds::qos::latched())
        , r_command(n.pp(), t_command, dds::qos::state_stream())
        , r_wave(n.pp(), t_wave, dds::qos::state_stream())
        , r_event(n.pp(), t_event, dds::qos::events())
        , w_state(n.pp(), t_state, dds::qos::state_stream_nonblocking())
        , w_event(n.pp(), t_event, dds::qos::events_nonblocking())
        , c_control(r_control)
        , c_command(r_command)
        , c_wave(r_wave)
        , c_event(r_event)
        , presence(n, opt.name, protocol::role_bit(protocol::role::plant), opt.vessel)
    {
        // A bad ship file fails at start-up, not at the first run.
        (void)dynamics::plant_model(opt.ship);
        for (const auto& [id, ship] : opt.ships) {
            (void)id;
            (void)dynamics::plant_model(ship);
        }
        settings.name = opt.name;
        settings.wait_for = opt.wait_for;
        settings.min_state_readers = opt.min_state_readers;
        settings.utc_now_ns = [] { return static_cast<std::int64_t>(dds_time()); };
        out.n = &n;
        out.state = &w_state;
        out.event = &w_event;
        if (opt.receiver) {
            nav::check(opt.receiver->config);
            settings.realtime_only = true;
            t_truth.emplace(n.pp(), dds::truth_topic_name);
            w_truth.emplace(n.pp(), *t_truth, dds::qos::state_stream_nonblocking());
            out.state = &*w_truth;
            nmea = std::make_unique<nmea_out::output>(opt.receiver->url);
            // Readers that connect between runs are taken in here (send() does it during runs).
            n.on_timer([this](clock::time_point) { nmea->poll(); },
                [] { return clock::now() + std::chrono::milliseconds(200); });
        }
        if (!opt.receiver) {
            view.emplace(n);
            out.view = &*view;
        }

        presence.add(ep::state_writer, w_state);
        presence.add(ep::command_reader, r_command);
        presence.add(ep::wave_reader, r_wave);
        presence.add(ep::event_writer, w_event);
        presence.add(ep::event_reader, r_event);
        presence.add(ep::control_reader, r_control);
        presence.on_change([this] { on_peers(); });

        // Fixed order on a loop wake: the ends of runs first (a commander's DOCKED and the next
        // START often arrive together), then controls.
        n.on_trigger(c_event, [this] { take_events(); });
        n.on_trigger(c_control, [this] { take_controls(); });
        if (opt.dispatch == dispatch::listener) {
            n.on_data(r_command, [this] { take_commands(); });
            n.on_data(r_wave, [this] { take_waves(); });
        } else {
            n.on_trigger(c_command, [this] { take_commands(); });
            n.on_trigger(c_wave, [this] { take_waves(); });
        }
        n.on_timer([this](clock::time_point now) { tick(now, false); },
            [this] { return next_deadline(false); });
    }

    ~impl()
    {
        {
            auto lock = n.lock();
            rt_stop = true;
        }
        rt_wake.notify_all();
        if (rt_thread.joinable()) {
            rt_thread.join();
        }
        n.close();
    }

    bool serves(const std::string& id) const { return opt.vessel.empty() || opt.vessel == id; }

    protocol::plant_vessel* find(const std::string& id)
    {
        for (auto& v : vessels) {
            if (v->vessel() == id) {
                return v.get();
            }
        }
        return nullptr;
    }

    protocol::plant_vessel& find_or_add(const std::string& id)
    {
        if (auto* v = find(id)) {
            return *v;
        }
        const auto own = opt.ships.find(id);
        vessels.push_back(std::make_unique<protocol::plant_vessel>(id,
            own != opt.ships.end() ? own->second : opt.ship, settings, presence.peers(), counters));
        return *vessels.back();
    }

    const dynamics::ship_params& ship_of(const std::string& id) const
    {
        const auto own = opt.ships.find(id);
        return own != opt.ships.end() ? own->second : opt.ship;
    }

    // Every state about to go out, as the receiver on that boat would report it. A vessel's
    // receiver starts afresh with each run, its UTC epoch the wall clock at the run's step 0.
    void feed_receiver()
    {
        for (const auto& a : acts.list()) {
            const auto* s = std::get_if<protocol::state_sample>(&a);
            if (s == nullptr) {
                continue;
            }
            auto& r = receivers[s->vessel];
            if (!r.rx || r.run_id != s->run_id) {
                auto cfg = opt.receiver->config;
                cfg.epoch = nav::wall_clock::now()
                    - std::chrono::duration_cast<nav::wall_clock::duration>(
                        std::chrono::duration<double>(s->t_s));
                cfg.antenna_x_m = ship_of(s->vessel).antenna.x_m;
                cfg.antenna_y_m = ship_of(s->vessel).antenna.y_m;
                r.rx = std::make_unique<nav::simulated_receiver>(cfg);
                r.run_id = s->run_id;
            }
            for (const auto& line : r.rx->step(s->t_s, s->s)) {
                nmea->send(line.line);
                ++nmea_lines;
            }
        }
    }

    void flush()
    {
        if (nmea) {
            feed_receiver();
        }
        out.flush(acts);
    }

    void take_controls()
    {
        const auto now = clock::now();
        r_control.take_each([&](const harbour_msg_RunControl& m, const dds_sample_info_t&) {
            const auto rc = node::to_domain(m);
            if (!serves(rc.vessel)) {
                return;
            }
            find_or_add(rc.vessel).on_control(rc, now, acts);
        });
        flush();
        rt_wake.notify_all(); // a real-time run may have started
    }

    void take_events()
    {
        const auto now = clock::now();
        r_event.take_each([&](const harbour_msg_RunEvent& m, const dds_sample_info_t&) {
            const auto e = node::to_domain(m);
            if (e.origin == opt.name || !serves(e.vessel)) {
                return;
            }
            find_or_add(e.vessel).on_event(e, now, acts);
        });
        flush();
    }

    void take_commands()
    {
        const auto now = clock::now();
        r_command.take_each_with_invalid(
            [&](const harbour_msg_ShipCommand& m, const dds_sample_info_t& info) {
                const std::string vessel(dds::get_string(m.vessel_id));
                auto* v = find(vessel);
                if (info.valid_data) {
                    if (v == nullptr) {
                        ++counters.commands_in;
                        ++counters.commands_ignored;
                    } else {
                        v->on_command(node::to_domain(m), now, acts);
                    }
                }
                if (info.instance_state != DDS_IST_ALIVE && v != nullptr) {
                    v->on_commander_lost(now, acts);
                }
            });
        flush();
    }

    void take_waves()
    {
        const auto now = clock::now();
        r_wave.take_each([&](const harbour_msg_WaveForce& m, const dds_sample_info_t&) {
            const std::string vessel(dds::get_string(m.vessel_id));
            if (auto* v = find(vessel)) {
                v->on_wave(node::to_domain(m), now, acts);
            } else {
                ++counters.waves_in;
                ++counters.waves_ignored;
            }
        });
        flush();
    }

    void on_peers()
    {
        const auto now = clock::now();
        for (auto& v : vessels) {
            v->on_peers(now, acts);
        }
        flush();
    }

    static bool is_realtime(const protocol::plant_vessel& v)
    {
        return v.current_phase() == protocol::plant_vessel::phase::realtime;
    }

    void tick(clock::time_point now, bool realtime)
    {
        const bool blocked = n.output_blocked();
        for (auto& v : vessels) {
            v->on_output_blocked(blocked);
            if (is_realtime(*v) == realtime) {
                v->on_tick(now, acts);
            }
        }
        flush();
        if (!realtime) {
            rt_wake.notify_all();
        }
    }

    std::optional<clock::time_point> next_deadline(bool realtime) const
    {
        std::optional<clock::time_point> next;
        for (const auto& v : vessels) {
            if (is_realtime(*v) != realtime) {
                continue;
            }
            if (const auto d = v->next_deadline()) {
                next = next ? std::min(*next, *d) : *d;
            }
        }
        return next;
    }

    // Sleeps until the next real-time step of any vessel is due (on the node's mutex, so that
    // the step runs under it), steps, and sleeps again; woken early when a run starts.
    void realtime_loop()
    {
        auto lock = n.lock();
        while (!rt_stop) {
            const auto next = next_deadline(true);
            if (next) {
                rt_wake.wait_until(lock, *next);
            } else {
                rt_wake.wait(lock);
            }
            if (rt_stop) {
                break;
            }
            const auto now = clock::now();
            if (next && now >= *next) {
                try {
                    tick(now, true);
                } catch (...) {
                    lock.unlock();
                    n.guarded([] { throw; });
                    return;
                }
            }
        }
    }

    void run()
    {
        spdlog::info("plant '{}' on domain {}, serving {}, {} dispatch", opt.name, opt.domain,
            opt.vessel.empty() ? std::string("every vessel") : "'" + opt.vessel + "'",
            opt.dispatch == dispatch::listener ? "listener" : "waitset");
        presence.start();
        rt_thread = std::thread([this] { realtime_loop(); });
        n.run();
        spdlog::info("{}", summary());
    }

    std::string receiver_summary()
    {
        if (!nmea) {
            return {};
        }
        auto lock = n.lock();
        const auto& st = nmea->stats();
        return fmt::format("; simulated receiver on {}: {} lines, clients {} accepted, {} dropped "
                           "as too slow, {} closed",
            nmea->url(), nmea_lines, st.clients_accepted, st.clients_dropped_slow,
            st.clients_closed);
    }

    std::string summary()
    {
        const auto c = [&] {
            auto lock = n.lock();
            return counters;
        }();
        return fmt::format(
                   "plant summary: runs {} started ({} ended by commander, {} timeout, {} aborted, "
                   "{} "
                   "fault, {} stopped, {} invalid); steps {}; states out {} ({} re-sent); commands "
                   "in {} "
                   "(ignored {}, non-finite {}); waves in {} (ignored {}, non-finite {}); clamped "
                   "rudder {} rpm {}; stale steps {}; holds {} ({:.1f} s); lockstep wait {:.3f} s "
                   "total, "
                   "{:.4f} s max; deferred writes {}",
                   c.runs_started, c.runs_ended_by_commander, c.runs_timeout, c.runs_aborted,
                   c.runs_fault, c.runs_stopped, c.controls_rejected, c.steps, c.states_out,
                   c.states_resent, c.commands_in, c.commands_ignored, c.commands_nonfinite,
                   c.waves_in, c.waves_ignored, c.waves_nonfinite, c.rudder_clamped, c.rpm_clamped,
                   c.stale_commands, c.holds, c.held_s, c.wait_s, c.max_wait_s, n.deferred_writes())
            + receiver_summary();
    }
};

plant_node::plant_node(plant_options options)
    : impl_(std::make_unique<impl>(std::move(options)))
{
}

plant_node::~plant_node() = default;

void plant_node::run()
{
    impl_->run();
}

void plant_node::stop()
{
    impl_->n.stop();
}

const dds::guard_condition& plant_node::wake_guard() const
{
    return impl_->n.wake_guard();
}

plant_counters plant_node::counters() const
{
    auto lock = impl_->n.lock();
    return impl_->counters;
}

std::string plant_node::summary() const
{
    return impl_->summary();
}

} // namespace harbour::plant
