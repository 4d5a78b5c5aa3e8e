// The logger's DDS edge: every sample to logstore::writer; verdicts as RunEvent LOGGED. Runs on the
// node's loop thread only (no receive-thread handlers): it is off every lockstep step's critical
// path, and takes from its readers at most every drain_interval.

#include "harbour/logger/logger_node.hpp"

#include "harbour/logstore/records.hpp"
#include "harbour/node/convert.hpp"
#include "harbour/node/presence.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <bit>
#include <map>
#include <set>
#include <utility>
#include <vector>

namespace harbour::logger {

namespace {

namespace ep = protocol::endpoint;
using clock = std::chrono::steady_clock;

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

const char* state_source_name(harbour_msg_StateSource s)
{
    switch (s) {
    case harbour_msg_SOURCE_SIMULATION:
        return logstore::source_simulation;
    case harbour_msg_SOURCE_GNSS:
        return logstore::source_gnss;
    case harbour_msg_SOURCE_REPLAY:
        return logstore::source_replay;
    }
    return "unknown";
}

logstore::state_row state_of(const harbour_msg_ShipState& s)
{
    return {s.run_id, s.step, s.t, s.x, s.y, s.psi, s.u, s.v, s.r};
}

// What the state adds to its pose; the fix only when the state says it has one.
logstore::state_nav nav_of(const harbour_msg_ShipState& s)
{
    logstore::state_nav n;
    n.source = state_source_name(s.source);
    n.valid = s.valid;
    n.measured_ns = s.measured_ns;
    n.h_accuracy_m = s.h_accuracy_m;
    if ((s.valid & harbour_msg_STATE_VALID_GEO) != 0) {
        n.lat_deg = s.lat_deg;
        n.lon_deg = s.lon_deg;
        n.fix_quality = s.fix_quality;
        n.datum_lat_deg = s.datum_lat_deg;
        n.datum_lon_deg = s.datum_lon_deg;
    }
    return n;
}

using run_id_key = std::pair<std::string, std::int64_t>;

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
    logger_options opt;
    logstore::writer writer; // first: a bad --db fails before any DDS entity exists
    dds::node n;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::topic<harbour_msg_ShipCommand> t_command;
    dds::topic<harbour_msg_WaveForce> t_wave;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_DockingGoal> t_goal;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::topic<harbour_msg_ShipState> t_truth;
    dds::topic<harbour_msg_ShipCommand> t_shadow;
    dds::reader<harbour_msg_ShipState> r_state;
    dds::reader<harbour_msg_ShipCommand> r_command;
    dds::reader<harbour_msg_WaveForce> r_wave;
    dds::reader<harbour_msg_RunControl> r_control;
    dds::reader<harbour_msg_DockingGoal> r_goal;
    dds::reader<harbour_msg_RunEvent> r_event;
    dds::reader<harbour_msg_ShipState> r_truth;
    dds::reader<harbour_msg_ShipCommand> r_shadow;
    dds::writer<harbour_msg_RunEvent> w_event;
    dds::read_condition c_state, c_command, c_wave, c_control, c_goal, c_event, c_truth, c_shadow;
    node::presence_link presence;
    logger_counters counters;
    // Runs that ended and wait for their verdict: when their terminal event was logged.
    std::map<run_id_key, clock::time_point> undecided;
    // Runs whose terminal event this session logged, and the truth runs it has seen: a truth
    // run waits for its verdict once both are known, in whichever order they come.
    std::set<run_id_key> ended;
    std::set<run_id_key> truth_runs;
    clock::time_point next_drain{};

    explicit impl(logger_options o)
        : opt(std::move(o))
        , writer(opt.db_path, opt.batching)
        , n(opt.domain, opt.dds_config)
        , t_state(n.pp())
        , t_command(n.pp())
        , t_wave(n.pp())
        , t_control(n.pp())
        , t_goal(n.pp())
        , t_event(n.pp())
        , t_truth(n.pp(), dds::truth_topic_name)
        , t_shadow(n.pp(), dds::shadow_command_topic_name)
        , r_state(n.pp(), t_state, dds::qos::state_stream())
        , r_command(n.pp(), t_command, dds::qos::state_stream())
        , r_wave(n.pp(), t_wave, dds::qos::state_stream())
        , r_control(n.pp(), t_control, dds::qos::latched_record())
        , r_goal(n.pp(), t_goal, dds::qos::latched_record())
        , r_event(n.pp(), t_event, dds::qos::events())
        , r_truth(n.pp(), t_truth, dds::qos::state_stream())
        , r_shadow(n.pp(), t_shadow, dds::qos::state_stream())
        , w_event(n.pp(), t_event, dds::qos::events())
        , c_state(r_state)
        , c_command(r_command)
        , c_wave(r_wave)
        , c_control(r_control)
        , c_goal(r_goal)
        , c_event(r_event)
        , c_truth(r_truth)
        , c_shadow(r_shadow)
        , presence(n, opt.name, protocol::role_bit(protocol::role::logger), opt.vessel)
    {
        presence.add(ep::state_reader, r_state);
        presence.add(ep::command_reader, r_command);
        presence.add(ep::wave_reader, r_wave);
        presence.add(ep::event_reader, r_event);
        presence.add(ep::event_writer, w_event);
        presence.add(ep::control_reader, r_control);
        presence.add(ep::goal_reader, r_goal);
        for (const dds::read_condition* c :
            {&c_state, &c_command, &c_wave, &c_control, &c_goal, &c_event, &c_truth, &c_shadow}) {
            n.on_trigger(*c, [this] { on_data(); });
        }
        n.on_timer([this](clock::time_point now) { on_timer(now); },
            [this]() -> std::optional<clock::time_point> { return next_deadline(); });
        // A restarted logger decides the runs an earlier one left undecided.
        const auto now = clock::now();
        // Live runs an earlier logger left open (it was killed) end here; they are decided with
        // the rest.
        for (const auto& key : writer.open_live_runs()) {
            writer.end_live_run(
                key, opt.name, "the logger that logged it ended without closing it");
        }
        for (const auto& key : writer.undecided_runs()) {
            undecided.emplace(key, now);
        }
        const auto unix_s = std::chrono::duration_cast<std::chrono::seconds>(
            std::chrono::system_clock::now().time_since_epoch())
                                .count();
        const std::int64_t live_id = writer.begin_live_session(unix_s);
        spdlog::debug("states of no run go to live run {}", live_id);
    }

    ~impl() { n.close(); }

    // Whether a sample belongs in the log; counts the ones that do not.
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
        heard(vessel, run_id);
        return true;
    }

    // A sample of an ended run still undecided: its patience starts again. A logger that falls
    // behind (a loaded machine, nice 10) still holds the run's last samples in its readers and the
    // writers' histories well after the terminal event; they are late, not lost.
    void heard(std::string_view vessel, std::uint32_t run_id)
    {
        if (undecided.empty()) {
            return;
        }
        if (auto it = undecided.find(run_id_key{std::string(vessel), std::int64_t{run_id}});
            it != undecided.end()) {
            it->second = clock::now();
        }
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

    // A ShipState of the feed (truth = false) or of the truth topic, as vessel "<v>.truth".
    void take_state(const harbour_msg_ShipState& s, bool truth)
    {
        const auto wire_vessel = dds::get_string(s.vessel_id);
        if (!opt.vessel.empty() && wire_vessel != opt.vessel) {
            ++counters.ignored;
            return;
        }
        const std::string vessel
            = truth ? logstore::truth_vessel(std::string(wire_vessel)) : std::string(wire_vessel);
        if (s.run_id != 0) {
            heard(vessel, s.run_id);
        }
        const auto nav = nav_of(s);
        if (s.run_id == 0) {
            // A feed outside any run (harbour-nav with nobody driving runs): the session's live
            // run.
            ++counters.live;
            writer.add_live_state(state_of(s), vessel, &nav);
            return;
        }
        if (!accept(wire_vessel, s.run_id, s.step, truth ? "truth ShipState" : "ShipState")) {
            return;
        }
        ++(truth ? counters.truth : counters.states);
        writer.add_state(state_of(s), vessel, &nav);
        if (truth) {
            run_id_key key{vessel, s.run_id};
            if (truth_runs.insert(key).second
                && ended.count({std::string(wire_vessel), s.run_id}) != 0) {
                undecided.emplace(std::move(key), clock::now());
            }
        }
    }

    void take_samples()
    {
        r_state.take_each([this](const harbour_msg_ShipState& s, const dds_sample_info_t&) {
            take_state(s, false);
        });
        r_truth.take_each([this](const harbour_msg_ShipState& s, const dds_sample_info_t&) {
            take_state(s, true);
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
        // What a commander in shadow would have commanded: labels beside the run, never the
        // command the plant obeyed.
        r_shadow.take_each([this](const harbour_msg_ShipCommand& c, const dds_sample_info_t&) {
            const auto vessel = dds::get_string(c.vessel_id);
            if (!accept(vessel, c.run_id, c.step, "ShipCommandShadow")) {
                return;
            }
            ++counters.shadow_commands;
            writer.add_shadow_command(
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
        const auto now = clock::now();
        r_event.take_each([&](const harbour_msg_RunEvent& e, const dds_sample_info_t&) {
            const auto vessel = dds::get_string(e.vessel_id);
            if (e.kind == harbour_msg_EVENT_LOGGED) {
                return; // a verdict, ours or another logger's: not part of the run
            }
            // A run that ended before its first state ends at step −1 (the plant's RunEvent).
            if (!accept(vessel, e.run_id, e.step == -1 ? 0 : e.step, "RunEvent")) {
                return;
            }
            ++counters.events;
            logstore::event_row row{e.run_id, dds::event_kind_name(e.kind), e.step, e.t, e.x, e.y,
                e.psi, e.u, e.v, e.r, std::string(dds::get_string(e.origin)),
                std::string(dds::get_string(e.reason))};
            writer.add_event(row, std::string(vessel));
            if (logstore::is_terminal(row.kind)) {
                run_id_key key{std::string(vessel), std::int64_t{e.run_id}};
                run_id_key truth{logstore::truth_vessel(key.first), key.second};
                ended.insert(key);
                undecided.emplace(std::move(key), now);
                if (truth_runs.count(truth) != 0 || writer.has_run({truth.first, truth.second})) {
                    undecided.emplace(std::move(truth), now);
                }
                spdlog::info("run {} of '{}' {} at step {} (t = {:.1f} s) by {}{}{}", e.run_id,
                    vessel, row.kind, e.step, e.t, row.origin, row.reason.empty() ? "" : ": ",
                    row.reason);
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

    void publish_verdict(
        const std::string& vessel, std::int64_t run_id, const logstore::run_verdict& v)
    {
        if (logstore::is_live_run_id(run_id) || logstore::is_truth_vessel(vessel)) {
            // Nobody waits for these (no RunControl named them), and neither fits the wire: a
            // live id is beyond 32 bits, "<vessel>.truth" may be beyond 31 characters.
            ++(v.complete ? counters.complete : counters.incomplete);
            spdlog::info("run {} of '{}' logged {}{}", run_id, vessel,
                v.complete ? "complete" : "INCOMPLETE: ", v.detail);
            return;
        }
        protocol::run_event e;
        e.vessel = vessel;
        e.run_id = static_cast<std::uint32_t>(run_id);
        e.kind = protocol::event_kind::logged;
        e.step = v.last_state_step;
        e.origin = opt.name;
        e.reason = v.complete ? "complete" : v.detail;
        harbour_msg_RunEvent m;
        node::to_wire(e, m);
        n.send(w_event, m);
        if (v.complete) {
            ++counters.complete;
            spdlog::debug("run {} of '{}' logged complete", run_id, vessel);
        } else {
            ++counters.incomplete;
            spdlog::warn("run {} of '{}' logged INCOMPLETE: {}", run_id, vessel, v.detail);
        }
    }

    using verdicts = std::vector<std::pair<run_id_key, logstore::run_verdict>>;

    // Gives every ended run its verdict: once it is complete, or after the patience. Under a
    // writer.hold_commits(), the verdicts are on disk once the hold ends: publish them then.
    verdicts judge(clock::time_point now, bool force_all)
    {
        verdicts out;
        for (auto it = undecided.begin(); it != undecided.end();) {
            const bool force = force_all || now - it->second >= opt.verdict_patience;
            auto v = writer.finish_run(it->first.first, it->first.second, force);
            if (v) {
                out.emplace_back(it->first, std::move(*v));
                it = undecided.erase(it);
            } else {
                ++it;
            }
        }
        return out;
    }

    void publish(const verdicts& decided)
    {
        for (const auto& [key, v] : decided) {
            publish_verdict(key.first, key.second, v);
        }
    }

    // Verdicts in one commit, published once committed.
    void decide(clock::time_point now, bool force_all)
    {
        verdicts decided;
        {
            auto hold = writer.hold_commits();
            decided = judge(now, force_all);
        }
        publish(decided);
    }

    void drain()
    {
        take_controls();
        take_samples();
        take_events();
        report_gaps();
    }

    // Data arrived: take everything, then let samples gather for drain_interval (the readers
    // keep every sample, reliable and KEEP_ALL, so waiting loses nothing).
    void on_data()
    {
        const auto now = clock::now();
        verdicts decided;
        {
            // What arrived together is committed together: the terminal events of several
            // vessels and the verdicts they allow cost one commit, not one each. Verdicts are
            // published only once that commit is done.
            auto hold = writer.hold_commits();
            drain();
            decided = judge(now, false);
        }
        publish(decided);
        writer.poll();
        if (opt.drain_interval.count() > 0) {
            next_drain = now + opt.drain_interval;
            for (const dds::read_condition* c : {&c_state, &c_command, &c_wave, &c_control, &c_goal,
                     &c_event, &c_truth, &c_shadow}) {
                n.pause(*c, next_drain);
            }
        }
    }

    void on_timer(clock::time_point now)
    {
        writer.poll();
        decide(now, false);
    }

    std::optional<clock::time_point> next_deadline() const
    {
        // The writer commits on its own clock: wake at least that often while a batch may be
        // open, and when the next verdict falls due.
        std::optional<clock::time_point> next = clock::now()
            + std::min<std::chrono::nanoseconds>(
                opt.batching.batch_interval, std::chrono::milliseconds(100));
        for (const auto& [key, since] : undecided) {
            (void)key;
            next = std::min(*next, since + opt.verdict_patience);
        }
        return next;
    }

    std::string summary()
    {
        auto lock = n.lock();
        const auto& c = counters;
        const auto& w = writer.counters();
        return fmt::format("logged {} states, {} truth states, {} live states, {} commands, {} "
                           "shadow commands, {} wave forces, {} events, {} runs started; {} "
                           "ignored, {} duplicates, "
                           "{} gaps ({} missing steps); runs complete {}, incomplete {}; {} "
                           "commits to {}",
            c.states, c.truth, c.live, c.commands, c.shadow_commands, c.waves, c.events, c.controls,
            c.ignored, w.duplicates, c.gaps, c.missing_steps, c.complete, c.incomplete, w.commits,
            writer.path());
    }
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
    m.presence.start();
    m.n.run();
    // Whatever arrived before the signal is still in the readers: take it, end the live runs,
    // decide what can be decided from it, then commit.
    {
        auto lock = m.n.lock();
        m.drain();
        const auto now = clock::now();
        for (const auto& key : m.writer.open_live_runs()) {
            m.writer.end_live_run(key, m.opt.name, "logger stopped");
            m.undecided.emplace(run_id_key{key.vessel_id, key.run_id}, now);
        }
        m.decide(clock::now(), true);
        m.writer.flush();
        m.report_gaps();
        // The verdicts just published should reach their readers before the participant goes;
        // one that does not acknowledge within the half second misses them (the log has them).
        (void)m.n.drain(lock, std::chrono::milliseconds(500));
    }
    try {
        m.w_event.wait_for_acks(std::chrono::milliseconds(500));
    } catch (const dds::error&) {
        // As above: a timeout only means a reader missed the last verdicts.
    }
    spdlog::info("{}", summary());
}

void logger_node::stop()
{
    impl_->n.stop();
}

const dds::guard_condition& logger_node::wake_guard() const
{
    return impl_->n.wake_guard();
}

logger_counters logger_node::counters() const
{
    auto lock = impl_->n.lock();
    return impl_->counters;
}

std::string logger_node::summary() const
{
    return impl_->summary();
}

} // namespace harbour::logger
