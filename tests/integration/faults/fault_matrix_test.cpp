// The fault matrix (docs/reliability.md): every process of a deployment — plant, pilot,
// controller, wave provider, logger, nav, dashboard — killed (SIGKILL) or frozen (SIGSTOP, then
// SIGCONT after 1 s) at start-up, mid-run and between runs, in lockstep and in real time, each
// case on a DDS domain of its own (domain_ranges below) with real processes on loopback and a
// test-side participant playing the CLI. Each case asserts its stated behaviour and prints one
// "matrix |" line with what happened and how long it took; every child is reaped on every path.

#include "constant_model.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/dds/dds.hpp"
#include "recording_harness.hpp"
#include "test_process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace dds = harbour::dds;
namespace fs = std::filesystem;
using harbour::test::child_process;
using namespace std::chrono_literals;
using steady = std::chrono::steady_clock;

namespace {

const std::string vessel = "boat1";

enum class mode { lockstep, realtime };
enum class process { plant, pilot, controller, wave, logger, nav, dashboard };
enum class fault { kill, stop };
enum class phase { start_up, mid_run, between_runs };

const char* name(mode m)
{
    return m == mode::lockstep ? "lockstep" : "realtime";
}
const char* name(process p)
{
    constexpr std::array names{
        "plant", "pilot", "controller", "wave", "logger", "nav", "dashboard"};
    return names[static_cast<std::size_t>(p)];
}
const char* name(fault f)
{
    return f == fault::kill ? "SIGKILL" : "SIGSTOP";
}
const char* name(phase p)
{
    constexpr std::array names{"start-up", "mid-run", "between runs"};
    return names[static_cast<std::size_t>(p)];
}

// How long a frozen process stays frozen: longer than every liveliness lease (0.25 s) and than
// the real-time staleness limit, shorter than the lockstep step timeout.
constexpr auto freeze = 1000ms;
// Lockstep: a step may wait this long for its answers (RunControl.step_timeout_s).
constexpr double lockstep_step_timeout_s = 2.5;
// Real time: a command older than this is stale (the plant then holds rpm 0).
constexpr double realtime_step_timeout_s = 0.3;
constexpr double warp = 4.0;

struct fault_case {
    mode m;
    process p;
    fault f;
    phase ph;
    int domain;
};

std::string case_name(const fault_case& c)
{
    std::string s = std::string(name(c.m)) + "_" + name(c.p) + "_"
        + (c.f == fault::kill ? "kill" : "stop") + "_"
        + (c.ph == phase::start_up       ? "start_up"
                : c.ph == phase::mid_run ? "mid_run"
                                         : "between_runs");
    return s;
}

// A file of the case's own in the suite's output directory.
std::string case_path(const fault_case& c, const std::string& file)
{
    return std::string(HARBOUR_TEST_OUT_DIR) + "/" + case_name(c) + "_" + file;
}

std::unique_ptr<child_process> start(const fault_case& c, const std::string& exe,
    const std::string& log_name, std::vector<std::string> extra)
{
    std::vector<std::string> argv{exe, "--domain", std::to_string(c.domain)};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return std::make_unique<child_process>(std::move(argv), case_path(c, log_name + ".log"));
}

// The CLI's side plus a recorder of every ShipCommand with its arrival time (real time: when the
// commanders answered rpm 0).
class harness : public harbour::test::recording_harness {
public:
    explicit harness(int domain)
        : recording_harness(domain)
    {
    }

    // The states of a run, one per step (an unanswered state may come again).
    std::vector<harbour_msg_ShipState> states(std::uint32_t run) const
    {
        std::vector<harbour_msg_ShipState> out;
        for (const auto& s : of_run(all_states(), run, vessel)) {
            if (out.empty() || s.step > out.back().step) {
                out.push_back(s);
            }
        }
        return out;
    }
    double last_t(std::uint32_t run) const
    {
        const auto s = states(run);
        return s.empty() ? -1.0 : s.back().t;
    }
};

double seconds_since(steady::time_point t)
{
    return std::chrono::duration<double>(steady::now() - t).count();
}

// A deployment as `harbour up` or a boat would run it, each process a child of the test.
class deployment {
public:
    explicit deployment(const fault_case& c)
        : c_(c)
        , db_(case_path(c, "log.db"))
        , uses_waves_(c.p == process::wave)
        , uses_nav_(c.p == process::nav)
        , commander_(c.p == process::controller || c.p == process::nav ? "controller" : "pilot")
    {
        fs::remove(db_);
        fs::remove(db_ + "-wal");
        fs::remove(db_ + "-shm");
        const int d = c.domain;
        logger_ = start(c, HARBOUR_LOGGER_EXE, "logger", {"--vessel", vessel, "--db", db_});
        std::vector<std::string> plant_args{"--vessel", vessel, "--wait-for", "logger"};
        const std::string harbour_file
            = std::string(HARBOUR_SOURCE_DIR) + "/deploy/harbours/example.toml";
        const std::string nmea_url = "127.0.0.1:" + std::to_string(21000 + d);
        if (uses_nav_) {
            plant_args.insert(
                plant_args.end(), {"--nmea-out", "tcp://" + nmea_url, "--harbour", harbour_file});
        }
        plant_ = start(c, HARBOUR_PLANT_EXE, "plant", plant_args);
        if (commander_ == "pilot") {
            commander_proc_ = start(c, HARBOUR_PILOT_EXE, "pilot", {"--vessel", vessel});
        } else {
            // A model that answers every state with the same command: the controller's side of
            // the protocol, without a trained network.
            const std::string model = case_path(c, "model.json");
            harbour::ann::save_model(harbour::test::constant_model(0.1, 500.0), model);
            commander_proc_ = start(c, HARBOUR_CONTROLLER_EXE, "controller",
                {"--vessel", vessel, "--model", model, "--stale-after", "1.0"});
        }
        if (uses_waves_) {
            wave_ = start(c, HARBOUR_WAVE_EXE, "wave", {"--vessel", vessel});
        }
        if (uses_nav_) {
            nav_ = start(c, HARBOUR_NAV_EXE, "nav",
                {"--vessel", vessel, "--nmea", "tcp://" + nmea_url, "--harbour", harbour_file});
        }
        if (c.p == process::dashboard) {
            dashboard_ = start(
                c, HARBOUR_DASHBOARD_EXE, "dashboard", {"--http", "127.0.0.1:0", "--db", db_});
        }
    }

    child_process& target() const
    {
        switch (c_.p) {
        case process::plant:
            return *plant_;
        case process::pilot:
        case process::controller:
            return *commander_proc_;
        case process::wave:
            return *wave_;
        case process::logger:
            return *logger_;
        case process::nav:
            return *nav_;
        case process::dashboard:
            return *dashboard_;
        }
        return *plant_;
    }
    // The Presence names of the processes started.
    std::vector<std::string> names() const
    {
        std::vector<std::string> out{"logger", "plant", commander_};
        if (wave_) {
            out.push_back("wave");
        }
        if (nav_) {
            out.push_back("nav");
        }
        if (dashboard_) {
            out.push_back("dashboard");
        }
        return out;
    }
    std::string target_name() const
    {
        return c_.p == process::pilot || c_.p == process::controller ? commander_ : name(c_.p);
    }
    child_process& plant() const { return *plant_; }
    child_process& commander() const { return *commander_proc_; }
    const std::string& commander_name() const { return commander_; }
    const std::string& db() const { return db_; }
    bool waves() const { return uses_waves_; }
    // States from harbour-nav: the logger decides such a run only when it stops or after its
    // patience (nothing says which feed state is the last), so there is no LOGGED to wait for.
    bool nav_feed() const { return uses_nav_; }

    // Every process not killed by the test, in the order they went up.
    std::vector<child_process*> survivors() const
    {
        std::vector<child_process*> out;
        for (const auto* p : {&logger_, &plant_, &commander_proc_, &wave_, &nav_, &dashboard_}) {
            if (*p && !(c_.f == fault::kill && p->get() == &target())) {
                out.push_back(p->get());
            }
        }
        return out;
    }

    // SIGTERM to every survivor; the exit status of each, by its log name.
    std::vector<std::pair<std::string, std::optional<int>>> stop_all()
    {
        std::vector<std::pair<std::string, std::optional<int>>> out;
        if (c_.f == fault::kill) {
            target().wait_exit(5s);
        }
        for (auto* p : survivors()) {
            p->signal(SIGCONT);
            p->signal(SIGTERM);
        }
        for (auto* p : survivors()) {
            auto st = p->wait_exit(10s);
            if (!st) {
                p->signal(SIGKILL);
                p->wait_exit(5s);
            }
            out.emplace_back(p->output().substr(0, 40), st);
        }
        return out;
    }

private:
    fault_case c_;
    std::string db_;
    bool uses_waves_, uses_nav_;
    std::string commander_;
    std::unique_ptr<child_process> logger_, plant_, commander_proc_, wave_, nav_, dashboard_;
};

// One run's row of `harbour runs --json`.
struct logged_run {
    std::uint32_t run_id = 0;
    std::string outcome;
    bool complete = false;
    std::string detail;
    std::string reason;
    long long steps = 0;
};

std::string run_cli(const std::string& args)
{
    const std::string cmd = std::string(HARBOUR_CLI_EXE) + " " + args + " 2>&1";
    std::string out;
    if (FILE* p = ::popen(cmd.c_str(), "r")) {
        std::array<char, 4096> buf{};
        while (std::fgets(buf.data(), buf.size(), p)) {
            out += buf.data();
        }
        ::pclose(p);
    }
    return out;
}

std::vector<logged_run> logged_runs(const std::string& db)
{
    if (!fs::exists(db)) {
        return {}; // a logger killed before it made its file
    }
    const std::string out = run_cli("runs --json --db " + db);
    std::vector<logged_run> runs;
    const auto j = nlohmann::json::parse(out, nullptr, false);
    if (!j.is_array()) {
        ADD_FAILURE() << "harbour runs --json: " << out;
        return runs;
    }
    for (const auto& r : j) {
        logged_run l;
        const auto text = [&r](const char* key) {
            return r.contains(key) && r[key].is_string() ? r[key].get<std::string>()
                                                         : std::string();
        };
        l.run_id = r.value("run_id", 0u);
        l.outcome = text("outcome");
        l.complete
            = r.contains("complete") && r["complete"].is_boolean() && r["complete"].get<bool>();
        l.detail = text("complete_detail");
        l.reason = text("reason");
        l.steps = r.contains("steps") && r["steps"].is_number() ? r["steps"].get<long long>() : 0;
        runs.push_back(l);
    }
    return runs;
}

std::string integrity(const std::string& db)
{
    if (!fs::exists(db)) {
        return "ok"; // nothing was ever committed (and sqlite3 would make the file)
    }
    std::string out;
    const std::string cmd = "sqlite3 " + db + " 'pragma integrity_check' 2>&1";
    if (FILE* p = ::popen(cmd.c_str(), "r")) {
        std::array<char, 512> buf{};
        while (std::fgets(buf.data(), buf.size(), p)) {
            out += buf.data();
        }
        ::pclose(p);
    }
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) {
        out.pop_back();
    }
    return out;
}

class fault_matrix : public ::testing::TestWithParam<fault_case> { };

harbour::test::run_spec spec_for(const fault_case& c, const deployment& d, std::uint32_t run)
{
    harbour::test::run_spec r;
    r.vessel = vessel;
    r.run_id = run;
    r.heading_deg = 30;
    r.commander = d.commander_name();
    if (c.m == mode::lockstep) {
        r.step_timeout_s = lockstep_step_timeout_s;
        // The constant controller never docks: a short limit ends its runs TIMEOUT.
        r.time_limit_s = d.commander_name() == "controller" ? 60 : 400;
    } else {
        r.mode = harbour_msg_MODE_REALTIME;
        r.warp = warp;
        r.step_timeout_s = realtime_step_timeout_s;
        r.u0 = 1.0;
        r.time_limit_s = 400;
    }
    return r;
}

void start_run(harness& h, const fault_case& c, const deployment& d, std::uint32_t run)
{
    const auto r = spec_for(c, d, run);
    h.start(r, [&](harbour_msg_RunControl& rc) {
        if (d.waves()) {
            rc.condition = harbour_msg_CONDITION_WAVES;
            dds::set_string(rc.waves.model, "regular");
        }
    });
}

// The fault, and for SIGSTOP the SIGCONT `freeze` later while the harness keeps taking samples.
steady::time_point inject(const fault_case& c, child_process& target)
{
    const auto at = steady::now();
    if (c.f == fault::kill) {
        target.signal(SIGKILL);
        target.wait_exit(5s);
    } else {
        target.signal(SIGSTOP);
    }
    return at;
}

void resume(harness& h, const fault_case& c, child_process& target, steady::time_point at)
{
    if (c.f != fault::stop) {
        return;
    }
    h.pump_until([] { return false; },
        std::chrono::duration_cast<std::chrono::milliseconds>(freeze - (steady::now() - at)));
    target.signal(SIGCONT);
}

std::string describe(const std::optional<harbour_msg_RunEvent>& e)
{
    if (!e) {
        return "no end";
    }
    return std::string(dds::event_kind_name(e->kind)) + " by "
        + std::string(dds::get_string(e->origin))
        + (dds::get_string(e->reason).empty() ? ""
                                              : ": " + std::string(dds::get_string(e->reason)));
}

// A process that only watches or records (never answers a step) or that a frozen-then-thawed
// pause cannot disturb: lockstep determinism says the run is the undisturbed one.
bool same_states(
    const std::vector<harbour_msg_ShipState>& a, const std::vector<harbour_msg_ShipState>& b)
{
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i].step != b[i].step || a[i].x != b[i].x || a[i].y != b[i].y || a[i].psi != b[i].psi
            || a[i].u != b[i].u) {
            return false;
        }
    }
    return true;
}

// Waits until every process in `names` has announced itself and has the links a run needs: its
// RunControl and DockingGoal readers linked to the harness's writers, and the logger's ShipState
// reader linked to the plant's writer (what `harbour campaign` waits for before its first START).
bool await_ready(harness& h, const std::vector<std::string>& names, std::chrono::milliseconds t)
{
    namespace ep = harbour::protocol::endpoint;
    return h.pump_until(
        [&] {
            const auto& table = h.peers();
            std::optional<harbour::protocol::peer_id> plant, logger;
            for (const auto& name : names) {
                const harbour::protocol::presence* found = nullptr;
                for (const auto& p : table.peers()) {
                    if (p.name == name) {
                        found = &p;
                    }
                }
                if (found == nullptr) {
                    return false;
                }
                for (const auto& [w, r] : {std::pair{ep::control_writer, ep::control_reader},
                         std::pair{ep::goal_writer, ep::goal_reader}}) {
                    if ((found->endpoints & r) != 0 && !table.link(table.self(), w, found->id, r)) {
                        return false;
                    }
                }
                if (name == "plant") {
                    plant = found->id;
                } else if (name == "logger") {
                    logger = found->id;
                }
            }
            return !plant || !logger
                || table.link(*plant, ep::state_writer, *logger, ep::state_reader);
        },
        t);
}

// After a run's end: its last state at the harness and, with a logger, the logger's LOGGED (its
// verdict is in the file) — what the CLI waits for before it reports a run.
bool settle(harness& h, std::uint32_t run, const harbour_msg_RunEvent& end, bool with_logger)
{
    return h.pump_until(
        [&] {
            const auto s = h.states(run);
            // Step −1: the run ended before its first state.
            const bool last_state = end.step < 0 || (!s.empty() && s.back().step >= end.step);
            bool logged = !with_logger;
            for (const auto& e : h.events()) {
                logged = logged
                    || (e.kind == harbour_msg_EVENT_LOGGED && e.run_id == run
                        && dds::get_string(e.vessel_id) == vessel);
            }
            return last_state && logged;
        },
        10s);
}

// The first line after byte `from` of a process's output that holds `needle`, and when it was
// seen; polls the log file (the process writes it as it goes).
// When `p` logged the first line holding `needle` after offset `from`, by the line's own stamp
// (not when this test saw it, which on a loaded machine can be much later).
std::optional<std::chrono::system_clock::time_point> wait_line(harness& h, const child_process& p,
    const std::string& needle, std::size_t from, std::chrono::milliseconds timeout)
{
    std::optional<std::chrono::system_clock::time_point> at;
    h.pump_until(
        [&] {
            const auto out = p.output();
            const auto found = out.size() > from ? out.find(needle, from) : std::string::npos;
            if (found != std::string::npos) {
                at = harbour::test::log_line_stamp(out, found);
                return true;
            }
            return false;
        },
        timeout);
    return at;
}

const harbour_msg_RunEvent* logged_event_of(const harness& h, std::uint32_t run)
{
    for (const auto& e : h.events()) {
        if (e.kind == harbour_msg_EVENT_LOGGED && e.run_id == run) {
            return &e;
        }
    }
    return nullptr;
}

TEST_P(fault_matrix, stated_behaviour_holds)
{
    const fault_case c = GetParam();
    deployment d(c);
    harness h(c.domain);
    const bool is_commander = c.p == process::pilot || c.p == process::controller;
    const bool killed = c.f == fault::kill;
    const bool logger_dies = killed && c.p == process::logger;
    const bool plant_dies = killed && c.p == process::plant;
    std::string observed;
    double took_s = -1;
    std::optional<steady::time_point> fault_at;
    auto names = d.names();

    if (c.ph == phase::start_up) {
        // While the processes are still coming up (they take 0.1–0.3 s to join).
        std::this_thread::sleep_for(100ms);
        fault_at = inject(c, d.target());
        resume(h, c, d.target(), *fault_at);
        if (killed) {
            std::erase(names, d.target_name());
        }
    }
    ASSERT_TRUE(await_ready(h, names, 20s)) << "not up: " << d.plant().output();

    if (c.m == mode::lockstep) {
        std::optional<harbour_msg_RunEvent> ref_end;
        std::vector<harbour_msg_ShipState> ref_states;
        std::uint32_t hit = 1;
        if (c.ph != phase::start_up) {
            // The undisturbed run: what the faulted one must be, step for step, if the fault
            // must not show.
            start_run(h, c, d, 1);
            ref_end = h.wait_terminal(vessel, 1, 60s);
            ASSERT_TRUE(ref_end.has_value()) << d.plant().output();
            ASSERT_TRUE(settle(h, 1, *ref_end, true)) << d.plant().output();
            ref_states = h.states(1);
            hit = 2;
            if (c.ph == phase::between_runs) {
                fault_at = inject(c, d.target());
                resume(h, c, d.target(), *fault_at);
            }
            start_run(h, c, d, hit);
            if (c.ph == phase::mid_run) {
                ASSERT_TRUE(h.pump_until([&] { return h.states(hit).size() >= 100; }, 30s))
                    << d.plant().output();
                fault_at = inject(c, d.target());
                resume(h, c, d.target(), *fault_at);
            }
        } else {
            // A fault at start-up is timed from the run's START: the plant's discovery wait
            // begins when it takes the START, however long the others took to come up.
            fault_at = steady::now();
            start_run(h, c, d, hit);
        }
        // Nobody ends a run whose plant is dead: give it a moment only.
        const auto e = h.wait_terminal(vessel, hit, plant_dies ? 3s : 60s);
        took_s = seconds_since(*fault_at);
        observed = describe(e);
        const bool ends_as_undisturbed = !killed || c.p == process::dashboard;
        if (plant_dies) {
            EXPECT_FALSE(e.has_value()) << describe(e);
        } else {
            ASSERT_TRUE(e.has_value()) << "a hang: " << d.plant().output();
        }
        if (e && ends_as_undisturbed) {
            // A pause below the step timeout, or a process no step waits for, does not show.
            EXPECT_TRUE(settle(h, hit, *e, true)) << "no LOGGED for run " << hit;
            if (ref_end) {
                EXPECT_EQ(e->kind, ref_end->kind) << describe(e);
                EXPECT_TRUE(same_states(h.states(hit), ref_states))
                    << h.states(hit).size() << " states against " << ref_states.size();
            } else {
                EXPECT_TRUE(
                    e->kind == harbour_msg_EVENT_DOCKED || e->kind == harbour_msg_EVENT_TIMEOUT)
                    << describe(e);
            }
        }
        if (e && killed && c.p != process::dashboard && !plant_dies) {
            // The run waits for a dead commander or wave provider for at most the step timeout,
            // then ends ABORTED by the plant naming it. A dead logger only holds the step
            // timeout: the plant goes on while its answerers answer, and ends the run ABORTED
            // naming the logger once Cyclone drops the logger's participant (its lease, 10 s).
            // "'pilot'", "wave provider" or "logger" (the missing role at start-up).
            const std::string needle = c.p == process::wave ? "wave"
                : c.p == process::logger                    ? "logger"
                                                            : "'" + d.target_name() + "'";
            // Not ready at all (start-up): the plant waits its discovery time (5 s) first.
            const double bound_s = c.ph == phase::start_up ? 5.0
                : logger_dies                              ? 10.0
                                                           : lockstep_step_timeout_s;
            if (logger_dies && e->kind != harbour_msg_EVENT_ABORTED) {
                EXPECT_TRUE(e->kind == harbour_msg_EVENT_DOCKED) << describe(e);
            } else {
                EXPECT_EQ(e->kind, harbour_msg_EVENT_ABORTED) << describe(e);
                EXPECT_EQ(std::string(dds::get_string(e->origin)), "plant");
                EXPECT_NE(describe(e).find(needle), std::string::npos) << describe(e);
                EXPECT_LE(took_s, bound_s + 1.5) << describe(e);
            }
            if (!logger_dies) {
                EXPECT_TRUE(settle(h, hit, *e, true)) << "no LOGGED for run " << hit;
            }
        }
    } else {
        // Real time: the runs go on the wall clock (warp 4); the fault hits run 1 mid-run, or
        // comes before run 1 (start-up) or run 2 (between runs).
        std::uint32_t hit = 1;
        if (c.ph == phase::between_runs) {
            start_run(h, c, d, 1);
            ASSERT_TRUE(h.pump_until([&] { return h.last_t(1) >= 5.0; }, 30s));
            h.stop(1, vessel);
            const auto e1 = h.wait_terminal(vessel, 1, 10s);
            ASSERT_TRUE(e1.has_value());
            ASSERT_TRUE(d.nav_feed() || settle(h, 1, *e1, true)) << d.plant().output();
            fault_at = inject(c, d.target());
            resume(h, c, d.target(), *fault_at);
            hit = 2;
        }
        std::size_t plant_from = d.plant().output().size();
        start_run(h, c, d, hit);
        const auto started = steady::now();
        std::chrono::system_clock::time_point fault_wall{};
        if (c.ph == phase::mid_run) {
            ASSERT_TRUE(h.pump_until([&] { return h.last_t(hit) >= 10.0; }, 30s))
                << d.plant().output();
            plant_from = d.plant().output().size();
            fault_wall = std::chrono::system_clock::now();
            fault_at = inject(c, d.target());
        }
        const auto from = c.ph == phase::mid_run ? *fault_at : started;
        // A commander, or the nav that feeds the controller: the boat's command chain.
        const bool chain = is_commander || c.p == process::nav;
        const std::string commanded = "commands from '" + d.commander_name() + "' in force";
        if (chain && c.ph == phase::mid_run) {
            // The chain broken mid-run (dead, or frozen): the plant holds rpm 0 once the last
            // command is older than the staleness limit (0.3 s), or at once when the commander's
            // writer is seen gone (its lease, 0.25 s).
            const auto said = wait_line(h, d.plant(), " rpm 0", plant_from, 3s);
            ASSERT_TRUE(said.has_value()) << d.plant().output();
            took_s = std::chrono::duration<double>(*said - fault_wall).count();
            observed = "plant: rpm 0";
            EXPECT_LT(took_s, 0.5) << d.plant().output();
            resume(h, c, d.target(), *fault_at);
        } else if (c.ph == phase::mid_run) {
            resume(h, c, d.target(), *fault_at);
        }
        // Two wall seconds more of the run: it goes on (commanded, unless the chain is dead),
        // or ends saying why.
        const double t_mark = h.last_t(hit);
        const auto e = h.wait_terminal(vessel, hit, 2s);
        const auto window_end = steady::now();
        bool commanded_late = false; // a command for this run in the window's last second
        for (const auto& sc : h.commands()) {
            commanded_late = commanded_late
                || (sc.c.run_id == hit && sc.c.rpm != 0.0 && sc.at >= window_end - 1s);
        }
        if (chain && killed && c.ph != phase::mid_run) {
            // No chain for the whole run: never a command in force, rpm 0 throughout.
            EXPECT_EQ(d.plant().output().find(commanded, plant_from), std::string::npos)
                << d.plant().output();
            observed = "never commanded: rpm 0 throughout";
            took_s = std::chrono::duration<double>(window_end - from).count();
        } else if (!plant_dies && !(chain && killed)) {
            // Everything else: commanded to the end of the window (after a freeze too).
            EXPECT_TRUE(commanded_late) << "not commanded again: " << d.plant().output();
        }
        if (observed.empty()) {
            observed = e ? describe(e) : "runs on, commanded";
            took_s = std::chrono::duration<double>(steady::now() - from).count();
        }
        if (!plant_dies && !e && !(killed && c.p == process::nav)) {
            EXPECT_GE(h.last_t(hit), t_mark + 2.0 * warp * 0.8) << "the state stream stalls";
        }
        if (plant_dies) {
            EXPECT_FALSE(e.has_value()) << describe(e);
            observed = "no states, no end (the log keeps the run without an outcome)";
        }
        if (!e && !plant_dies) {
            h.stop(hit, vessel);
            const auto stopped = h.wait_terminal(vessel, hit, 5s);
            ASSERT_TRUE(stopped.has_value()) << d.plant().output();
            if (!logger_dies) {
                EXPECT_TRUE(d.nav_feed() || settle(h, hit, *stopped, true))
                    << "no LOGGED for run " << hit;
            }
        }
    }

    const auto exits = d.stop_all();
    const auto runs = logged_runs(d.db());
    const std::string integ = integrity(d.db());
    std::string logged;
    for (const auto& r : runs) {
        logged += (logged.empty() ? "" : "; ") + std::to_string(r.run_id) + " "
            + (r.outcome.empty() ? "no end" : r.outcome)
            + (r.complete ? " complete" : " incomplete (" + r.detail + ")");
    }
    std::printf("matrix | %s | %s | %s | %s | %s | %.2f s | log: %s | integrity %s\n", name(c.m),
        name(c.p), name(c.f), name(c.ph), observed.c_str(), took_s, logged.c_str(), integ.c_str());
    EXPECT_EQ(integ, "ok");
    // The log: every run it took to its end (a LOGGED was published) is complete, bar the
    // samples of a process killed before it could send them; a run whose end it never heard is
    // there without an outcome, never as a success.
    for (const auto& r : runs) {
        const bool logged_end = logged_event_of(h, r.run_id) != nullptr;
        // (A killed wave provider or nav takes its unsent samples with it: the run is then
        // rightly incomplete.)
        if (logged_end && !(killed && (c.p == process::wave || c.p == process::nav))) {
            EXPECT_TRUE(r.complete || r.outcome == "ABORTED") << r.run_id << ": " << r.detail;
        }
        if (!logged_end && (plant_dies || logger_dies)) {
            EXPECT_TRUE(r.outcome.empty() || r.outcome == "ABORTED" || logger_dies)
                << r.run_id << " " << r.outcome;
        }
    }
    for (const auto& [who, st] : exits) {
        EXPECT_TRUE(st.has_value()) << who << " did not exit on SIGTERM";
        EXPECT_EQ(st.value_or(-1), 0) << who << " exit status";
    }
}

// One domain per case, none shared with another test file: ctest runs neighbouring cases side by
// side. tests/unit/domains reads these ranges beside every other file's literals.
constexpr std::array<std::pair<int, int>, 6> domain_ranges{
    {{100, 127}, {131, 139}, {161, 169}, {171, 176}, {180, 199}, {30, 35}}};

std::vector<fault_case> all_cases()
{
    std::vector<fault_case> out;
    std::size_t range = 0;
    int next = domain_ranges[0].first;
    const auto domain = [&] {
        while (range < domain_ranges.size() && next > domain_ranges[range].second) {
            if (++range < domain_ranges.size()) {
                next = domain_ranges[range].first;
            }
        }
        if (range == domain_ranges.size()) {
            throw std::logic_error("fault matrix: more cases than domains in domain_ranges");
        }
        return next++;
    };
    for (const mode m : {mode::lockstep, mode::realtime}) {
        for (const process p : {process::plant, process::pilot, process::controller, process::wave,
                 process::logger, process::nav, process::dashboard}) {
            if (p == process::nav && m == mode::lockstep) {
                continue; // a navigation feed is real time only
            }
            for (const fault f : {fault::kill, fault::stop}) {
                for (const phase ph : {phase::start_up, phase::mid_run, phase::between_runs}) {
                    out.push_back({m, p, f, ph, domain()});
                }
            }
        }
    }
    return out;
}

INSTANTIATE_TEST_SUITE_P(all, fault_matrix, ::testing::ValuesIn(all_cases()),
    [](const ::testing::TestParamInfo<fault_case>& i) { return case_name(i.param); });

} // namespace
