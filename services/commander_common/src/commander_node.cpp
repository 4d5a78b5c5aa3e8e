// The commander's DDS edge. Hot path per lockstep step (listener dispatch): Cyclone's receive
// thread takes the ShipState → commander_side (docking check, policy) → the ShipCommand goes out
// through the outbox.

#include "harbour/commander/commander_node.hpp"

#include "harbour/node/convert.hpp"
#include "harbour/node/outlet.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <variant>
#include <vector>

namespace harbour::commander {

namespace {
namespace ep = protocol::endpoint;

protocol::command_source to_protocol(command_source s)
{
    switch (s) {
    case command_source::pilot:
        return protocol::command_source::pilot;
    case command_source::ann:
        return protocol::command_source::ann;
    case command_source::manual:
        return protocol::command_source::manual;
    }
    return protocol::command_source::pilot;
}

protocol::commander_settings settings_of(const commander_options& o)
{
    protocol::commander_settings s;
    s.name = o.name;
    s.vessel = o.vessel;
    s.source = to_protocol(o.source);
    s.stale_after_s = o.stale_after_s;
    // A shadow's answers are labels of the states a run visited: one for each.
    s.answer_every_state = o.shadow;
    return s;
}
} // namespace

struct commander_node::impl {
    commander_options opt;
    std::unique_ptr<policy> pol;
    dds::node n;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::topic<harbour_msg_ShipCommand> t_command;
    dds::topic<harbour_msg_DockingGoal> t_goal;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::reader<harbour_msg_ShipState> r_state;
    dds::reader<harbour_msg_DockingGoal> r_goal;
    dds::reader<harbour_msg_RunControl> r_control;
    dds::writer<harbour_msg_ShipCommand> w_command;
    dds::writer<harbour_msg_RunEvent> w_event;
    dds::read_condition c_state, c_goal, c_control;
    node::presence_link presence;
    node::outlet out;
    protocol::commander_side side;
    protocol::actions acts;
    std::vector<protocol::arrived_state> arrived;

    impl(commander_options o, std::unique_ptr<policy> p)
        : opt(std::move(o))
        , pol(std::move(p))
        , n(opt.domain, opt.dds_config)
        , t_state(n.pp())
        , t_command(n.pp(),
              opt.shadow ? dds::shadow_command_topic_name
                         : dds::topic_traits<harbour_msg_ShipCommand>::name)
        , t_goal(n.pp())
        , t_control(n.pp())
        , t_event(n.pp())
        , r_state(n.pp(), t_state, dds::qos::state_stream())
        , r_goal(n.pp(), t_goal, dds::qos::latched())
        , r_control(n.pp(), t_control, dds::qos::latched())
        , w_command(n.pp(), t_command, dds::qos::state_stream_nonblocking())
        , w_event(n.pp(), t_event, dds::qos::events_nonblocking())
        , c_state(r_state)
        , c_goal(r_goal)
        , c_control(r_control)
        , presence(n, opt.name,
              protocol::role_bit(opt.shadow ? protocol::role::monitor : protocol::role::commander),
              opt.vessel)
        , side(settings_of(opt), pol.get())
    {
        out.n = &n;
        out.command = &w_command;
        out.event = &w_event;
        presence.add(ep::state_reader, r_state);
        presence.add(ep::control_reader, r_control);
        presence.add(ep::goal_reader, r_goal);
        if (!opt.shadow) {
            presence.add(ep::command_writer, w_command);
            presence.add(ep::event_writer, w_event);
        }
        n.on_trigger(c_control, [this] { take_controls(); });
        n.on_trigger(c_goal, [this] { take_goals(); });
        if (opt.listener_dispatch) {
            n.on_data(r_state, [this] { take_states(); });
        } else {
            n.on_trigger(c_state, [this] { take_states(); });
        }
    }

    ~impl() { n.close(); }

    void flush()
    {
        if (opt.shadow && !acts.empty()) {
            // A shadow never ends a run: its DOCKED and FAULT stay in its log.
            protocol::actions kept;
            for (const auto& a : acts.list()) {
                if (!std::holds_alternative<protocol::run_event>(a)) {
                    kept.push(a);
                }
            }
            acts.clear();
            out.flush(kept);
            return;
        }
        out.flush(acts);
    }

    void take_controls()
    {
        r_control.take_each([&](const harbour_msg_RunControl& m, const dds_sample_info_t&) {
            auto rc = node::to_domain(m);
            if (opt.shadow) {
                rc.commander.clear(); // every run is answered in shadow
            }
            side.on_control(rc, acts);
        });
        flush();
    }

    void take_goals()
    {
        r_goal.take_each([&](const harbour_msg_DockingGoal& m, const dds_sample_info_t&) {
            side.on_goal(node::to_domain(m), acts);
        });
        flush();
    }

    void take_states()
    {
        arrived.clear();
        // dds_time() is the UTC wall clock the measurement times are on.
        const dds_time_t now = dds_time();
        r_state.take_each([&](const harbour_msg_ShipState& m, const dds_sample_info_t&) {
            std::optional<double> age;
            if (m.measured_ns > 0) {
                age = std::max(0.0, static_cast<double>(now - m.measured_ns) * 1e-9);
            }
            arrived.push_back(protocol::arrived_state{node::to_domain(m), age});
        });
        if (!arrived.empty()) {
            side.on_states(arrived, acts);
        }
        flush();
    }

    std::string summary()
    {
        const auto c = [&] {
            auto lock = n.lock();
            return side.counters();
        }();
        return fmt::format(
            "{} summary: runs {} (docked {}, fault {}); states in {} (ignored {}, skipped {}, "
            "repeated {}, waited for goal {}, no state {} of which stale {}); commands out {}; "
            "goals in {}; deferred writes {}",
            opt.name, c.runs, c.docked, c.faults, c.states_in, c.states_ignored, c.states_skipped,
            c.states_repeated, c.waited_for_goal, c.no_state, c.stale, c.commands_out, c.goals_in,
            n.deferred_writes());
    }
};

commander_node::commander_node(commander_options options, std::unique_ptr<policy> p)
{
    if (!p) {
        throw std::invalid_argument("commander_node: no policy");
    }
    impl_ = std::make_unique<impl>(std::move(options), std::move(p));
}

commander_node::~commander_node() = default;

const dds::participant& commander_node::participant() const
{
    return impl_->n.pp();
}

void commander_node::attach(const dds::entity& condition, std::function<void()> on_trigger)
{
    impl_->n.on_trigger(condition, std::move(on_trigger));
}

node::presence_link& commander_node::presence()
{
    return impl_->presence;
}

void commander_node::run()
{
    auto& m = *impl_;
    spdlog::info("commander '{}'{} on domain {}, serving {}, {} dispatch", m.opt.name,
        m.opt.shadow ? " in shadow" : "", m.opt.domain,
        m.opt.vessel.empty() ? std::string("every vessel") : "'" + m.opt.vessel + "'",
        m.opt.listener_dispatch ? "listener" : "waitset");
    m.presence.start();
    m.n.run();
    if (m.opt.shadow) {
        // A shadow lags behind the run it labels (no step waits for it): the states already in
        // its reader when the signal came are labelled before it goes, and the labels sent.
        auto lock = m.n.lock();
        m.take_controls();
        m.take_goals();
        m.take_states();
        if (!m.n.drain(lock, std::chrono::seconds(2))) {
            spdlog::warn("{}: labels not all sent within 2 s of the signal", m.opt.name);
        }
    }
    spdlog::info("{}", summary());
}

void commander_node::stop()
{
    impl_->n.stop();
}

const dds::guard_condition& commander_node::wake_guard() const
{
    return impl_->n.wake_guard();
}

commander_counters commander_node::counters() const
{
    auto lock = impl_->n.lock();
    return impl_->side.counters();
}

std::string commander_node::summary() const
{
    return impl_->summary();
}

} // namespace harbour::commander
