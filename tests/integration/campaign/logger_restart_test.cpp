// Kill (SIGKILL) and restart the logger between runs: every committed run stays intact
// (PRAGMA integrity_check ok, step sequences complete, outcomes kept), the restarted logger
// appends to the same file, and the re-delivered TRANSIENT_LOCAL RunControl and RunEvent history
// changes nothing. Real plant, pilot and logger processes on loopback, domain 90; this test plays
// the CLI's part of the run protocol itself, so it can act between runs.

#include "complete_runs.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/logstore/reader.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
namespace hl = harbour::launch;
namespace ls = harbour::logstore;
namespace dds = harbour::dds;
using namespace std::chrono_literals;
using steady = std::chrono::steady_clock;

namespace {

constexpr int domain = 90;
const std::string bin_dir = HARBOUR_BIN_DIR;

std::unique_ptr<hl::process> start(const std::string& name, std::vector<std::string> args)
{
    std::vector<std::string> a = {"--domain", std::to_string(domain), "--log-level", "warn"};
    a.insert(a.end(), args.begin(), args.end());
    return std::make_unique<hl::process>(
        hl::process_spec{name, bin_dir + "/harbour-" + name, a, {}});
}

class cli_side {
public:
    cli_side()
        : pp_(domain)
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

    // RunControl readers ever matched (plant, loggers): grows by one per new logger.
    std::uint32_t control_matches_total() const
    {
        return w_control_.publication_matched().total_count;
    }
    bool discovered() const
    {
        return w_control_.publication_matched().current_count >= 2
            && w_goal_.publication_matched().current_count >= 2
            && r_event_.subscription_matched().current_count >= 2;
    }

    void start_run(std::uint32_t run_id, double heading_deg)
    {
        harbour_msg_DockingGoal g{};
        dds::set_string(g.vessel_id, "boat1");
        g.run_id = run_id;
        g.x = 75.0;
        g.y = 35.0;
        g.psi = 15.0 * std::numbers::pi / 180.0;
        g.tolerance = 0.05;
        w_goal_.write(g);
        harbour_msg_RunControl c{};
        dds::set_string(c.vessel_id, "boat1");
        c.run_id = run_id;
        c.action = harbour_msg_ACTION_START;
        c.psi0 = heading_deg * std::numbers::pi / 180.0;
        c.condition = harbour_msg_CONDITION_CALM;
        dds::set_string(c.waves.model, "calm");
        c.seed = 1;
        c.dt = 0.1;
        c.substeps = 10;
        c.mode = harbour_msg_MODE_LOCKSTEP;
        c.warp = 1.0;
        c.time_limit_s = 400;
        c.step_timeout_s = 2.0;
        dds::set_string(c.commander, "pilot");
        w_control_.write(c);
    }

    std::optional<harbour_msg_RunEvent> wait_terminal(
        std::uint32_t run_id, std::chrono::milliseconds timeout)
    {
        const auto deadline = steady::now() + timeout;
        while (steady::now() < deadline) {
            ws_.wait(50ms);
            std::vector<harbour_msg_RunEvent> got;
            r_event_.take(got);
            for (const auto& e : got) {
                if (e.run_id == run_id && e.kind != harbour_msg_EVENT_STARTED) {
                    return e;
                }
            }
        }
        return std::nullopt;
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

// Waits until the logger has committed its verdict that `run` is complete. A state after the
// terminal event can be committed before the last command or the event itself (they come on
// other readers), so the last state alone does not say that nothing is still on its way.
bool wait_complete(const std::string& db, std::uint32_t run, std::chrono::milliseconds timeout)
{
    const auto deadline = steady::now() + timeout;
    while (steady::now() < deadline) {
        try {
            const ls::reader log(db);
            if (const auto info = log.run(run); info && info->complete.value_or(false)) {
                return true;
            }
        } catch (const ls::bad_database&) {
            // not created yet
        }
        std::this_thread::sleep_for(5ms);
    }
    return false;
}

template <class P> bool wait_until(P pred, std::chrono::milliseconds timeout)
{
    const auto deadline = steady::now() + timeout;
    while (!pred()) {
        if (steady::now() >= deadline) {
            return false;
        }
        std::this_thread::sleep_for(5ms);
    }
    return true;
}

TEST(logger_restart, killed_and_restarted_logger_keeps_every_committed_run_intact)
{
    const fs::path dir
        = fs::temp_directory_path() / ("harbour-logger-restart-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string db = (dir / "restart.db").string();

    cli_side cli;
    auto logger = start("logger", {"--db", db});
    auto plant = start("plant", {"--min-state-readers", "2"});
    auto pilot = start("pilot", {});
    ASSERT_TRUE(wait_until([&] { return cli.discovered(); }, 15s));
    std::this_thread::sleep_for(300ms); // pilot ↔ logger matching, invisible from here

    const double headings[] = {-45.0, 0.0, 60.0};
    for (std::uint32_t run = 1; run <= 3; ++run) {
        SCOPED_TRACE("run " + std::to_string(run));
        cli.start_run(run, headings[run - 1]);
        const auto e = cli.wait_terminal(run, 30s);
        ASSERT_TRUE(e.has_value());
        ASSERT_EQ(e->kind, harbour_msg_EVENT_DOCKED) << dds::get_string(e->reason);
        ASSERT_TRUE(wait_complete(db, run, 10s));
        if (run == 3) {
            break;
        }
        // Kill the logger between runs, without a chance to flush, and start a new one.
        logger->signal(SIGKILL);
        const auto st = logger->wait();
        EXPECT_EQ(st.signal, SIGKILL);
        {
            const ls::reader log(db); // readable at once after the kill (WAL recovery)
            EXPECT_EQ(log.integrity_check(), "ok");
            EXPECT_EQ(log.run(run)->outcome.value_or(""), "DOCKED");
        }
        const auto before = cli.control_matches_total();
        logger = start("logger", {"--db", db});
        ASSERT_TRUE(wait_until([&] { return cli.control_matches_total() > before; }, 15s));
        std::this_thread::sleep_for(500ms);
    }
    logger->signal(SIGTERM);
    const auto st = logger->wait_for(10s);
    ASSERT_TRUE(st.has_value());
    EXPECT_TRUE(st->success()) << st->describe(); // clean shutdown on SIGTERM: exit 0

    harbour_test::expect_complete_docked_runs(db, 3);
    const ls::reader log(db);
    for (std::int64_t run = 1; run <= 3; ++run) {
        // The restarted loggers received the RunEvent history again: stored once each.
        std::size_t docked = 0;
        for (const auto& e : log.events(run)) {
            docked += e.kind == "DOCKED" ? 1 : 0;
        }
        EXPECT_EQ(docked, 1u) << "run " << run;
    }
    pilot.reset();
    plant.reset();
    fs::remove_all(dir);
}

} // namespace
