// The CLI's co-simulation session (cosim_session.hpp): children, their Presence, the runs.

#include "cosim_session.hpp"

#include "command.hpp"
#include "harbour/client/client_node.hpp"
#include "harbour/common/error.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/dds/signals.hpp"
#include "harbour/launch/placement.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/logstore/reader.hpp"
#include "harbour/security/security.hpp"

#include <arpa/inet.h>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <netinet/in.h>
#include <string>
#include <sys/socket.h>
#include <tuple>
#include <unistd.h>
#include <vector>

namespace harbour::cli {

namespace {

namespace fs = std::filesystem;
using steady = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr auto announce_timeout = 15s;
// Appended to the Cyclone configuration of every process of a session. A participant's lease is
// how long the others keep it while they hear nothing from it, and it is mutual: a logger that
// stalls (stopped, swapped out, a slow disk) must keep the others as much as they must keep it.
// With Cyclone's 10 s a stall of more than 10 s drops the logger with what it had not yet
// received; with 60 s the plant holds the run while the logger's Presence is not alive, every
// sample waits in the writers' histories, and the run goes on when it runs again. A child that
// dies is seen at once anyway (its pidfd), and ends the session whatever the lease.
//
// A writer being deleted waits (Cyclone's WriterLingerDuration, 1 s) until its last samples are
// acknowledged; at the end of a session every process is deleting at once and answers late, so
// each exit took 80–150 ms of waiting for nothing: the session stops only once the logger has
// confirmed every run it ran. 50 ms bounds it.
// The logger's participant index: the highest the loopback configuration lets the others pick
// from (MaxAutoParticipantIndex 60: indices 0..59), so its port is the highest.
constexpr const char* logger_index_xml
    = "<Discovery><ParticipantIndex>59</ParticipantIndex></Discovery>";
constexpr const char* session_dds_xml
    = "<Discovery><LeaseDuration>60 s</LeaseDuration></Discovery>"
      "<Internal><WriterLingerDuration>50 ms</WriterLingerDuration>"
      "</Internal>";
// With several vessels the answers of one step of every vessel arrive together: the children
// take them on their loop thread (--dispatch waitset), answer all, and with write batching on
// the answers leave in one datagram per reader (node::send_unflushed, outlet). A datagram and a
// system call cost about as much for one sample as for eight on this kind of machine, so the
// steps per second grow with the vessels (docs/benchmarks.md). One vessel keeps the
// receive-thread fast path: nothing to batch there.
constexpr const char* batch_dds_xml = "<Internal><WriteBatch>true</WriteBatch></Internal>";

// A TCP port on 127.0.0.1 that nothing listens on now (the kernel's pick). Another process may
// take it before ours binds it; ours then fails at start-up, naming the port.
int free_loopback_port()
{
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
        throw std::runtime_error("socket: cannot pick a free port");
    }
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0
        && ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
    ::close(fd);
    if (!ok) {
        throw std::runtime_error("bind: cannot pick a free port on 127.0.0.1");
    }
    return ntohs(a.sin_port);
}

} // namespace

int interrupted_signal()
{
    return dds::shutdown_signals::requested() ? dds::shutdown_signals::signal_number() : 0;
}

std::uint32_t next_run_id(const std::string& db)
{
    if (!fs::exists(db)) {
        return 1;
    }
    const logstore::reader existing(db);
    return static_cast<std::uint32_t>(existing.max_run_id() + 1);
}

std::vector<std::string> vessel_ids(const std::string& vessel, int count)
{
    if (count <= 1) {
        return {vessel};
    }
    std::string base = vessel;
    while (!base.empty() && base.back() >= '0' && base.back() <= '9') {
        base.pop_back();
    }
    std::vector<std::string> out;
    for (int i = 1; i <= count; ++i) {
        out.push_back(base + std::to_string(i));
    }
    return out;
}

struct cosim_session::impl {
    session_options o;
    std::unique_ptr<dds::shutdown_signals> signals;
    waves::hull_box hull;
    // What the exit watcher's thread writes (declared before the children: it outlives the
    // watcher, which the process group stops first when it goes).
    std::mutex dead_mutex;
    std::string dead; // the first child that exited
    std::vector<std::pair<std::string, std::string>> early_exits; // before the client existed
    std::unique_ptr<client::client_node> client;
    launch::process_group children;
    launch::process* logger = nullptr;
    launch::process* plant = nullptr;
    launch::process* commander = nullptr;
    launch::process* shadow = nullptr;
    launch::process* wave = nullptr;
    launch::process* nav = nullptr;
    launch::process* gpsd = nullptr;
    launch::cpu_placement placement;
    double discovery_s = 0.0;
    std::string stop_reason;
    std::string commander_name; // RunControl.commander of the runs
    bool all_logged = true; // every run that ran has the logger's verdict
    bool stopped = false;
    bool logger_ok = false;

    ~impl()
    {
        if (signals && client) {
            signals->forget(client->node().wake_guard());
        }
    }

    // The session's run client on `dds_config`, woken by the shutdown signals, started.
    std::unique_ptr<client::client_node> new_client(const std::string& dds_config)
    {
        client::client_options co;
        co.domain = static_cast<dds_domainid_t>(o.domain);
        co.name = "campaign";
        co.dds_config = o.security_dir.empty()
            ? dds_config
            : security::participant_config(dds_config, o.security_dir, "operator");
        auto c = std::make_unique<client::client_node>(co);
        signals->notify(c->node().wake_guard());
        c->start();
        return c;
    }

    // Attached: the client alone, on the deployment's configuration, until the processes a run
    // needs have announced themselves.
    void attach(const std::string& loopback_uri)
    {
        const auto t_start = steady::now();
        const char* env = std::getenv("CYCLONEDDS_URI");
        client = new_client(env != nullptr && *env != '\0' ? std::string(env) : loopback_uri);
        using protocol::role;
        std::vector<std::pair<role, const char*>> needed = {
            {role::plant, "a plant"}, {role::commander, "a commander"}, {role::logger, "a logger"}};
        if (o.with_waves) {
            needed.emplace_back(role::wave, "a wave provider");
        }
        if (o.feed == "nmea") {
            needed.emplace_back(role::nav, "a navigation feed (harbour-nav)");
        }
        const auto find = [&](role r) -> const protocol::presence* {
            for (const auto& p : client->presence().peers().peers()) {
                if ((p.roles & protocol::role_bit(r)) != 0) {
                    return &p;
                }
            }
            return nullptr;
        };
        const auto all_there = [&] {
            for (const auto& [r, what] : needed) {
                if (find(r) == nullptr) {
                    return false;
                }
            }
            return true;
        };
        const auto wait = std::chrono::duration_cast<steady::duration>(
            std::chrono::duration<double>(o.attach_timeout_s));
        const auto deadline = steady::now() + wait;
        while (!client->pump_until(all_there, deadline - steady::now())) {
            if (interrupted_signal() != 0) {
                throw std::runtime_error("interrupted");
            }
            if (steady::now() >= deadline) {
                std::string missing;
                for (const auto& [r, what] : needed) {
                    if (find(r) == nullptr) {
                        missing += (missing.empty() ? "" : ", ") + std::string(what);
                    }
                }
                throw std::runtime_error("--attach: not announced on domain "
                    + std::to_string(o.domain) + " within "
                    + std::to_string(static_cast<int>(o.attach_timeout_s)) + " s: " + missing);
            }
        }
        commander_name = find(role::commander)->name;
        await_run_links(deadline);
        discovery_s = std::chrono::duration<double>(steady::now() - t_start).count();
    }

    // RunControl and DockingGoal are latched with one sample per vessel: a reader whose link from
    // the client comes up only after the second START gets that run's and never the first's (the
    // logger then holds a run with states but no condition or berth). So the first START waits
    // until every announced process that reads them (monitors aside) has both links up. Returns
    // what is still missing ("" when nothing is).
    std::string unlinked() const
    {
        namespace ep = protocol::endpoint;
        const auto& t = client->presence().peers();
        for (const auto& p : t.peers()) {
            // A shadow pilot is a monitor, but one that must label the first run's states too.
            const bool shadow = o.shadow_pilot && p.name == "pilot-shadow";
            if ((p.has(protocol::role::monitor) && !shadow) || p.has(protocol::role::client)) {
                continue;
            }
            for (const auto& [w, r, what] :
                {std::tuple{ep::control_writer, ep::control_reader, "RunControl"},
                    std::tuple{ep::goal_writer, ep::goal_reader, "DockingGoal"}}) {
                if ((p.endpoints & r) != 0 && !t.link(t.self(), w, p.id, r)) {
                    return std::string(what) + " to " + t.describe(p.id);
                }
            }
        }
        return {};
    }

    void await_run_links(steady::time_point deadline)
    {
        while (!client->pump_until([&] { return unlinked().empty(); }, deadline - steady::now())) {
            if (interrupted_signal() != 0) {
                throw std::runtime_error("interrupted");
            }
            if (steady::now() >= deadline) {
                auto lock = client->node().lock();
                throw std::runtime_error("not linked within the start-up time on domain "
                    + std::to_string(o.domain) + ": " + unlinked());
            }
        }
    }

    // Runs the client's loop until every named process has announced itself; throws when one
    // exits first, a signal comes, or announce_timeout passes.
    void await_presence(const std::vector<std::string>& names)
    {
        const auto all_there = [&] {
            for (const auto& name : names) {
                bool found = false;
                for (const auto& p : client->presence().peers().peers()) {
                    found = found || p.name == name;
                }
                if (!found) {
                    return false;
                }
            }
            return true;
        };
        const auto deadline = steady::now() + announce_timeout;
        const auto exited = [&] {
            std::lock_guard lock(dead_mutex);
            return dead;
        };
        while (!client->pump_until(
            [&] { return all_there() || !exited().empty(); }, deadline - steady::now())) {
            if (interrupted_signal() != 0) {
                throw std::runtime_error("interrupted");
            }
            if (steady::now() >= deadline) {
                std::string list;
                for (const auto& n : names) {
                    list += (list.empty() ? "" : ", ") + n;
                }
                throw std::runtime_error(
                    list + " not all there within 15 s on domain " + std::to_string(o.domain));
            }
        }
        if (const auto d = exited(); !d.empty()) {
            throw std::runtime_error(d + " exited before it was ready");
        }
    }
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
    if (o.commander == "controller" && o.model.empty() && !o.attach) {
        throw common::input_error("the controller needs a model file");
    }
    if (o.shadow_pilot && o.attach) {
        throw common::input_error("a shadow pilot is started by the session, never attached to");
    }
    if (o.vessels < 1) {
        throw common::input_error("--vessels: must be at least 1");
    }
    if (o.feed != "plant" && o.feed != "nmea") {
        throw common::input_error("--feed: '" + o.feed + "' is not one of plant, nmea");
    }
    const bool nmea = o.feed == "nmea";
    if (nmea && o.vessels != 1) {
        throw common::input_error("--feed nmea: one vessel only (one receiver, one harbour-nav)");
    }
    if (o.gpsd && !nmea) {
        throw common::input_error("--gpsd: only with --feed nmea");
    }
    const std::string bin = executable_dir();
    const auto ship = o.config.empty() ? dynamics::ship_params{} : config::load_ship_file(o.config);
    // The wave parameters travel with λ in metres, which needs the ship's length.
    s.hull = scenario::hull_from_ship(ship);

    const std::string dds_config = config::find_share_file("dds/cyclonedds-loopback.xml", bin);
    const std::string uri = "file://" + dds_config + "," + session_dds_xml
        + (o.vessels > 1 ? std::string(",") + batch_dds_xml : std::string());

    s.signals = std::make_unique<dds::shutdown_signals>();
    s.commander_name = o.commander;
    if (o.attach) {
        s.attach(uri);
        return;
    }
    // Children's exits reach the client's loop as events (their pidfds, watched on a thread).
    // The client is made once the children are on their way (its participant's start-up then
    // overlaps theirs); an exit before it exists is handed over when it does.
    s.children.on_exit([&s](const std::string& name, const launch::exit_info& how) {
        std::lock_guard lock(s.dead_mutex);
        if (s.dead.empty()) {
            s.dead = name + " (" + how.describe() + ")";
        }
        if (s.client) {
            s.client->process_exited(name, how.describe(), name == "plant", name == "logger");
        } else {
            s.early_exits.emplace_back(name, how.describe());
        }
    });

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
    // With several vessels every child serves them all (no --vessel filter).
    auto common_args = [&](std::vector<std::string> extra) {
        std::vector<std::string> a = {"--domain", domain, "--log-level", o.log_level};
        if (o.vessels == 1) {
            a.insert(a.end(), {"--vessel", o.vessel});
        }
        if (!o.config.empty()) {
            a.insert(a.end(), {"--config", o.config});
        }
        if (!o.security_dir.empty()) {
            a.insert(a.end(), {"--security", o.security_dir});
        }
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    };
    // Plant, commander and wave provider: with several vessels, answers on the loop thread (see
    // batch_dds_xml).
    auto answering_args = [&](std::vector<std::string> extra) {
        if (o.vessels > 1) {
            extra.insert(extra.end(), {"--dispatch", "waitset"});
        }
        return common_args(std::move(extra));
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
    const auto t_start = steady::now();
    // The navigation path: the plant's sentences on a loopback TCP port, gpsd (if asked) on
    // another, both datums from one harbour file.
    std::vector<std::string> plant_extra = {"--wait-for", "logger"};
    if (o.shadow_pilot) {
        // A shadow labels every state from a run's first: state 0 waits until its ShipState
        // reader is matched too, beside the commander's, the logger's and the wave provider's.
        plant_extra.insert(
            plant_extra.end(), {"--min-state-readers", std::to_string(o.with_waves ? 4 : 3)});
    }
    std::string nmea_url, harbour_file;
    int gpsd_port = 0;
    if (nmea) {
        harbour_file = o.harbour_file.empty()
            ? config::find_share_file("harbours/example.toml", bin)
            : fs::absolute(o.harbour_file).string();
        nmea_url = "127.0.0.1:" + std::to_string(free_loopback_port());
        plant_extra.insert(
            plant_extra.end(), {"--nmea-out", "tcp://" + nmea_url, "--harbour", harbour_file});
        if (o.gpsd) {
            gpsd_port = free_loopback_port();
        }
    }
    // Every lockstep run waits until the logger hears it whole (the plant's readiness check).
    s.plant = &s.children.start(
        spec("plant", "harbour-plant", answering_args(plant_extra), cpus.plant), sink);
    if (o.commander == "pilot") {
        s.commander = &s.children.start(
            spec("pilot", "harbour-pilot", answering_args({}), cpus.commander), sink);
    } else {
        s.commander = &s.children.start(spec("controller", "harbour-controller",
                                            answering_args({"--model", o.model}), cpus.commander),
            sink);
    }
    if (o.shadow_pilot) {
        // Shares the commander's CPU: it answers the same states, off the lockstep's critical
        // path (no step waits for it).
        s.shadow = &s.children.start(
            spec("pilot-shadow", "harbour-pilot",
                answering_args({"--shadow", "--name", "pilot-shadow"}), cpus.commander),
            sink);
    }
    if (o.with_waves) {
        s.wave
            = &s.children.start(spec("wave", "harbour-wave", answering_args({}), cpus.wave), sink);
    }
    if (nmea) {
        std::vector<std::string> nav_args = {"--harbour", harbour_file};
        if (o.gpsd) {
            // gpsd decodes position and speed (TPV) and the HCHDT heading (ATT); its NMEA pass-
            // through feeds harbour-nav's own reader for the rest. harbour-nav reconnects to it:
            // gpsd starts once the plant's server listens (it gives up on a source it cannot
            // open at start-up).
            nav_args.insert(nav_args.end(), {"--gpsd", "127.0.0.1:" + std::to_string(gpsd_port)});
        } else {
            nav_args.insert(nav_args.end(), {"--nmea", "tcp://" + nmea_url});
        }
        s.nav = &s.children.start(
            spec("nav", "harbour-nav", common_args(nav_args), cpus.commander), sink);
    }
    // The logger with them, on the last participant index, whatever the order in which they
    // come up. Cyclone sends a sample to its readers one after the other in the order of their
    // ports, and the index gives the port: the logger's copy of every ShipState, ShipCommand and
    // WaveForce then goes after the copies the next step waits for (bench/cosim measured the
    // lockstep ~1.5x faster than with the logger first).
    //
    // It also runs at nice 10 and takes from its readers every 5 ms rather than at every sample:
    // on two cores its wake-ups otherwise take turns from the plant, commander and wave provider
    // while the step waits on them. Its readers keep every sample (reliable, KEEP_ALL); a logger
    // that falls behind makes the writers wait, it never drops a sample.
    auto logger_spec = spec(
        "logger", "harbour-logger", common_args({"--db", o.db, "--drain-ms", "5"}), cpus.logger);
    logger_spec.env = {{"CYCLONEDDS_URI", uri + "," + logger_index_xml}};
    logger_spec.nice = 10;
    s.logger = &s.children.start(std::move(logger_spec), sink);
    {
        // Our own participant: pinned to loopback without touching our environment.
        auto c = s.new_client(uri);
        std::lock_guard lock(s.dead_mutex);
        s.client = std::move(c);
        for (const auto& [name, how] : s.early_exits) {
            s.client->process_exited(name, how, name == "plant", name == "logger");
        }
    }
    std::vector<std::string> names = {"plant", o.commander, "logger"};
    if (o.shadow_pilot) {
        names.push_back("pilot-shadow");
    }
    if (o.with_waves) {
        names.push_back("wave");
    }
    if (nmea) {
        names.push_back("nav");
    }
    s.await_presence(names);
    s.await_run_links(steady::now() + announce_timeout);
    if (o.gpsd) {
        // -N foreground, -n poll the source without a client, -b read-only (never configure
        // the "receiver"), -S its port; it listens on loopback only.
        const std::string exe = ::access("/usr/sbin/gpsd", X_OK) == 0 ? "/usr/sbin/gpsd" : "gpsd";
        s.gpsd = &s.children.start(
            launch::process_spec{"gpsd", exe,
                {"-N", "-n", "-b", "-S", std::to_string(gpsd_port), "tcp://" + nmea_url}, env},
            sink);
    }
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

const std::string& cosim_session::commander_name() const
{
    return impl_->commander_name;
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
    if (impl_->o.attach) {
        return "attached to the processes on the domain (commander '" + impl_->commander_name
            + "')";
    }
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

std::vector<run_result> cosim_session::run_all(const std::vector<run_spec>& runs,
    const std::function<void(std::size_t, const run_result&)>& progress)
{
    auto& s = *impl_;
    if (!s.stop_reason.empty() || s.stopped) {
        std::vector<run_result> none(runs.size());
        for (std::size_t i = 0; i < runs.size(); ++i) {
            none[i].run_id = runs[i].run_id;
        }
        return none;
    }
    std::vector<protocol::planned_run> plan;
    plan.reserve(runs.size());
    for (const auto& r : runs) {
        protocol::planned_run p;
        auto& c = p.control;
        c.run_id = r.run_id;
        c.action = protocol::run_action::start;
        c.initial = r.initial;
        c.condition = r.condition == scenario::condition::waves ? protocol::sea_condition::waves
                                                                : protocol::sea_condition::calm;
        c.waves = r.waves;
        // λ resolved to metres with this session's ship, so the provider needs no ship length.
        c.waves.wavelength_m = waves::wavelength_of(r.waves, s.hull);
        c.seed = r.seed;
        c.dt_s = r.dt_s;
        c.substeps = r.substeps;
        c.mode = r.realtime ? protocol::step_mode::realtime : protocol::step_mode::lockstep;
        c.warp = r.warp;
        c.time_limit_s = r.time_limit_s;
        c.step_timeout_s = r.step_timeout_s;
        c.commander = s.commander_name;
        p.goal = r.goal;
        p.run_timeout_s = r.run_timeout_s;
        plan.push_back(std::move(p));
    }
    protocol::client_settings cs;
    cs.origin = "campaign";
    cs.vessels = vessel_ids(s.o.vessel, s.o.vessels);
    cs.expect_logged = true;
    auto results = s.client->run_plan(cs, std::move(plan), progress);
    s.stop_reason = s.client->stop_reason();
    for (const auto& r : results) {
        if (r.outcome != "-" && !r.logged_complete.has_value()) {
            s.all_logged = false;
        }
    }
    return results;
}

run_result cosim_session::run(const run_spec& spec)
{
    auto results = run_all({spec});
    return results.front();
}

bool cosim_session::stop()
{
    auto& s = *impl_;
    if (s.stopped) {
        return s.logger_ok;
    }
    s.stopped = true;
    if (s.o.attach) {
        // Nothing of ours to stop: the deployment's processes keep running.
        s.logger_ok = true;
        return true;
    }
    // SIGTERM to several processes at once, then their exits within one shared grace period, so
    // that they wind down in parallel and a slow one costs the grace once, not once per process.
    // One still there at the end is killed, and named: a shutdown that needed SIGKILL is a fault.
    const auto stop_together = [](const std::vector<launch::process*>& ps,
                                   std::chrono::seconds grace) {
        for (auto* p : ps) {
            p->signal(SIGTERM);
        }
        const auto deadline = steady::now() + grace;
        for (auto* p : ps) {
            const auto left = std::max(std::chrono::nanoseconds(0),
                std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - steady::now()));
            if (!p->wait_for(std::chrono::duration_cast<std::chrono::milliseconds>(left))) {
                std::fprintf(stderr, "harbour: %s did not exit within %lld s of SIGTERM; killed\n",
                    p->name().c_str(), static_cast<long long>(grace.count()));
                p->signal(SIGKILL);
                (void)p->wait();
            }
        }
    };
    std::vector<launch::process*> producers;
    for (auto* p : {s.commander, s.shadow, s.wave, s.nav, s.gpsd, s.plant}) {
        if (p != nullptr) {
            producers.push_back(p);
        }
    }
    // A shadow's labels are not part of any run's verdict: the logger goes last so that it
    // takes every label the shadow wrote.
    if (s.all_logged && s.shadow == nullptr) {
        // The logger confirmed every run: nothing is left for it, all go at once.
        producers.push_back(s.logger);
        stop_together(producers, 10s);
    } else {
        // Commander, wave provider and plant first (nothing new is produced), then the logger:
        // SIGTERM makes it take what is left and commit.
        stop_together(producers, 3s);
        stop_together({s.logger}, 10s);
    }
    const auto logger_exit = *s.logger->exit_status();
    if (!logger_exit.success()) {
        std::fprintf(stderr, "harbour: logger %s\n", logger_exit.describe().c_str());
    }
    s.logger_ok = logger_exit.success();
    return s.logger_ok;
}

} // namespace harbour::cli
