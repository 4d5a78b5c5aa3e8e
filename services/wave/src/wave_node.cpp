// The wave provider's DDS edge. Hot path (listener dispatch, the default): Cyclone's receive thread
// takes the states → protocol::wave_side evaluates the model → the WaveForce goes out through the
// outbox; the loop thread handles RunControl and shutdown.

#include "harbour/wave_node/wave_node.hpp"

#include "harbour/node/convert.hpp"
#include "harbour/node/outlet.hpp"
#include "harbour/node/presence.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

namespace harbour::wave_node {

namespace {
namespace ep = protocol::endpoint;

protocol::wave_settings settings_of(const wave_options& o)
{
    protocol::wave_settings s;
    s.name = o.name;
    s.vessel = o.vessel;
    s.hull = o.hull;
    return s;
}
} // namespace

struct wave_node::impl {
    wave_options opt;
    dds::node n;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::topic<harbour_msg_WaveForce> t_wave;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::reader<harbour_msg_RunControl> r_control;
    dds::reader<harbour_msg_ShipState> r_state;
    dds::writer<harbour_msg_WaveForce> w_wave;
    dds::writer<harbour_msg_RunEvent> w_event;
    dds::read_condition c_control, c_state;
    node::presence_link presence;
    node::outlet out;
    protocol::wave_side side;
    protocol::actions acts;
    double eval_s = 0.0;

    explicit impl(wave_options o)
        : opt(std::move(o))
        , n(opt.domain, opt.dds_config)
        , t_control(n.pp())
        , t_state(n.pp())
        , t_wave(n.pp())
        , t_event(n.pp())
        , r_control(n.pp(), t_control, dds::qos::latched())
        , r_state(n.pp(), t_state, dds::qos::state_stream())
        , w_wave(n.pp(), t_wave, dds::qos::state_stream_nonblocking())
        , w_event(n.pp(), t_event, dds::qos::events_nonblocking())
        , c_control(r_control)
        , c_state(r_state)
        , presence(n, opt.name, protocol::role_bit(protocol::role::wave), opt.vessel)
        , side(settings_of(opt))
    {
        out.n = &n;
        out.wave = &w_wave;
        out.event = &w_event;
        presence.add(ep::state_reader, r_state);
        presence.add(ep::wave_writer, w_wave);
        presence.add(ep::event_writer, w_event);
        presence.add(ep::control_reader, r_control);
        // Controls first, so a START and the states that follow it in one wake are handled in
        // the order they were meant (states that overtake their START wait for it anyway).
        n.on_trigger(c_control, [this] { take_controls(); });
        if (opt.listener_dispatch) {
            n.on_data(r_state, [this] { take_states(); });
        } else {
            n.on_trigger(c_state, [this] { take_states(); });
        }
    }

    ~impl() { n.close(); }

    void flush() { out.flush(acts); }

    void take_controls()
    {
        r_control.take_each([&](const harbour_msg_RunControl& m, const dds_sample_info_t&) {
            side.on_control(node::to_domain(m), acts);
        });
        flush();
    }

    void take_states()
    {
        const auto t0 = std::chrono::steady_clock::now();
        r_state.take_each([&](const harbour_msg_ShipState& m, const dds_sample_info_t&) {
            side.on_state(node::to_domain(m), acts);
        });
        eval_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        flush();
    }

    wave_counters snapshot()
    {
        auto lock = n.lock();
        wave_counters c;
        static_cast<protocol::wave_counters&>(c) = side.counters();
        c.eval_s = eval_s;
        return c;
    }

    std::string summary()
    {
        const auto c = snapshot();
        return fmt::format("wave summary: runs {} in waves ({} rejected), {} calm; states in {} "
                           "(ignored {}, early {}, repeated {}); forces out {}; faults {}; model "
                           "time {:.3f} s ({:.1f} us per force); deferred writes {}",
            c.runs_started, c.runs_rejected, c.runs_calm, c.states_in, c.states_ignored,
            c.states_early, c.states_repeated, c.forces_out, c.faults, c.eval_s,
            c.forces_out > 0 ? 1e6 * c.eval_s / static_cast<double>(c.forces_out) : 0.0,
            n.deferred_writes());
    }
};

wave_node::wave_node(wave_options options)
    : impl_(std::make_unique<impl>(std::move(options)))
{
}

wave_node::~wave_node() = default;

void wave_node::run()
{
    auto& m = *impl_;
    spdlog::info("wave provider '{}' on domain {}, serving {} (box {:.2f} x {:.2f} x {:.3f} m), "
                 "{} dispatch",
        m.opt.name, m.opt.domain,
        m.opt.vessel.empty() ? std::string("every vessel") : "'" + m.opt.vessel + "'",
        m.opt.hull.length_m, m.opt.hull.breadth_m, m.opt.hull.draft_m,
        m.opt.listener_dispatch ? "listener" : "waitset");
    m.presence.start();
    m.n.run();
    spdlog::info("{}", summary());
}

void wave_node::stop()
{
    impl_->n.stop();
}

const dds::guard_condition& wave_node::wake_guard() const
{
    return impl_->n.wake_guard();
}

wave_counters wave_node::counters() const
{
    return impl_->snapshot();
}

std::string wave_node::summary() const
{
    return impl_->summary();
}

} // namespace harbour::wave_node
