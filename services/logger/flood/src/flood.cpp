#include "harbour/flood/flood.hpp"

#include "harbour/logstore/sqlite.hpp"

#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

namespace harbour::flood {

namespace {

using clock = std::chrono::steady_clock;
using run_key = std::pair<std::string, std::uint32_t>;

constexpr double dt_s = 0.1; // lockstep step (s)
constexpr std::size_t max_problems = 20;

// Writes the reliable history refused, and the time spent waiting for acknowledgements.
struct stalls {
    std::atomic<std::int64_t> refused{0};
    std::atomic<std::int64_t> waited_ns{0};
};

// Waits on `w` for acknowledgements in short slices until `sample` goes or `stop` is set, as
// dds::outbox does for the plant: false when stopped before it went.
template <class T>
bool send(const dds::writer<T>& w, const T& sample, const std::atomic<bool>& stop, stalls& st)
{
    while (!stop.load(std::memory_order_relaxed)) {
        if (w.try_write(sample)) {
            return true;
        }
        st.refused.fetch_add(1, std::memory_order_relaxed);
        // A wait that fails at once (a reader whose type does not match never acknowledges)
        // must not make a busy loop.
        const auto t0 = clock::now();
        if (dds_wait_for_acks(w.handle(), DDS_MSECS(10)) != DDS_RETCODE_OK
            && clock::now() - t0 < std::chrono::milliseconds(1)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        st.waited_ns.fetch_add(
            std::chrono::duration_cast<std::chrono::nanoseconds>(clock::now() - t0).count(),
            std::memory_order_relaxed);
    }
    return false;
}

harbour_msg_RunEvent event_of(int vessel, std::uint32_t run, harbour_msg_EventKind kind,
    std::int64_t step, const char* reason)
{
    const auto s = state_sample(vessel, run, step);
    harbour_msg_RunEvent e{};
    dds::set_string(e.vessel_id, vessel_name(vessel));
    e.run_id = run;
    e.kind = kind;
    e.step = step;
    e.t = s.t;
    e.x = s.x;
    e.y = s.y;
    e.psi = s.psi;
    e.u = s.u;
    e.v = s.v;
    e.r = s.r;
    dds::set_string(e.origin, "plant");
    dds::set_string(e.reason, reason);
    return e;
}

} // namespace

std::string campaign_dds_config(const std::string& base, int vessels)
{
    std::string uri = base
        + ",<Discovery><LeaseDuration>60 s</LeaseDuration></Discovery>"
          "<Internal><WriterLingerDuration>50 ms</WriterLingerDuration>"
          "</Internal>";
    if (vessels > 1) {
        uri += ",<Internal><WriteBatch>true</WriteBatch></Internal>";
    }
    return uri;
}

std::string vessel_name(int index)
{
    return "flood" + std::to_string(index);
}

harbour_msg_ShipState state_sample(int vessel, std::uint32_t run, std::int64_t step)
{
    // Positive offsets on every term that can vanish keep each value away from 0 and -0.0.
    const double k = static_cast<double>(step);
    const double i = static_cast<double>(vessel);
    const double j = static_cast<double>(run % 1000);
    harbour_msg_ShipState s{};
    dds::set_string(s.vessel_id, vessel_name(vessel));
    s.run_id = run;
    s.step = step;
    s.t = dt_s * k + 1e-3; // s
    s.x = 20.0 + 5.0 * i + 0.01 * j + 40.0 * (1.0 - std::exp(-s.t / 90.0)); // m, north
    s.y = 18.5 + 3.0 * i + 8.0 * std::sin(0.004 * k + 0.1 * j); // m, east
    s.psi = 0.3 + 0.05 * i + 0.001 * j + 0.2 * std::sin(0.002 * k); // rad
    s.u = 0.2 + 1.5 * std::exp(-s.t / 80.0); // m/s
    s.v = 0.06 + 0.05 * std::sin(0.01 * k + i); // m/s
    s.r = 0.003 + 0.002 * std::cos(0.007 * k + j); // rad/s
    s.source = harbour_msg_SOURCE_SIMULATION;
    s.valid = harbour_msg_STATE_VALID_POSE | harbour_msg_STATE_VALID_VELOCITY;
    s.measured_ns = 0; // lockstep: no wall time
    s.h_accuracy_m = 0; // exact (simulation)
    return s;
}

harbour_msg_ShipCommand command_sample(int vessel, std::uint32_t run, std::int64_t step)
{
    const double k = static_cast<double>(step);
    harbour_msg_ShipCommand c{};
    dds::set_string(c.vessel_id, vessel_name(vessel));
    c.run_id = run;
    c.step = step;
    c.t = dt_s * k + 1e-3; // s, that of the state answered
    c.rudder = 0.31 + 0.3 * std::sin(0.02 * k + static_cast<double>(vessel)); // rad
    c.rpm = 600.0 + 200.0 * std::cos(0.003 * k + static_cast<double>(run % 7)); // rev/min
    c.source = harbour_msg_COMMANDER_PILOT;
    return c;
}

struct producer::impl {
    flood::plan plan;
    std::optional<dds::domain> domain; // before pp: deleted after it
    dds::participant pp;
    dds::topic<harbour_msg_ShipState> t_state;
    dds::topic<harbour_msg_ShipCommand> t_command;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_DockingGoal> t_goal;
    // As in a campaign of several vessels: one plant (states, events) and one pilot (commands)
    // serve every vessel, each through one writer; one run client.
    dds::writer<harbour_msg_ShipState> w_state;
    dds::writer<harbour_msg_ShipCommand> w_command;
    dds::writer<harbour_msg_RunEvent> w_event;
    dds::writer<harbour_msg_RunControl> w_control;
    dds::writer<harbour_msg_DockingGoal> w_goal;
    dds::reader<harbour_msg_RunEvent> r_event;
    dds::read_condition c_event;
    dds::waitset ws;
    mutable std::mutex m;
    ledger sent;
    stalls stalled;
    std::map<run_key, bool> verdicts;

    static dds::participant make_participant(
        dds_domainid_t id, const std::string& config, std::optional<dds::domain>& keep)
    {
        if (!config.empty()) {
            keep.emplace(id, config);
        }
        return dds::participant(id);
    }

    impl(dds_domainid_t id, flood::plan p, const std::string& config)
        : plan(p)
        , pp(make_participant(id, config, domain))
        , t_state(pp)
        , t_command(pp)
        , t_event(pp)
        , t_control(pp)
        , t_goal(pp)
        , w_state(pp, t_state, dds::qos::state_stream_nonblocking())
        , w_command(pp, t_command, dds::qos::state_stream_nonblocking())
        , w_event(pp, t_event, dds::qos::events_nonblocking())
        , w_control(pp, t_control, dds::qos::latched_record())
        , w_goal(pp, t_goal, dds::qos::latched_record())
        , r_event(pp, t_event, dds::qos::events())
        , c_event(r_event)
        , ws(pp)
    {
        if (plan.vessels < 1 || plan.last_step < 1 || plan.runs < 0 || plan.first_run == 0) {
            throw std::invalid_argument("flood plan: vessels, last step and first run must be "
                                        "positive, runs not negative");
        }
        ws.attach(c_event, 1);
        sent.plan = plan;
        sent.vessels.resize(static_cast<std::size_t>(plan.vessels));
    }

    void take_verdicts()
    {
        r_event.take_each([this](const harbour_msg_RunEvent& e, const dds_sample_info_t&) {
            if (e.kind != harbour_msg_EVENT_LOGGED) {
                return; // ours (STARTED, TIMEOUT): our reader matches our own writer too
            }
            const std::string reason(dds::get_string(e.reason));
            std::lock_guard lock(m);
            verdicts[{std::string(dds::get_string(e.vessel_id)), e.run_id}] = reason == "complete";
        });
    }
};

producer::producer(dds_domainid_t domain, flood::plan plan, const std::string& dds_config)
    : impl_(std::make_unique<impl>(domain, plan, dds_config))
{
}

producer::~producer() = default;

bool producer::wait_for_logger(std::chrono::milliseconds timeout) const
{
    const auto until = clock::now() + timeout;
    const auto left = [&] {
        return std::max<std::chrono::nanoseconds>(
            until - clock::now(), std::chrono::nanoseconds(0));
    };
    auto& m = *impl_;
    // The event writer and reader match each other as well as the logger's.
    return m.w_state.wait_for_readers(1, left()) && m.w_command.wait_for_readers(1, left())
        && m.w_event.wait_for_readers(2, left()) && m.w_control.wait_for_readers(1, left())
        && m.w_goal.wait_for_readers(1, left()) && m.r_event.wait_for_writers(2, left());
}

void producer::run()
{
    auto& m = *impl_;
    const auto& p = m.plan;
    const auto vessels = static_cast<std::size_t>(p.vessels);
    for (int r = 0; p.runs == 0 || r < p.runs; ++r) {
        const std::uint32_t run = p.first_run + static_cast<std::uint32_t>(r);
        for (std::size_t v = 0; v < vessels; ++v) {
            const int vessel = static_cast<int>(v) + 1;
            const std::string name = vessel_name(vessel);
            {
                std::lock_guard lock(m.m);
                m.sent.vessels[v].push_back({run, 0, 0, false});
            }
            // As the run client: the berth, then the START (docs/protocol.md).
            harbour_msg_DockingGoal g{};
            dds::set_string(g.vessel_id, name);
            g.run_id = run;
            g.x = 75.0;
            g.y = 35.0;
            g.psi = 0.26;
            g.tolerance = 0.05;
            m.w_goal.write(g);
            const auto s0 = state_sample(vessel, run, 0);
            harbour_msg_RunControl c{};
            dds::set_string(c.vessel_id, name);
            c.run_id = run;
            c.action = harbour_msg_ACTION_START;
            c.x0 = s0.x;
            c.y0 = s0.y;
            c.psi0 = s0.psi;
            c.u0 = s0.u;
            c.v0 = s0.v;
            c.r0 = s0.r;
            c.condition = harbour_msg_CONDITION_CALM;
            dds::set_string(c.waves.model, "calm");
            c.seed = run;
            c.dt = dt_s;
            c.substeps = 10;
            c.mode = harbour_msg_MODE_LOCKSTEP;
            c.warp = 1;
            c.time_limit_s = dt_s * static_cast<double>(p.last_step);
            c.step_timeout_s = 2;
            dds::set_string(c.commander, "pilot");
            m.w_control.write(c);
            if (!send(m.w_event, event_of(vessel, run, harbour_msg_EVENT_STARTED, 0, "started"),
                    stop_, m.stalled)) {
                return;
            }
        }
        dds_write_flush(m.w_goal.handle());
        dds_write_flush(m.w_control.handle());
        dds_write_flush(m.w_event.handle());
        // Each step as the plant and the pilot of a campaign: every vessel's state in one burst,
        // then every vessel's answer (with write batching on, one datagram each).
        for (std::int64_t k = 0; k <= p.last_step; ++k) {
            for (std::size_t v = 0; v < vessels; ++v) {
                if (!send(m.w_state, state_sample(static_cast<int>(v) + 1, run, k), stop_,
                        m.stalled)) {
                    return;
                }
                std::lock_guard lock(m.m);
                ++m.sent.vessels[v].back().states;
                ++m.sent.states;
            }
            dds_write_flush(m.w_state.handle());
            if (k == p.last_step) {
                break; // the last state has no answer: the plant ends the run there
            }
            for (std::size_t v = 0; v < vessels; ++v) {
                if (!send(m.w_command, command_sample(static_cast<int>(v) + 1, run, k), stop_,
                        m.stalled)) {
                    return;
                }
                std::lock_guard lock(m.m);
                ++m.sent.vessels[v].back().commands;
                ++m.sent.commands;
            }
            dds_write_flush(m.w_command.handle());
        }
        for (std::size_t v = 0; v < vessels; ++v) {
            const int vessel = static_cast<int>(v) + 1;
            if (!send(m.w_event,
                    event_of(vessel, run, harbour_msg_EVENT_TIMEOUT, p.last_step, "time limit"),
                    stop_, m.stalled)) {
                return;
            }
            std::lock_guard lock(m.m);
            m.sent.vessels[v].back().ended = true;
        }
        dds_write_flush(m.w_event.handle());
    }
}

ledger producer::sent() const
{
    std::lock_guard lock(impl_->m);
    ledger l = impl_->sent;
    l.refused = impl_->stalled.refused.load();
    l.waited_s = static_cast<double>(impl_->stalled.waited_ns.load()) * 1e-9;
    return l;
}

std::int64_t producer::samples_written() const
{
    std::lock_guard lock(impl_->m);
    return impl_->sent.samples();
}

std::map<std::pair<std::string, std::uint32_t>, bool> producer::verdicts()
{
    impl_->take_verdicts();
    std::lock_guard lock(impl_->m);
    return impl_->verdicts;
}

bool producer::wait_for_verdicts(std::size_t n, std::chrono::milliseconds timeout)
{
    auto& m = *impl_;
    const auto until = clock::now() + timeout;
    for (;;) {
        m.take_verdicts();
        {
            std::lock_guard lock(m.m);
            if (m.verdicts.size() >= n) {
                return true;
            }
        }
        const auto now = clock::now();
        if (now >= until) {
            return false;
        }
        (void)m.ws.wait(std::min<std::chrono::nanoseconds>(until - now, std::chrono::seconds(1)));
    }
}

namespace {

// Compares what is stored with what was sent, collecting the first few problems.
class checker {
public:
    explicit checker(const std::string& path)
        : db_(path, logstore::open_mode::read_only)
        , states_(db_,
              "SELECT step, t, x, y, psi, u, v, r, valid, lat_deg, lon_deg, fix_quality, "
              "measured_ns, h_accuracy_m, datum_lat_deg, datum_lon_deg FROM states "
              "WHERE vessel_id = ? AND run_id = ? ORDER BY step")
        , commands_(db_,
              "SELECT step, t, rudder, rpm, source FROM commands WHERE vessel_id = ? AND "
              "run_id = ? ORDER BY step")
        , run_row_(db_, "SELECT steps, gaps FROM runs WHERE vessel_id = ? AND run_id = ?")
    {
    }

    void integrity()
    {
        logstore::statement q(db_, "PRAGMA integrity_check");
        while (q.step()) {
            report_.integrity += (report_.integrity.empty() ? "" : "; ") + q.column_text(0);
        }
    }

    void problem(const std::string& what)
    {
        if (report_.problems.size() < max_problems) {
            report_.problems.push_back(what);
        } else if (report_.problems.size() == max_problems) {
            report_.problems.push_back("(more problems left out)");
        }
    }

    // The rows of one run's states; returns how many, each checked against its key.
    std::int64_t states(int vessel, const run_sent& r)
    {
        const std::string name = vessel_name(vessel);
        states_.bind(1, std::string_view(name)).bind(2, std::int64_t{r.run_id});
        std::int64_t n = 0;
        while (states_.step()) {
            const std::int64_t step = states_.column_int(0);
            if (step != n || step >= r.states) {
                problem(name + " run " + std::to_string(r.run_id) + ": state step "
                    + std::to_string(step) + " stored where " + std::to_string(n)
                    + " was expected (" + std::to_string(r.states) + " sent)");
                break;
            }
            const auto e = state_sample(vessel, r.run_id, step);
            const bool same = states_.column_double(1) == e.t && states_.column_double(2) == e.x
                && states_.column_double(3) == e.y && states_.column_double(4) == e.psi
                && states_.column_double(5) == e.u && states_.column_double(6) == e.v
                && states_.column_double(7) == e.r && states_.column_int(8) == e.valid
                && states_.is_null(9) && states_.is_null(10) && states_.is_null(11)
                && states_.column_int(12) == e.measured_ns
                && states_.column_double(13) == e.h_accuracy_m && states_.is_null(14)
                && states_.is_null(15);
            if (!same) {
                ++report_.bad_rows;
                problem(name + " run " + std::to_string(r.run_id) + ": state "
                    + std::to_string(step) + " differs from what was sent");
            }
            ++n;
        }
        states_.reset();
        return n;
    }

    std::int64_t commands(int vessel, const run_sent& r)
    {
        const std::string name = vessel_name(vessel);
        commands_.bind(1, std::string_view(name)).bind(2, std::int64_t{r.run_id});
        std::int64_t n = 0;
        while (commands_.step()) {
            const std::int64_t step = commands_.column_int(0);
            if (step != n || step >= r.commands) {
                problem(name + " run " + std::to_string(r.run_id) + ": command step "
                    + std::to_string(step) + " stored where " + std::to_string(n)
                    + " was expected (" + std::to_string(r.commands) + " sent)");
                break;
            }
            const auto e = command_sample(vessel, r.run_id, step);
            if (commands_.column_double(1) != e.t || commands_.column_double(2) != e.rudder
                || commands_.column_double(3) != e.rpm || commands_.column_text(4) != "PILOT") {
                ++report_.bad_rows;
                problem(name + " run " + std::to_string(r.run_id) + ": command "
                    + std::to_string(step) + " differs from what was sent");
            }
            ++n;
        }
        commands_.reset();
        return n;
    }

    // runs.steps and runs.gaps against the committed states and commands.
    void run_row(int vessel, std::uint32_t run, std::int64_t states, std::int64_t commands)
    {
        const std::string name = vessel_name(vessel);
        run_row_.bind(1, std::string_view(name)).bind(2, std::int64_t{run});
        const std::string what = name + " run " + std::to_string(run);
        if (!run_row_.step()) {
            if (states + commands > 0) {
                problem(what + ": samples stored but no runs row");
            }
        } else {
            const auto steps = run_row_.column_opt_int(0);
            const auto gaps = run_row_.column_opt_int(1);
            if (states > 0 && steps.value_or(-1) != states - 1) {
                problem(what + ": runs.steps " + (steps ? std::to_string(*steps) : "NULL")
                    + " with states 0.." + std::to_string(states - 1) + " stored");
            }
            if (gaps.value_or(0) != 0) {
                problem(what + ": runs.gaps " + std::to_string(*gaps) + " (expected 0)");
            }
        }
        run_row_.reset();
    }

    void check(const std::vector<ledger>& sent)
    {
        std::set<run_key> known;
        for (const auto& l : sent) {
            for (std::size_t v = 0; v < l.vessels.size(); ++v) {
                const int vessel = static_cast<int>(v) + 1;
                // Once a run is short in a stream, every later run of the vessel must be
                // empty in it: what was committed is a prefix of what was written.
                bool short_states = false, short_commands = false;
                for (const auto& r : l.vessels[v]) {
                    const run_key key{vessel_name(vessel), r.run_id};
                    known.insert(key);
                    const std::int64_t ns = states(vessel, r);
                    const std::int64_t nc = commands(vessel, r);
                    if ((short_states && ns > 0) || (short_commands && nc > 0)) {
                        problem(key.first + " run " + std::to_string(r.run_id)
                            + ": samples stored after a run whose tail is missing (a hole)");
                    }
                    short_states = short_states || ns < r.states;
                    short_commands = short_commands || nc < r.commands;
                    run_row(vessel, r.run_id, ns, nc);
                    report_.states += ns;
                    report_.commands += nc;
                    report_.found[key] = {ns, nc};
                }
            }
        }
        for (const char* table : {"states", "commands"}) {
            logstore::statement q(db_,
                std::string("SELECT vessel_id, run_id, COUNT(*) FROM ") + table
                    + " GROUP BY vessel_id, run_id");
            while (q.step()) {
                const run_key key{q.column_text(0), static_cast<std::uint32_t>(q.column_int(1))};
                if (known.count(key) == 0) {
                    problem(std::string(table) + ": " + std::to_string(q.column_int(2))
                        + " rows of " + key.first + " run " + std::to_string(key.second)
                        + ", which no producer sent");
                }
            }
        }
    }

    check_report take() { return std::move(report_); }

private:
    logstore::database db_;
    logstore::statement states_;
    logstore::statement commands_;
    logstore::statement run_row_;
    check_report report_;
};

} // namespace

check_report check_log(const std::string& db, const std::vector<ledger>& sent)
{
    checker c(db);
    c.integrity();
    c.check(sent);
    return c.take();
}

} // namespace harbour::flood
