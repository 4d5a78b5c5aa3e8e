// The CLI's co-simulation session (cosim_session.hpp): children, discovery, one run at a time.

#include "cosim_session.hpp"

#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/launch/placement.hpp"
#include "harbour/logstore/reader.hpp"
#include "harbour/wave_node/wave_message.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace harbour::cli {

namespace {

namespace fs = std::filesystem;
using steady = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::atomic<int> interrupted{0};
extern "C" void on_interrupt(int sig)
{
    interrupted.store(sig);
}

// SIGINT/SIGTERM only set a flag that every wait of the session checks.
class interrupt_handlers {
public:
    interrupt_handlers()
    {
        struct sigaction sa { };
        sa.sa_handler = on_interrupt;
        sigemptyset(&sa.sa_mask);
        ::sigaction(SIGINT, &sa, &old_int_);
        ::sigaction(SIGTERM, &sa, &old_term_);
    }
    ~interrupt_handlers()
    {
        ::sigaction(SIGINT, &old_int_, nullptr);
        ::sigaction(SIGTERM, &old_term_, nullptr);
    }
    interrupt_handlers(const interrupt_handlers&) = delete;
    interrupt_handlers& operator=(const interrupt_handlers&) = delete;

private:
    struct sigaction old_int_ { };
    struct sigaction old_term_ { };
};

// The CLI's side of the run protocol: DockingGoal and RunControl out, RunEvent in.
class bus {
public:
    explicit bus(int domain)
        : pp_(static_cast<dds_domainid_t>(domain))
        , t_goal_(pp_)
        , t_control_(pp_)
        , t_event_(pp_)
        , w_goal_(pp_, t_goal_, dds::qos::latched())
        , w_control_(pp_, t_control_, dds::qos::latched())
        , r_event_(pp_, t_event_, dds::qos::events())
        , c_event_(r_event_)
        , ws_(pp_)
    {
        ws_.attach(c_event_, 1);
    }

    // Every endpoint the session talks to is matched: plant and logger read RunControl,
    // commander and logger read DockingGoal, plant and commander write RunEvents. In waves the
    // wave provider reads RunControl and writes RunEvents as well. Without the logger: all but
    // the logger's readers.
    bool discovered(bool with_waves, bool with_logger) const
    {
        const std::uint32_t n = (with_waves ? 2 : 1) + (with_logger ? 1 : 0);
        return w_control_.publication_matched().current_count >= n
            && w_goal_.publication_matched().current_count >= (with_logger ? 2u : 1u)
            && r_event_.subscription_matched().current_count >= (with_waves ? 3u : 2u);
    }

    void start(const run_spec& s, const std::string& vessel, const std::string& commander,
        const waves::hull_box& hull)
    {
        harbour_msg_DockingGoal g{};
        dds::set_string(g.vessel_id, vessel);
        g.run_id = s.run_id;
        g.x = s.goal.x_m;
        g.y = s.goal.y_m;
        g.psi = s.goal.psi_rad;
        g.tolerance = s.goal.tolerance;
        w_goal_.write(g);

        harbour_msg_RunControl c{};
        dds::set_string(c.vessel_id, vessel);
        c.run_id = s.run_id;
        c.action = harbour_msg_ACTION_START;
        c.x0 = s.initial.x;
        c.y0 = s.initial.y;
        c.psi0 = s.initial.psi;
        c.u0 = s.initial.u;
        c.v0 = s.initial.v;
        c.r0 = s.initial.r;
        if (s.condition == scenario::condition::waves) {
            c.condition = harbour_msg_CONDITION_WAVES;
            wave_node::to_message(s.waves, hull, c.waves);
        } else {
            c.condition = harbour_msg_CONDITION_CALM;
            dds::set_string(c.waves.model, "calm");
        }
        c.seed = s.seed;
        c.dt = s.dt_s;
        c.substeps = static_cast<std::uint32_t>(s.substeps);
        c.mode = s.realtime ? harbour_msg_MODE_REALTIME : harbour_msg_MODE_LOCKSTEP;
        c.warp = s.warp;
        c.time_limit_s = s.time_limit_s;
        c.step_timeout_s = s.step_timeout_s;
        dds::set_string(c.commander, commander);
        w_control_.write(c);
    }

    void stop(std::uint32_t run_id, const std::string& vessel)
    {
        harbour_msg_RunControl c{};
        dds::set_string(c.vessel_id, vessel);
        c.run_id = run_id;
        c.action = harbour_msg_ACTION_STOP;
        c.dt = 0.1;
        c.substeps = 10;
        c.warp = 1.0;
        w_control_.write(c);
    }

    // Waits up to `timeout` for RunEvents; returns the first terminal one of (vessel, run_id).
    std::optional<harbour_msg_RunEvent> wait_terminal(
        const std::string& vessel, std::uint32_t run_id, std::chrono::nanoseconds timeout)
    {
        ws_.wait(timeout);
        std::optional<harbour_msg_RunEvent> found;
        r_event_.take_each([&](const harbour_msg_RunEvent& e, const dds_sample_info_t&) {
            if (!found && e.run_id == run_id && dds::get_string(e.vessel_id) == vessel
                && e.kind != harbour_msg_EVENT_STARTED) {
                found = e;
            }
        });
        return found;
    }

private:
    dds::participant pp_;
    dds::topic<harbour_msg_DockingGoal> t_goal_;
    dds::topic<harbour_msg_RunControl> t_control_;
    dds::topic<harbour_msg_RunEvent> t_event_;
    dds::writer<harbour_msg_DockingGoal> w_goal_;
    dds::writer<harbour_msg_RunControl> w_control_;
    dds::reader<harbour_msg_RunEvent> r_event_;
    dds::read_condition c_event_;
    dds::waitset ws_;
};

// Which child died, if any, as "plant (killed by SIGKILL)".
std::string dead_child(launch::process_group& g)
{
    if (auto* p = g.first_exited()) {
        return p->name() + " (" + p->exit_status()->describe() + ")";
    }
    return {};
}

// Polls the log (read-only; WAL lets us read while the logger writes) until `run_id` has state
// `last_step` committed, `timeout` passes without the committed step advancing, or the logger is
// gone. Progress restarts the clock: a logger behind on a loaded machine (it runs niced) is slow,
// not lost.
bool wait_logged(const std::string& db, std::uint32_t run_id, std::int64_t last_step,
    std::chrono::milliseconds timeout, launch::process& logger)
{
    auto deadline = steady::now() + timeout;
    std::optional<logstore::reader> log;
    std::optional<std::int64_t> seen;
    for (;;) {
        try {
            if (!log) {
                log.emplace(db);
            }
            const auto got = log->last_state_step(run_id);
            if (got && *got >= last_step) {
                return true;
            }
            if (got && (!seen || *got > *seen)) {
                seen = got;
                deadline = steady::now() + timeout;
            }
        } catch (const logstore::bad_database&) {
            // The logger creates the file and its schema on start; not there yet.
            log.reset();
        }
        if (steady::now() >= deadline || !logger.running()) {
            return false;
        }
        std::this_thread::sleep_for(2ms);
    }
}

} // namespace

int interrupted_signal()
{
    return interrupted.load();
}

std::uint32_t next_run_id(const std::string& db)
{
    if (!fs::exists(db)) {
        return 1;
    }
    const logstore::reader existing(db);
    return static_cast<std::uint32_t>(existing.max_run_id() + 1);
}

struct cosim_session::impl {
    session_options o;
    interrupt_handlers handlers;
    waves::hull_box hull;
    launch::process_group children;
    launch::process* logger = nullptr;
    launch::process* plant = nullptr;
    launch::process* commander = nullptr;
    launch::process* wave = nullptr;
    std::unique_ptr<bus> b;
    double discovery_s = 0.0;
    std::string stop_reason;
    bool stopped = false;
    bool logger_ok = false;
    launch::cpu_placement placement;
};

cosim_session::cosim_session(session_options options)
    : impl_(std::make_unique<impl>())
{
    auto& s = *impl_;
    s.o = std::move(options);
    auto& o = s.o;
    if (o.domain < 0) {
        o.domain = 110 + static_cast<int>(::getpid() % 100);
    }
    if (o.commander != "pilot" && o.commander != "controller") {
        throw common::input_error("commander '" + o.commander + "' is not pilot or controller");
    }
    if (o.commander == "controller" && o.model.empty()) {
        throw common::input_error("the controller needs a model file");
    }
    const std::string bin = executable_dir();
    const auto ship = o.config.empty() ? dynamics::ship_params{} : config::load_ship_file(o.config);
    // The wave parameters travel with λ in metres, which needs the ship's length.
    s.hull = scenario::hull_from_ship(ship);

    const std::string dds_config = config::find_share_file("dds/cyclonedds-loopback.xml", bin);
    const std::string uri = "file://" + dds_config;
    // Our own participant reads the same variable as the children.
    ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);

    launch::line_sink sink;
    if (!o.quiet_children) {
        // Children's lines go to stderr, so stdout keeps only progress lines and tables.
        sink = [](const std::string& name, bool, const std::string& line) {
            const std::string text = "[" + name + "] " + line + "\n";
            std::fwrite(text.data(), 1, text.size(), stderr);
        };
    }
    const std::vector<std::pair<std::string, std::string>> env = {{"CYCLONEDDS_URI", uri}};
    const std::string domain = std::to_string(o.domain);
    auto common_args = [&](std::vector<std::string> extra) {
        std::vector<std::string> a
            = {"--domain", domain, "--vessel", o.vessel, "--log-level", o.log_level};
        if (!o.config.empty()) {
            a.insert(a.end(), {"--config", o.config});
        }
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    };
    const launch::cpu_placement cpus
        = launch::place_cosim(o.pin, o.with_waves, launch::allowed_cpus());
    s.placement = cpus;
    auto spec = [&](const std::string& name, const std::string& exe, std::vector<std::string> args,
                    const std::vector<int>& on) {
        launch::process_spec p{name, launch::resolve_executable(exe, bin), std::move(args), env};
        p.cpus = on;
        return p;
    };
    s.plant = &s.children.start(
        spec("plant", "harbour-plant",
            common_args({"--min-state-readers", o.with_waves ? "3" : "2"}), cpus.plant),
        sink);
    if (o.commander == "pilot") {
        s.commander = &s.children.start(
            spec("pilot", "harbour-pilot", common_args({}), cpus.commander), sink);
    } else {
        s.commander = &s.children.start(spec("controller", "harbour-controller",
                                            common_args({"--model", o.model}), cpus.commander),
            sink);
    }
    if (o.with_waves) {
        s.wave = &s.children.start(spec("wave", "harbour-wave", common_args({}), cpus.wave), sink);
    }
    s.b = std::make_unique<bus>(o.domain);
    const auto t_start = steady::now();
    const auto deadline = t_start + 15s;
    auto await_discovery = [&](bool with_logger, const std::string& who) {
        while (!s.b->discovered(o.with_waves, with_logger)) {
            if (const auto dead = dead_child(s.children); !dead.empty()) {
                throw std::runtime_error(dead + " exited before discovery");
            }
            if (interrupted.load() != 0) {
                throw std::runtime_error("interrupted");
            }
            if (steady::now() >= deadline) {
                throw std::runtime_error(
                    who + " not all discovered within 15 s on domain " + domain);
            }
            std::this_thread::sleep_for(5ms);
        }
    };
    const std::string peers
        = "plant, " + o.commander + (o.with_waves ? ", wave provider" : std::string());
    await_discovery(false, peers);
    // Our endpoints see them; give them a moment to match each other before the logger comes.
    std::this_thread::sleep_for(100ms);

    // The logger last. Cyclone sends a sample to its matched readers in the order they were
    // matched, so a logger that appears after plant, commander and wave provider have matched
    // each other gets its copy of every ShipState, ShipCommand and WaveForce after the copies on
    // the step's critical path (bench/cosim measured lockstep ~1.5x faster than logger-first).
    // Nothing is lost: the plant publishes step 0 only once its ShipState has two readers
    // (commander and logger, three with the wave provider), and the wait below covers the
    // logger's other readers.
    //
    // It also runs at nice 10 and takes from its readers every 5 ms rather than at every sample:
    // on two cores its wake-ups otherwise take turns from the plant, commander and wave provider
    // while the step waits on them (docs/benchmarks.md, "Waves campaign against calm campaign").
    // Its readers keep every sample (reliable, KEEP_ALL); a logger that falls behind makes the
    // writers wait (Cyclone's writer history watermarks), it never drops a sample.
    auto logger_spec = spec(
        "logger", "harbour-logger", common_args({"--db", o.db, "--drain-ms", "5"}), cpus.logger);
    logger_spec.nice = 10;
    s.logger = &s.children.start(std::move(logger_spec), sink);
    await_discovery(true, peers + " and logger");
    // Our endpoints see everyone; give the children a moment to finish matching each other
    // (the logger's ShipCommand reader with the commander's writer is invisible from here).
    std::this_thread::sleep_for(300ms);
    s.discovery_s = std::chrono::duration<double>(steady::now() - t_start).count();
}

cosim_session::~cosim_session()
{
    try {
        stop();
    } catch (...) {
        // The process group's destructor still reaps every child.
    }
}

const session_options& cosim_session::options() const
{
    return impl_->o;
}

double cosim_session::discovery_seconds() const
{
    return impl_->discovery_s;
}

const std::string& cosim_session::stop_reason() const
{
    return impl_->stop_reason;
}

std::string cosim_session::describe_children() const
{
    std::string out;
    for (const auto& c : impl_->children.children()) {
        if (!out.empty()) {
            out += ", ";
        }
        out += c->name() + " pid " + std::to_string(c->pid());
        const auto& p = impl_->placement;
        const std::vector<int>* on = c.get() == impl_->plant ? &p.plant
            : c.get() == impl_->commander                    ? &p.commander
            : c.get() == impl_->wave                         ? &p.wave
            : c.get() == impl_->logger                       ? &p.logger
                                                             : nullptr;
        if (on && !on->empty()) {
            out += " cpu " + std::to_string(on->front());
        }
    }
    return out;
}

run_result cosim_session::run(const run_spec& spec)
{
    auto& s = *impl_;
    run_result r;
    r.run_id = spec.run_id;
    if (!s.stop_reason.empty() || s.stopped) {
        return r;
    }
    const auto t0 = steady::now();
    s.b->start(spec, s.o.vessel, s.o.commander, s.hull);
    const auto deadline = t0
        + std::chrono::duration_cast<steady::duration>(
            std::chrono::duration<double>(spec.run_timeout_s));
    std::optional<harbour_msg_RunEvent> e;
    // A child found dead is given the plant's step timeout to have the run end properly (a
    // silent commander is the plant's to report, with its reason).
    std::optional<steady::time_point> dead_since;
    std::string why;
    while (!e) {
        e = s.b->wait_terminal(s.o.vessel, spec.run_id, 50ms);
        if (e) {
            break;
        }
        const auto now = steady::now();
        if (interrupted.load() != 0) {
            why = "interrupted by signal " + std::to_string(interrupted.load());
            break;
        }
        if (const auto dead = dead_child(s.children); !dead.empty()) {
            if (!dead_since) {
                dead_since = now;
            }
            if (!s.plant->running()
                || now - *dead_since > std::chrono::duration<double>(spec.step_timeout_s + 3.0)) {
                why = dead + " exited";
                break;
            }
        }
        if (now >= deadline) {
            why = "no terminal RunEvent within " + std::to_string(spec.run_timeout_s)
                + " s of wall time";
            break;
        }
    }
    if (e) {
        // The run is over only once its log is: wait until the logger has committed the last
        // state (k+1 when a commander ended it at k, k when the plant did). This also keeps the
        // next START from overtaking the end of this run at the plant.
        const bool by_commander = std::string_view(dds::get_string(e->origin)) != "plant";
        const std::int64_t last = e->step + (by_commander && e->step >= 0 ? 1 : 0);
        if (!wait_logged(s.o.db, spec.run_id, last, 3s, *s.logger)) {
            std::fprintf(stderr,
                "harbour: run %u: the logger has not committed state %lld (no progress for 3 s)\n",
                spec.run_id, static_cast<long long>(last));
        }
        r.ended_by_event = true;
        r.outcome = dds::event_kind_name(e->kind);
        r.origin = std::string(dds::get_string(e->origin));
        r.reason = std::string(dds::get_string(e->reason));
        r.step = e->step;
        r.t_s = e->t;
        r.final_state = dynamics::state{e->x, e->y, e->psi, e->u, e->v, e->r};
        r.err = guidance::error_to(r.final_state, spec.goal);
        if (!s.commander->running() && r.outcome != "DOCKED") {
            s.stop_reason = s.commander->name() + " " + s.commander->exit_status()->describe();
        } else if (const auto dead = dead_child(s.children); !dead.empty()) {
            s.stop_reason = dead + " exited";
        }
    } else {
        r.outcome = "ABORTED";
        r.origin = "campaign";
        r.reason = "campaign: " + why;
        s.stop_reason = why;
        s.b->stop(spec.run_id, s.o.vessel);
    }
    r.wall_s = std::chrono::duration<double>(steady::now() - t0).count();
    return r;
}

bool cosim_session::stop()
{
    auto& s = *impl_;
    if (s.stopped) {
        return s.logger_ok;
    }
    s.stopped = true;
    // Commander and plant first (nothing new is produced), then the logger: SIGTERM makes it
    // take what is left and commit.
    s.commander->stop(3s);
    if (s.wave != nullptr) {
        s.wave->stop(3s);
    }
    s.plant->stop(3s);
    const auto logger_exit = s.logger->stop(10s);
    if (!logger_exit.success()) {
        std::fprintf(stderr, "harbour: logger %s\n", logger_exit.describe().c_str());
    }
    s.logger_ok = logger_exit.success();
    return s.logger_ok;
}

} // namespace harbour::cli
