// The commander side of the run protocol (docs/protocol.md). Hot path per lockstep step: wake →
// take the ShipState → docking check → policy → write the ShipCommand.

#include "harbour/commander/commander_node.hpp"

#include "harbour/common/error.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numbers>
#include <set>
#include <stdexcept>
#include <vector>

namespace harbour::commander {

namespace {

constexpr dds_attach_t tok_state = 1;
constexpr dds_attach_t tok_goal = 2;
constexpr dds_attach_t tok_control = 3;
constexpr dds_attach_t tok_guard = 4;
constexpr dds_attach_t tok_extra = 100; // + index of an attached extra condition

class function_policy : public policy {
public:
    explicit function_policy(
        std::function<dynamics::command(const dynamics::state&, const guidance::docking_goal&)> f)
        : f_(std::move(f))
    {
    }
    dynamics::command command(const dynamics::state& s, const guidance::docking_goal& g) override
    {
        return f_(s, g);
    }

private:
    std::function<dynamics::command(const dynamics::state&, const guidance::docking_goal&)> f_;
};

harbour_msg_CommandSource to_wire(command_source s)
{
    switch (s) {
    case command_source::pilot:
        return harbour_msg_COMMANDER_PILOT;
    case command_source::ann:
        return harbour_msg_COMMANDER_ANN;
    case command_source::manual:
        return harbour_msg_COMMANDER_MANUAL;
    }
    return harbour_msg_COMMANDER_PILOT;
}

struct vessel {
    std::string id;
    bool have_goal = false;
    harbour_msg_DockingGoal goal{};
    std::uint32_t current_run = 0;
    bool have_pending = false; // a state to answer once its goal is known
    harbour_msg_ShipState pending{};
    dds_time_t pending_written = 0; // its source timestamp
    std::set<std::uint32_t> done; // runs this commander ended (DOCKED/FAULT)
    std::set<std::uint32_t> others; // runs whose RunControl names another commander
    std::set<std::uint32_t> realtime; // runs whose RunControl asked for MODE_REALTIME
};

bool finite_state(const harbour_msg_ShipState& s)
{
    return std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.psi) && std::isfinite(s.u)
        && std::isfinite(s.v) && std::isfinite(s.r) && std::isfinite(s.t);
}

} // namespace

std::unique_ptr<policy> make_policy(
    std::function<dynamics::command(const dynamics::state&, const guidance::docking_goal&)> fn)
{
    return std::make_unique<function_policy>(std::move(fn));
}

struct commander_node::impl {
    commander_options opt;
    std::unique_ptr<policy> pol;
    dds::participant pp;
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
    dds::guard_condition guard;
    dds::waitset ws;
    std::vector<std::function<void()>> extras;
    std::atomic<bool> stop_requested{false};
    // Guards everything below and the policy: the loop thread and the receive callback use it.
    std::mutex mutex;
    std::string fatal; // an exception from the receive callback, rethrown by run()
    // Every ShipCommand and RunEvent leaves through it, in order, without ever blocking.
    dds::outbox out;
    commander_counters counters;
    std::vector<std::unique_ptr<vessel>> vessels;
    struct arrived {
        harbour_msg_ShipState s;
        dds_time_t written; // source timestamp
    };
    std::vector<arrived> latest; // per wake: newest state per vessel to answer

    impl(commander_options o, std::unique_ptr<policy> p)
        : opt(std::move(o))
        , pol(std::move(p))
        , pp(opt.domain)
        , t_state(pp)
        , t_command(pp)
        , t_goal(pp)
        , t_control(pp)
        , t_event(pp)
        , r_state(pp, t_state, dds::qos::state_stream())
        , r_goal(pp, t_goal, dds::qos::latched())
        , r_control(pp, t_control, dds::qos::latched())
        , w_command(pp, t_command, dds::qos::state_stream_nonblocking())
        , w_event(pp, t_event, dds::qos::events_nonblocking())
        , c_state(r_state)
        , c_goal(r_goal)
        , c_control(r_control)
        , guard(pp)
        , ws(pp)
    {
        if (!pol) {
            throw std::invalid_argument("commander_node: no policy");
        }
        if (opt.listener_dispatch) {
            // The lockstep hot path on Cyclone's receive thread: no hop to this loop's thread.
            r_state.on_data_available([this] { on_states_callback(); });
        } else {
            ws.attach(c_state, tok_state);
        }
        ws.attach(c_goal, tok_goal);
        ws.attach(c_control, tok_control);
        ws.attach(guard, tok_guard);
    }

    // Deleting the participant first deletes every reader, and Cyclone waits for a running
    // data-available callback: none can run while the members below are being destroyed.
    ~impl() { pp.reset(); }

    bool serves(std::string_view id) const { return opt.vessel.empty() || opt.vessel == id; }

    vessel& find_or_add(std::string_view id)
    {
        for (auto& v : vessels) {
            if (v->id == id) {
                return *v;
            }
        }
        auto v = std::make_unique<vessel>();
        v->id = std::string(id);
        vessels.push_back(std::move(v));
        return *vessels.back();
    }

    template <class T> void send(const dds::writer<T>& w, const T& sample)
    {
        if (!out.write(w, sample)) {
            guard.trigger(); // the loop thread drains the outbox
        }
    }

    void publish_command(const harbour_msg_ShipState& s, const dynamics::command& c)
    {
        harbour_msg_ShipCommand m{};
        std::copy(std::begin(s.vessel_id), std::end(s.vessel_id), std::begin(m.vessel_id));
        m.run_id = s.run_id;
        m.step = s.step;
        m.t = s.t;
        m.rudder = c.rudder_rad;
        m.rpm = c.rpm;
        m.source = to_wire(opt.source);
        send(w_command, m);
        ++counters.commands_out;
    }

    void publish_event(
        const harbour_msg_ShipState& s, harbour_msg_EventKind kind, std::string_view reason)
    {
        harbour_msg_RunEvent e{};
        std::copy(std::begin(s.vessel_id), std::end(s.vessel_id), std::begin(e.vessel_id));
        e.run_id = s.run_id;
        e.kind = kind;
        e.step = s.step;
        e.t = s.t;
        e.x = s.x;
        e.y = s.y;
        e.psi = s.psi;
        e.u = s.u;
        e.v = s.v;
        e.r = s.r;
        dds::set_string_truncated(e.origin, opt.name);
        dds::set_string_truncated(e.reason, reason);
        send(w_event, e);
    }

    void fault(vessel& v, const harbour_msg_ShipState& s, const std::string& reason)
    {
        ++counters.faults;
        v.done.insert(s.run_id);
        publish_event(s, harbour_msg_EVENT_FAULT, reason);
        spdlog::warn("{} run {}: FAULT at step {}: {}", v.id, s.run_id, s.step, reason);
    }

    bool goal_for(const vessel& v, std::uint32_t run_id) const
    {
        return v.have_goal && (v.goal.run_id == run_id || v.goal.run_id == 0);
    }

    // Docking check on every state in order (none may be skipped), returns whether the state
    // still needs an answer.
    bool check(vessel& v, const harbour_msg_ShipState& s)
    {
        if (!finite_state(s)) {
            fault(v, s,
                fmt::format("non-finite ShipState at step {} (x {}, y {}, psi {})", s.step, s.x,
                    s.y, s.psi));
            return false;
        }
        const auto& g = v.goal;
        if (!(std::isfinite(g.x) && std::isfinite(g.y) && std::isfinite(g.psi)
                && std::isfinite(g.tolerance) && g.tolerance >= 0.0)) {
            fault(v, s, "invalid DockingGoal (non-finite target or negative tolerance)");
            return false;
        }
        const guidance::docking_goal goal{g.x, g.y, g.psi, g.tolerance};
        const dynamics::state st{s.x, s.y, s.psi, s.u, s.v, s.r};
        if (guidance::is_docked(st, goal)) {
            publish_command(s, dynamics::command{0.0, 0.0});
            publish_event(s, harbour_msg_EVENT_DOCKED, "");
            v.done.insert(s.run_id);
            ++counters.docked;
            const auto e = guidance::error_to(st, goal);
            spdlog::info("{} run {}: DOCKED at step {} (t {:.1f} s), error x {:.2f} m, y {:.2f} m, "
                         "psi {:.2f}°",
                v.id, s.run_id, s.step, s.t, e.x_m, e.y_m, e.psi_rad * 180.0 / std::numbers::pi);
            return false;
        }
        return true;
    }

    void answer(vessel& v, const harbour_msg_ShipState& s, dds_time_t written)
    {
        const guidance::docking_goal goal{v.goal.x, v.goal.y, v.goal.psi, v.goal.tolerance};
        const dynamics::state st{s.x, s.y, s.psi, s.u, s.v, s.r};
        step_info info;
        info.vessel = v.id;
        info.run_id = s.run_id;
        info.step = s.step;
        info.t_s = s.t;
        info.realtime = v.realtime.count(s.run_id) != 0;
        info.pose_valid = (s.valid & harbour_msg_STATE_VALID_POSE) != 0;
        info.velocity_valid = (s.valid & harbour_msg_STATE_VALID_VELOCITY) != 0;
        if (written > 0) {
            info.age_s = std::max(0.0, static_cast<double>(dds_time() - written) * 1e-9);
        }
        dynamics::command c;
        try {
            c = pol->command_at(info, st, goal);
        } catch (const common::domain_error& e) {
            publish_command(s, dynamics::command{0.0, 0.0});
            fault(v, s, e.what());
            return;
        }
        if (!(std::isfinite(c.rudder_rad) && std::isfinite(c.rpm))) {
            publish_command(s, dynamics::command{0.0, 0.0});
            fault(v, s,
                fmt::format("policy gave a non-finite command (rudder {} rad, rpm {})",
                    c.rudder_rad, c.rpm));
            return;
        }
        publish_command(s, c);
    }

    // Returns the state if it should be answered, after the docking check.
    void on_state(const harbour_msg_ShipState& s, dds_time_t written)
    {
        ++counters.states_in;
        const std::string_view id = dds::get_string(s.vessel_id);
        if (!serves(id)) {
            ++counters.states_ignored;
            return;
        }
        vessel& v = find_or_add(id);
        if (v.done.count(s.run_id) != 0 || v.others.count(s.run_id) != 0) {
            ++counters.states_ignored;
            return;
        }
        if (s.run_id != v.current_run) {
            v.current_run = s.run_id;
            ++counters.runs;
            pol->on_run_start(v.id, s.run_id);
        }
        if (!goal_for(v, s.run_id)) {
            // The goal and the first state travel on different topics; keep the newest state
            // and answer it when the goal arrives.
            ++counters.waited_for_goal;
            v.pending = s;
            v.pending_written = written;
            v.have_pending = true;
            return;
        }
        if (!check(v, s)) {
            return;
        }
        for (auto& l : latest) {
            if (dds::get_string(l.s.vessel_id) == id) {
                ++counters.states_skipped;
                l = arrived{s, written};
                return;
            }
        }
        latest.push_back(arrived{s, written});
    }

    void on_goal(const harbour_msg_DockingGoal& g)
    {
        ++counters.goals_in;
        const std::string_view id = dds::get_string(g.vessel_id);
        if (!serves(id)) {
            return;
        }
        vessel& v = find_or_add(id);
        v.goal = g;
        v.have_goal = true;
        if (v.have_pending && goal_for(v, v.pending.run_id)
            && v.done.count(v.pending.run_id) == 0) {
            v.have_pending = false;
            if (check(v, v.pending)) {
                answer(v, v.pending, v.pending_written);
            }
        }
    }

    void on_control(const harbour_msg_RunControl& rc)
    {
        const std::string_view id = dds::get_string(rc.vessel_id);
        if (!serves(id) || rc.action != harbour_msg_ACTION_START) {
            return;
        }
        const std::string_view who = dds::get_string(rc.commander);
        if (!who.empty() && who != opt.name) {
            find_or_add(id).others.insert(rc.run_id);
        }
        if (rc.mode == harbour_msg_MODE_REALTIME) {
            find_or_add(id).realtime.insert(rc.run_id);
        }
    }

    // Takes the states that arrived and answers them. Called with `mutex` held.
    void take_states()
    {
        latest.clear();
        r_state.take_each([&](const harbour_msg_ShipState& s, const dds_sample_info_t& info) {
            on_state(s, info.source_timestamp);
        });
        for (const auto& a : latest) {
            answer(find_or_add(dds::get_string(a.s.vessel_id)), a.s, a.written);
        }
    }

    void on_states_callback()
    {
        std::lock_guard lock(mutex);
        try {
            take_states();
        } catch (const std::exception& e) {
            if (fatal.empty()) {
                fatal = e.what();
            }
            guard.trigger();
        }
    }

    void run()
    {
        spdlog::info("commander '{}' on domain {}, serving {}, {} dispatch", opt.name, opt.domain,
            opt.vessel.empty() ? std::string("every vessel") : "'" + opt.vessel + "'",
            opt.listener_dispatch ? "listener" : "waitset");
        std::unique_lock lock(mutex);
        while (!stop_requested.load(std::memory_order_relaxed)
            && !dds::shutdown_signals::requested()) {
            lock.unlock();
            const auto woke = ws.wait(dds::forever);
            lock.lock();
            if (!fatal.empty()) {
                throw std::runtime_error(fatal);
            }
            bool state = false, goal = false, control = false, guarded = false;
            for (dds_attach_t t : woke) {
                state |= t == tok_state;
                goal |= t == tok_goal;
                control |= t == tok_control;
                guarded |= t == tok_guard;
                if (t >= tok_extra && static_cast<std::size_t>(t - tok_extra) < extras.size()) {
                    extras[static_cast<std::size_t>(t - tok_extra)]();
                }
            }
            if (guarded && guard.take() && (stop_requested || dds::shutdown_signals::requested())) {
                break;
            }
            if (control) {
                r_control.take_each([&](const harbour_msg_RunControl& rc,
                                        const dds_sample_info_t&) { on_control(rc); });
            }
            if (goal) {
                r_goal.take_each([&](const harbour_msg_DockingGoal& g, const dds_sample_info_t&) {
                    on_goal(g);
                });
            }
            if (state) {
                take_states();
            }
            if (!out.empty()) {
                out.drain(lock);
            }
        }
        spdlog::info("{}", summary());
    }

    std::string summary() const
    {
        const auto& c = counters;
        return fmt::format(
            "{} summary: runs {} (docked {}, fault {}); states in {} (ignored {}, "
            "skipped {}, waited for goal {}); commands out {}; goals in {}; deferred writes {}",
            opt.name, c.runs, c.docked, c.faults, c.states_in, c.states_ignored, c.states_skipped,
            c.waited_for_goal, c.commands_out, c.goals_in, out.deferred());
    }
};

commander_node::commander_node(commander_options options, std::unique_ptr<policy> p)
    : impl_(std::make_unique<impl>(std::move(options), std::move(p)))
{
}

commander_node::~commander_node() = default;

const dds::participant& commander_node::participant() const
{
    return impl_->pp;
}

void commander_node::attach(const dds::entity& condition, std::function<void()> on_trigger)
{
    const auto token = tok_extra + static_cast<dds_attach_t>(impl_->extras.size());
    impl_->ws.attach(condition, token);
    impl_->extras.push_back(std::move(on_trigger));
}

void commander_node::run()
{
    impl_->run();
}

void commander_node::stop()
{
    impl_->stop_requested = true;
    impl_->guard.trigger();
}

const dds::guard_condition& commander_node::wake_guard() const
{
    return impl_->guard;
}

const commander_counters& commander_node::counters() const
{
    return impl_->counters;
}

std::string commander_node::summary() const
{
    return impl_->summary();
}

} // namespace harbour::commander
