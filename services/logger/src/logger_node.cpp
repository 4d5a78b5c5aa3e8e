#include "harbour/logger/logger_node.hpp"

#include "harbour/logstore/records.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <bit>
#include <map>
#include <set>
#include <thread>

namespace harbour::logger {

namespace {

constexpr dds_attach_t token_guard = 0;
constexpr dds_attach_t token_data = 1;

const char* command_source_name(harbour_msg_CommandSource s)
{
    switch (s) {
    case harbour_msg_COMMANDER_PILOT:
        return "PILOT";
    case harbour_msg_COMMANDER_ANN:
        return "ANN";
    case harbour_msg_COMMANDER_MANUAL:
        return "MANUAL";
    }
    return "UNKNOWN";
}

std::string wave_json(const harbour_msg_RunControl& c)
{
    if (c.condition != harbour_msg_CONDITION_WAVES) {
        return {};
    }
    const auto& w = c.waves;
    nlohmann::ordered_json j;
    j["model"] = std::string(dds::get_string(w.model));
    j["amplitude_m"] = w.amplitude_m;
    j["wavelength_m"] = w.wavelength_m;
    j["direction_rad"] = w.direction_rad;
    j["phase_rad"] = w.phase_rad;
    j["reflection"] = w.reflection;
    j["hs_m"] = w.hs_m;
    j["tp_s"] = w.tp_s;
    j["gamma"] = w.gamma;
    j["components"] = w.components;
    j["table_path"] = std::string(dds::get_string(w.table_path));
    return j.dump();
}

} // namespace

struct logger_node::impl {
    explicit impl(logger_options o)
        : opt(std::move(o))
        , writer(opt.db_path, opt.batching)
        , pp(opt.domain)
        , t_state(pp)
        , t_command(pp)
        , t_wave(pp)
        , t_control(pp)
        , t_goal(pp)
        , t_event(pp)
        , r_state(pp, t_state, dds::qos::state_stream())
        , r_command(pp, t_command, dds::qos::state_stream())
        , r_wave(pp, t_wave, dds::qos::state_stream())
        , r_control(pp, t_control, dds::qos::latched())
        , r_goal(pp, t_goal, dds::qos::latched())
        , r_event(pp, t_event, dds::qos::events())
        , c_state(r_state)
        , c_command(r_command)
        , c_wave(r_wave)
        , c_control(r_control)
        , c_goal(r_goal)
        , c_event(r_event)
        , guard(pp)
        , ws(pp)
    {
        ws.attach(guard, token_guard);
        for (const dds::entity* c :
            {static_cast<const dds::entity*>(&c_state), static_cast<const dds::entity*>(&c_command),
                static_cast<const dds::entity*>(&c_wave),
                static_cast<const dds::entity*>(&c_control),
                static_cast<const dds::entity*>(&c_goal),
                static_cast<const dds::entity*>(&c_event)}) {
            ws.attach(*c, token_data);
        }
    }

    // Whether a sample belongs in the log; counts and explains the ones that do not.
    bool accept(std::string_view vessel, std::uint32_t run_id, long long step, const char* what)
    {
        if (!opt.vessel.empty() && vessel != opt.vessel) {
            ++counters.ignored;
            return false;
        }
        if (run_id == 0 || step < 0) {
            ++counters.ignored;
            spdlog::debug(
                "ignored {} with run_id {} step {} (not part of a run)", what, run_id, step);
            return false;
        }
        auto [it, inserted] = run_vessel.emplace(run_id, std::string(vessel));
        if (!inserted && it->second != vessel) {
            // runs.run_id is the primary key: two vessels may not share one in a log.
            ++counters.ignored;
            if (warned_clash.insert(run_id).second) {
                spdlog::warn("run {} already belongs to vessel '{}'; ignoring '{}' samples of it",
                    run_id, it->second, vessel);
            }
            return false;
        }
        if (ended.count(run_id) != 0) {
            // The state after a run's last command comes after its terminal event: commit it at
            // once, so that a run is complete on disk soon after it ends.
            flush_now = true;
        }
        return true;
    }

    void take_controls()
    {
        r_control.take_each([this](const harbour_msg_RunControl& c, const dds_sample_info_t&) {
            const auto vessel = dds::get_string(c.vessel_id);
            if (c.action != harbour_msg_ACTION_START) {
                spdlog::debug("RunControl {} for run {} of '{}'",
                    c.action == harbour_msg_ACTION_STOP ? "STOP" : "RESET", c.run_id, vessel);
                return;
            }
            if (!accept(vessel, c.run_id, 0, "RunControl")) {
                return;
            }
            ++counters.controls;
            logstore::run_info r;
            r.run_id = c.run_id;
            r.vessel_id = std::string(vessel);
            r.condition = c.condition == harbour_msg_CONDITION_WAVES ? "waves" : "calm";
            r.x0 = c.x0;
            r.y0 = c.y0;
            r.psi0 = c.psi0;
            r.u0 = c.u0;
            r.v0 = c.v0;
            r.r0 = c.r0;
            r.commander = std::string(dds::get_string(c.commander));
            r.mode = c.mode == harbour_msg_MODE_REALTIME ? "realtime" : "lockstep";
            r.seed = std::bit_cast<std::int64_t>(static_cast<std::uint64_t>(c.seed));
            r.dt = c.dt;
            r.substeps = c.substeps;
            r.warp = c.warp;
            r.time_limit_s = c.time_limit_s;
            r.wave_json = wave_json(c);
            writer.begin_run(r);
            spdlog::info("run {} of '{}' started: {} {} from ({:.2f} m, {:.2f} m, {:.2f} rad), "
                         "commander '{}'",
                r.run_id, r.vessel_id, r.condition, r.mode, r.x0, r.y0, r.psi0, r.commander);
        });
        r_goal.take_each([this](const harbour_msg_DockingGoal& g, const dds_sample_info_t&) {
            const auto vessel = dds::get_string(g.vessel_id);
            if (!accept(vessel, g.run_id, 0, "DockingGoal")) {
                return;
            }
            ++counters.goals;
            writer.set_goal(g.run_id, std::string(vessel), g.x, g.y, g.psi, g.tolerance);
        });
    }

    void take_samples()
    {
        r_state.take_each([this](const harbour_msg_ShipState& s, const dds_sample_info_t&) {
            const auto vessel = dds::get_string(s.vessel_id);
            if (!accept(vessel, s.run_id, s.step, "ShipState")) {
                return;
            }
            ++counters.states;
            writer.add_state(
                {s.run_id, s.step, s.t, s.x, s.y, s.psi, s.u, s.v, s.r}, std::string(vessel));
        });
        r_command.take_each([this](const harbour_msg_ShipCommand& c, const dds_sample_info_t&) {
            const auto vessel = dds::get_string(c.vessel_id);
            if (!accept(vessel, c.run_id, c.step, "ShipCommand")) {
                return;
            }
            ++counters.commands;
            writer.add_command(
                {c.run_id, c.step, c.t, c.rudder, c.rpm, command_source_name(c.source)},
                std::string(vessel));
        });
        r_wave.take_each([this](const harbour_msg_WaveForce& w, const dds_sample_info_t&) {
            const auto vessel = dds::get_string(w.vessel_id);
            if (!accept(vessel, w.run_id, w.step, "WaveForce")) {
                return;
            }
            ++counters.waves;
            writer.add_wave({w.run_id, w.step, w.t, w.x_n, w.y_n, w.n_nm, w.eta_surge_m,
                                w.eta_sway_m, w.eta_yaw_rad},
                std::string(vessel));
        });
    }

    void take_events()
    {
        r_event.take_each([this](const harbour_msg_RunEvent& e, const dds_sample_info_t&) {
            const auto vessel = dds::get_string(e.vessel_id);
            if (!accept(vessel, e.run_id, e.step, "RunEvent")) {
                return;
            }
            ++counters.events;
            logstore::event_row row{e.run_id, dds::event_kind_name(e.kind), e.step, e.t, e.x, e.y,
                e.psi, e.u, e.v, e.r, std::string(dds::get_string(e.origin)),
                std::string(dds::get_string(e.reason))};
            writer.add_event(row, std::string(vessel));
            if (logstore::is_terminal(row.kind)) {
                ended.insert(e.run_id);
                spdlog::info("run {} {} at step {} (t = {:.1f} s) by {}{}{}", e.run_id, row.kind,
                    e.step, e.t, row.origin, row.reason.empty() ? "" : ": ", row.reason);
            }
        });
    }

    void report_gaps()
    {
        for (const auto& g : writer.take_gaps()) {
            ++counters.gaps;
            counters.missing_steps += static_cast<std::uint64_t>(g.count);
            spdlog::warn("run {}: gap in {}: steps {}..{} missing ({} steps)", g.run_id, g.stream,
                g.first_missing, g.first_missing + g.count - 1, g.count);
        }
    }

    void drain()
    {
        take_controls();
        take_samples();
        take_events();
        if (flush_now) {
            writer.flush();
            flush_now = false;
        }
    }

    logger_options opt;
    logstore::writer writer; // first: a bad --db fails before any DDS entity exists
    dds::participant pp;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::topic<harbour_msg_ShipCommand> t_command;
    dds::topic<harbour_msg_WaveForce> t_wave;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_DockingGoal> t_goal;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::reader<harbour_msg_ShipState> r_state;
    dds::reader<harbour_msg_ShipCommand> r_command;
    dds::reader<harbour_msg_WaveForce> r_wave;
    dds::reader<harbour_msg_RunControl> r_control;
    dds::reader<harbour_msg_DockingGoal> r_goal;
    dds::reader<harbour_msg_RunEvent> r_event;
    dds::read_condition c_state, c_command, c_wave, c_control, c_goal, c_event;
    dds::guard_condition guard;
    dds::waitset ws;

    std::atomic<bool> stop_requested{false};
    std::map<std::int64_t, std::string> run_vessel;
    std::set<std::int64_t> warned_clash;
    std::set<std::int64_t> ended;
    bool flush_now = false;
    logger_counters counters;
};

logger_node::logger_node(logger_options options)
    : impl_(std::make_unique<impl>(std::move(options)))
{
    spdlog::info("logging domain {} {} to {}", impl_->opt.domain,
        impl_->opt.vessel.empty() ? "(every vessel)" : "vessel '" + impl_->opt.vessel + "'",
        impl_->opt.db_path);
}

logger_node::~logger_node() = default;

void logger_node::run()
{
    auto& m = *impl_;
    // The writer commits on its own clock; wake at least that often to honour it when quiet.
    const auto tick = std::min<std::chrono::nanoseconds>(
        m.opt.batching.batch_interval, std::chrono::milliseconds(100));
    auto last_drain = std::chrono::steady_clock::now();
    while (!m.stop_requested.load()) {
        for (dds_attach_t t : m.ws.wait(tick)) {
            if (t == token_guard) {
                m.guard.take();
                m.stop_requested = true;
            }
        }
        // Let samples gather for the rest of the interval (see logger_options::drain_interval);
        // a stop request is answered at once.
        const auto due = last_drain + m.opt.drain_interval;
        if (!m.stop_requested.load() && std::chrono::steady_clock::now() < due) {
            std::this_thread::sleep_until(due);
        }
        last_drain = std::chrono::steady_clock::now();
        m.drain();
        m.writer.poll();
        m.report_gaps();
    }
    // Whatever arrived before the signal is still in the readers: take it, then commit.
    m.drain();
    m.writer.flush();
    m.report_gaps();
    spdlog::info("{}", summary());
}

void logger_node::stop()
{
    impl_->stop_requested = true;
    impl_->guard.trigger();
}

const dds::guard_condition& logger_node::wake_guard() const
{
    return impl_->guard;
}

const logger_counters& logger_node::counters() const
{
    return impl_->counters;
}

std::string logger_node::summary() const
{
    const auto& c = impl_->counters;
    const auto& w = impl_->writer.counters();
    return fmt::format("logged {} states, {} commands, {} wave forces, {} events, {} runs "
                       "started; {} ignored, {} duplicates, {} gaps ({} missing steps), "
                       "{} commits to {}",
        c.states, c.commands, c.waves, c.events, c.controls, c.ignored, w.duplicates, c.gaps,
        c.missing_steps, w.commits, impl_->writer.path());
}

} // namespace harbour::logger
