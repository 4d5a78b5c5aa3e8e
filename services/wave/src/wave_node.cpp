// The wave provider node: RunControl and ShipState in, WaveForce (and, for bad parameters,
// RunEvent FAULT) out. Hot path (listener dispatch, the default): Cyclone's receive thread takes
// the states → evaluates the model → writes, never blocking (dds::outbox); the loop thread
// handles RunControl, drains what could not be sent at once, and shutdown.

#include "harbour/wave_node/wave_node.hpp"

#include "harbour/common/error.hpp"
#include "harbour/common/sim_time.hpp"
#include "harbour/wave_node/wave_message.hpp"
#include "harbour/waves/wave_model.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <set>
#include <string_view>
#include <vector>

namespace harbour::wave_node {

namespace {

using steady = std::chrono::steady_clock;

constexpr dds_attach_t tok_control = 1;
constexpr dds_attach_t tok_state = 2;
constexpr dds_attach_t tok_guard = 3;

// States that arrive before their run's START (the two come from different writers, so DDS does
// not order them) wait here; more than this per vessel and the oldest are dropped.
constexpr std::size_t max_early_states = 64;

constexpr double deg_per_rad = 180.0 / std::numbers::pi;

struct vessel_run {
    std::string id;
    bool active = false;
    std::uint32_t run_id = 0;
    std::unique_ptr<waves::wave_model> model;
    std::int64_t last_step = -1;
    double eta[3] = {0, 0, 0}; // sent with WaveForce(last_step): surge m, sway m, yaw rad
    std::set<std::uint32_t> started; // run ids whose START was handled (replays are ignored)
    std::vector<harbour_msg_ShipState> early;
};

} // namespace

struct wave_node::impl {
    wave_options opt;
    dds::participant pp;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::topic<harbour_msg_WaveForce> t_wave;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::reader<harbour_msg_RunControl> r_control;
    dds::reader<harbour_msg_ShipState> r_state;
    dds::writer<harbour_msg_WaveForce> w_wave;
    dds::writer<harbour_msg_RunEvent> w_event;
    dds::read_condition c_control, c_state;
    dds::guard_condition guard;
    dds::waitset ws;
    std::atomic<bool> stop_requested{false};
    // Guards everything below: the loop thread and the receive callback both use it.
    std::mutex mutex;
    std::string fatal; // an exception from the receive callback, rethrown by run()
    dds::outbox out; // every WaveForce and RunEvent leaves through it, in order, never blocking
    wave_counters counters;
    std::vector<std::unique_ptr<vessel_run>> vessels;

    explicit impl(wave_options o)
        : opt(std::move(o))
        , pp(opt.domain)
        , t_control(pp)
        , t_state(pp)
        , t_wave(pp)
        , t_event(pp)
        , r_control(pp, t_control, dds::qos::latched())
        , r_state(pp, t_state, dds::qos::state_stream())
        , w_wave(pp, t_wave, dds::qos::state_stream_nonblocking())
        , w_event(pp, t_event, dds::qos::events_nonblocking())
        , c_control(r_control)
        , c_state(r_state)
        , guard(pp)
        , ws(pp)
    {
        waves::validate(opt.hull);
        if (opt.listener_dispatch) {
            // The lockstep hot path on Cyclone's receive thread: no hop to the loop's thread.
            r_state.on_data_available([this] { on_states_callback(); });
        } else {
            ws.attach(c_state, tok_state);
        }
        ws.attach(c_control, tok_control);
        ws.attach(guard, tok_guard);
    }

    // Deleting the participant first deletes the readers, and Cyclone waits for a running
    // data-available callback: none runs while the members are destroyed.
    ~impl() { pp.reset(); }

    template <class T> void send(const dds::writer<T>& w, const T& sample)
    {
        if (!out.write(w, sample)) {
            guard.trigger(); // the loop thread drains the outbox
        }
    }

    // Takes the states that arrived and answers them. Called with `mutex` held.
    void take_states()
    {
        r_state.take_each(
            [&](const harbour_msg_ShipState& s, const dds_sample_info_t&) { on_state(s); });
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

    bool serves(std::string_view id) const { return opt.vessel.empty() || id == opt.vessel; }

    vessel_run& find_or_add(std::string_view id)
    {
        for (auto& v : vessels) {
            if (v->id == id) {
                return *v;
            }
        }
        vessels.push_back(std::make_unique<vessel_run>());
        vessels.back()->id = std::string(id);
        return *vessels.back();
    }

    void publish_fault(const vessel_run& v, std::uint32_t run_id, std::int64_t step, double t,
        double x, double y, double psi, const std::string& reason)
    {
        harbour_msg_RunEvent e{};
        dds::set_string(e.vessel_id, v.id);
        e.run_id = run_id;
        e.kind = harbour_msg_EVENT_FAULT;
        e.step = step;
        e.t = t;
        e.x = x;
        e.y = y;
        e.psi = psi;
        dds::set_string_truncated(e.origin, opt.name);
        dds::set_string_truncated(e.reason, reason);
        send(w_event, e);
        spdlog::error("{} run {}: FAULT at step {}: {}", v.id, run_id, step, reason);
    }

    void on_control(const harbour_msg_RunControl& rc)
    {
        const std::string_view id = dds::get_string(rc.vessel_id);
        if (!serves(id)) {
            return;
        }
        vessel_run& v = find_or_add(id);
        if (rc.action == harbour_msg_ACTION_STOP) {
            if (v.active && v.run_id == rc.run_id) {
                v.active = false;
                spdlog::debug("{} run {}: stopped", v.id, v.run_id);
            }
            return;
        }
        if (rc.action == harbour_msg_ACTION_RESET) {
            v.active = false;
            return;
        }
        if (rc.action != harbour_msg_ACTION_START || v.started.count(rc.run_id) != 0) {
            return;
        }
        v.started.insert(rc.run_id);
        v.active = false;
        v.model.reset();
        v.run_id = rc.run_id;
        v.last_step = -1;
        std::fill(std::begin(v.eta), std::end(v.eta), 0.0);
        if (rc.condition != harbour_msg_CONDITION_WAVES) {
            ++counters.runs_calm;
            spdlog::debug("{} run {}: calm water, no wave forces", v.id, v.run_id);
            drop_early(v, rc.run_id);
            return;
        }
        const waves::wave_params p = from_message(rc.waves, rc.seed);
        try {
            v.model = waves::make_wave_model(p, opt.hull);
        } catch (const common::input_error& e) {
            ++counters.runs_rejected;
            drop_early(v, rc.run_id);
            publish_fault(v, rc.run_id, 0, 0.0, rc.x0, rc.y0, rc.psi0,
                std::string("bad wave parameters: ") + e.what());
            return;
        }
        v.active = true;
        ++counters.runs_started;
        if (p.model == "irregular") {
            spdlog::info("{} run {}: irregular waves Hs {:.3f} m, Tp {:.2f} s, gamma {:.1f}, {} "
                         "components, towards {:.1f} deg, seed {}",
                v.id, v.run_id, p.hs_m, p.tp_s, p.gamma, p.components,
                p.direction_rad * deg_per_rad, p.seed);
        } else {
            spdlog::info("{} run {}: {} waves a {:.3f} m, lambda {:.3f} m, towards {:.1f} deg",
                v.id, v.run_id, p.model, p.amplitude_m, waves::wavelength_of(p, opt.hull),
                p.direction_rad * deg_per_rad);
        }
        // States of this run that overtook its START, in step order.
        std::vector<harbour_msg_ShipState> mine;
        for (const auto& s : v.early) {
            if (s.run_id == rc.run_id) {
                mine.push_back(s);
            }
        }
        drop_early(v, rc.run_id);
        std::sort(
            mine.begin(), mine.end(), [](const auto& a, const auto& b) { return a.step < b.step; });
        for (const auto& s : mine) {
            answer(v, s);
        }
    }

    static void drop_early(vessel_run& v, std::uint32_t run_id)
    {
        std::erase_if(v.early, [&](const harbour_msg_ShipState& s) { return s.run_id == run_id; });
    }

    void on_state(const harbour_msg_ShipState& s)
    {
        ++counters.states_in;
        const std::string_view id = dds::get_string(s.vessel_id);
        if (!serves(id)) {
            ++counters.states_ignored;
            return;
        }
        vessel_run& v = find_or_add(id);
        if (v.started.count(s.run_id) == 0) {
            // Its START has not been read yet: keep it until it is.
            ++counters.states_early;
            if (v.early.size() >= max_early_states) {
                v.early.erase(v.early.begin());
            }
            v.early.push_back(s);
            return;
        }
        if (!v.active || s.run_id != v.run_id) {
            ++counters.states_ignored;
            return;
        }
        answer(v, s);
    }

    void answer(vessel_run& v, const harbour_msg_ShipState& s)
    {
        if (s.step <= v.last_step) {
            ++counters.states_ignored;
            return;
        }
        // ShipState(k) carries the maneuvering pose plus the displacement of WaveForce(k−1).
        const bool follows = s.step == v.last_step + 1;
        const double eta_s = follows ? v.eta[0] : 0.0;
        const double eta_w = follows ? v.eta[1] : 0.0;
        const double eta_y = follows ? v.eta[2] : 0.0;
        waves::ship_pose pose;
        pose.psi_rad = s.psi - eta_y;
        const double c = std::cos(pose.psi_rad), sn = std::sin(pose.psi_rad);
        pose.x_m = s.x - (eta_s * c - eta_w * sn);
        pose.y_m = s.y - (eta_s * sn + eta_w * c);
        const waves::ship_velocity vel{s.u, s.v, s.r};
        waves::wave_response r;
        const auto t0 = steady::now();
        try {
            if (!std::isfinite(s.t)) {
                throw common::domain_error("wave model: non-finite sim time");
            }
            r = v.model->evaluate(
                pose, vel, common::sim_time(common::sim_duration::from_seconds(s.t)));
        } catch (const common::domain_error& e) {
            ++counters.faults;
            v.active = false;
            publish_fault(v, v.run_id, s.step, s.t, s.x, s.y, s.psi,
                std::string("wave forces for step ") + std::to_string(s.step) + ": " + e.what());
            return;
        }
        counters.eval_s += std::chrono::duration<double>(steady::now() - t0).count();
        harbour_msg_WaveForce w{};
        std::copy(std::begin(s.vessel_id), std::end(s.vessel_id), std::begin(w.vessel_id));
        w.run_id = s.run_id;
        w.step = s.step;
        w.t = s.t;
        w.x_n = r.mean.x_n;
        w.y_n = r.mean.y_n;
        w.n_nm = r.mean.n_nm;
        w.eta_surge_m = r.eta.surge_m;
        w.eta_sway_m = r.eta.sway_m;
        w.eta_yaw_rad = r.eta.yaw_rad;
        send(w_wave, w);
        ++counters.forces_out;
        v.last_step = s.step;
        v.eta[0] = r.eta.surge_m;
        v.eta[1] = r.eta.sway_m;
        v.eta[2] = r.eta.yaw_rad;
    }

    void run()
    {
        spdlog::info(
            "wave provider '{}' on domain {}, serving {} (box {:.2f} x {:.2f} x {:.3f} m), "
            "{} dispatch",
            opt.name, opt.domain,
            opt.vessel.empty() ? std::string("every vessel") : "'" + opt.vessel + "'",
            opt.hull.length_m, opt.hull.breadth_m, opt.hull.draft_m,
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
            bool control = false, state = false, guarded = false;
            for (dds_attach_t t : woke) {
                control |= t == tok_control;
                state |= t == tok_state;
                guarded |= t == tok_guard;
            }
            if (guarded && guard.take()
                && (stop_requested.load() || dds::shutdown_signals::requested())) {
                break;
            }
            // Controls first, so a START and the states that follow it in one wake-up are
            // handled in the order they were meant.
            if (control) {
                r_control.take_each([&](const harbour_msg_RunControl& rc,
                                        const dds_sample_info_t&) { on_control(rc); });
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
        return fmt::format("wave summary: runs {} in waves ({} rejected), {} calm; states in {} "
                           "(ignored {}, early {}); forces out {}; faults {}; model time {:.3f} s "
                           "({:.1f} us per force); deferred writes {}",
            c.runs_started, c.runs_rejected, c.runs_calm, c.states_in, c.states_ignored,
            c.states_early, c.forces_out, c.faults, c.eval_s,
            c.forces_out > 0 ? 1e6 * c.eval_s / static_cast<double>(c.forces_out) : 0.0,
            out.deferred());
    }
};

wave_node::wave_node(wave_options options)
    : impl_(std::make_unique<impl>(std::move(options)))
{
}

wave_node::~wave_node() = default;

void wave_node::run()
{
    impl_->run();
}

void wave_node::stop()
{
    impl_->stop_requested.store(true);
    impl_->guard.trigger();
}

const dds::guard_condition& wave_node::wake_guard() const
{
    return impl_->guard;
}

const wave_counters& wave_node::counters() const
{
    return impl_->counters;
}

std::string wave_node::summary() const
{
    return impl_->summary();
}

} // namespace harbour::wave_node
