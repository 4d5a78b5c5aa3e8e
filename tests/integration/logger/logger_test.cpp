// harbour-logger as a process (domains 40–42): what a publisher sends is in the database after
// SIGTERM (exit 0, even with a batch interval far longer than the test), a hole in a run's steps
// is reported as a warning and counted in runs.gaps, samples of other vessels are left out,
// states of no run go to a live run, the truth topic is logged as "<vessel>.truth", real-time
// runs fed by a navigation feed get their verdict, and bad flags are one line with exit status 2.

#include "cli_run.hpp"
#include "collected_process.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/logstore/reader.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
namespace hl = harbour::launch;
namespace ls = harbour::logstore;
namespace dds = harbour::dds;
using namespace std::chrono_literals;

namespace {

const std::string logger_exe = std::string(HARBOUR_BIN_DIR) + "/harbour-logger";
const std::string harbour_exe = std::string(HARBOUR_BIN_DIR) + "/harbour";

class logger_process : public harbour::test::collected_process {
public:
    explicit logger_process(std::vector<std::string> args)
        : collected_process({"logger", logger_exe, std::move(args), {}})
    {
    }
};

// Publishes like the plant and a commander would.
class publisher {
public:
    explicit publisher(int domain)
        : pp_(domain)
        , t_state_(pp_)
        , t_command_(pp_)
        , t_event_(pp_)
        , t_control_(pp_)
        , t_truth_(pp_, dds::truth_topic_name)
        , w_state_(pp_, t_state_, dds::qos::state_stream())
        , w_command_(pp_, t_command_, dds::qos::state_stream())
        , w_event_(pp_, t_event_, dds::qos::events())
        , w_control_(pp_, t_control_, dds::qos::latched())
        , w_truth_(pp_, t_truth_, dds::qos::state_stream())
    {
    }
    bool wait_for_logger(std::chrono::milliseconds timeout)
    {
        return w_state_.wait_for_readers(1, timeout) && w_command_.wait_for_readers(1, timeout)
            && w_event_.wait_for_readers(1, timeout) && w_control_.wait_for_readers(1, timeout)
            && w_truth_.wait_for_readers(1, timeout);
    }
    void start(const char* vessel, std::uint32_t run, double psi0, bool realtime = false)
    {
        harbour_msg_RunControl c{};
        dds::set_string(c.vessel_id, vessel);
        c.run_id = run;
        c.action = harbour_msg_ACTION_START;
        c.psi0 = psi0;
        c.dt = 0.1;
        c.substeps = 10;
        c.warp = 1;
        c.time_limit_s = 400;
        c.step_timeout_s = 2;
        c.mode = realtime ? harbour_msg_MODE_REALTIME : harbour_msg_MODE_LOCKSTEP;
        dds::set_string(c.commander, "test");
        w_control_.write(c);
    }
    void state(const char* vessel, std::uint32_t run, long long k)
    {
        harbour_msg_ShipState s{};
        dds::set_string(s.vessel_id, vessel);
        s.run_id = run;
        s.step = k;
        s.t = 0.1 * static_cast<double>(k);
        s.x = 1.0 * static_cast<double>(k);
        w_state_.write(s);
    }
    // A state as harbour-nav publishes it (source GNSS, a fix), or the plant's true state on the
    // truth topic (source simulation, no fix).
    void nav_state(const char* vessel, std::uint32_t run, long long k)
    {
        harbour_msg_ShipState s{};
        dds::set_string(s.vessel_id, vessel);
        s.run_id = run;
        s.step = k;
        s.t = 0.2 * static_cast<double>(k);
        s.x = 0.5 * static_cast<double>(k);
        s.source = harbour_msg_SOURCE_GNSS;
        s.valid = harbour_msg_STATE_VALID_POSE | harbour_msg_STATE_VALID_VELOCITY
            | harbour_msg_STATE_VALID_GEO;
        s.lat_deg = 59.9 + 1e-7 * static_cast<double>(k);
        s.lon_deg = 10.7;
        s.fix_quality = 4;
        s.measured_ns = 1'700'000'000'000'000'000 + k * 200'000'000;
        s.h_accuracy_m = 0.03;
        s.datum_lat_deg = 59.9;
        s.datum_lon_deg = 10.7;
        w_state_.write(s);
    }
    void truth(const char* vessel, std::uint32_t run, long long k)
    {
        harbour_msg_ShipState s{};
        dds::set_string(s.vessel_id, vessel);
        s.run_id = run;
        s.step = k;
        s.t = 0.1 * static_cast<double>(k);
        s.x = 0.25 * static_cast<double>(k);
        s.source = harbour_msg_SOURCE_SIMULATION;
        s.valid = harbour_msg_STATE_VALID_POSE | harbour_msg_STATE_VALID_VELOCITY;
        w_truth_.write(s);
    }
    void command(const char* vessel, std::uint32_t run, long long k)
    {
        harbour_msg_ShipCommand c{};
        dds::set_string(c.vessel_id, vessel);
        c.run_id = run;
        c.step = k;
        c.t = 0.1 * static_cast<double>(k);
        c.rpm = 600;
        c.source = harbour_msg_COMMANDER_MANUAL;
        w_command_.write(c);
    }
    void event(const char* vessel, std::uint32_t run, harbour_msg_EventKind kind, long long k,
        const char* origin = "test")
    {
        harbour_msg_RunEvent e{};
        dds::set_string(e.vessel_id, vessel);
        e.run_id = run;
        e.kind = kind;
        e.step = k;
        e.t = 0.1 * static_cast<double>(k);
        dds::set_string(e.origin, origin);
        dds::set_string(e.reason, "test end");
        w_event_.write(e);
    }
    // RunControl is one latched sample per vessel: the next START replaces one the logger has
    // not taken yet. Whoever drives runs starts the next only after the last one ended; so do we.
    void settle_control()
    {
        w_control_.wait_for_acks(5s);
        std::this_thread::sleep_for(100ms);
    }
    void flush()
    {
        w_state_.wait_for_acks(5s);
        w_command_.wait_for_acks(5s);
        w_event_.wait_for_acks(5s);
        w_truth_.wait_for_acks(5s);
    }

private:
    dds::participant pp_;
    dds::topic<harbour_msg_ShipState> t_state_;
    dds::topic<harbour_msg_ShipCommand> t_command_;
    dds::topic<harbour_msg_RunEvent> t_event_;
    dds::topic<harbour_msg_RunControl> t_control_;
    dds::topic<harbour_msg_ShipState> t_truth_;
    dds::writer<harbour_msg_ShipState> w_state_;
    dds::writer<harbour_msg_ShipCommand> w_command_;
    dds::writer<harbour_msg_RunEvent> w_event_;
    dds::writer<harbour_msg_RunControl> w_control_;
    dds::writer<harbour_msg_ShipState> w_truth_;
};

class logger_test : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir_ = fs::temp_directory_path()
            / ("harbour-logger-" + std::to_string(::getpid()) + "-"
                + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

TEST_F(logger_test, records_everything_reports_gaps_and_flushes_on_sigterm)
{
    const auto db = (dir_ / "log.db").string();
    // A batch interval of 1 min: only the terminal event and the shutdown can commit.
    logger_process logger({"--domain", "40", "--vessel", "boat1", "--db", db, "--batch-ms", "60000",
        "--log-level", "info"});
    publisher pub(40);
    ASSERT_TRUE(pub.wait_for_logger(15s)) << logger.output();

    pub.start("boat1", 7, 0.25);
    for (long long k : {0, 1, 2, 3, 6, 7, 8}) { // states 4 and 5 never sent
        pub.state("boat1", 7, k);
        pub.command("boat1", 7, k);
    }
    pub.event("boat1", 7, harbour_msg_EVENT_TIMEOUT, 8);
    pub.state("boat1", 9, 0); // run 9: no START; still logged under its run id
    pub.state("boat1", 0, 0); // no run: the session's live run
    pub.state("otherboat", 7, 9); // another vessel: left out (--vessel boat1)
    for (long long k = 0; k < 50; ++k) {
        pub.state("boat1", 9, k + 1); // after the terminal event of run 7: only SIGTERM commits
    }
    pub.flush();
    std::this_thread::sleep_for(200ms);

    logger.process().signal(SIGTERM);
    const auto st = logger.process().wait_for(10s);
    ASSERT_TRUE(st.has_value());
    EXPECT_TRUE(st->success()) << st->describe() << "\n" << logger.output();
    const auto out = logger.output();
    EXPECT_NE(out.find("run 7: gap in states: steps 4..5 missing (2 steps)"), std::string::npos)
        << out;
    EXPECT_NE(out.find("run 7: gap in commands: steps 4..5 missing"), std::string::npos) << out;

    const ls::reader log(db);
    EXPECT_EQ(log.integrity_check(), "ok");
    const auto r7 = log.run(7);
    ASSERT_TRUE(r7.has_value());
    EXPECT_EQ(r7->gaps, 4);
    EXPECT_EQ(r7->outcome.value_or(""), "TIMEOUT");
    EXPECT_EQ(r7->commander, "test");
    EXPECT_DOUBLE_EQ(r7->psi0, 0.25);
    EXPECT_EQ(r7->steps.value_or(-1), 8);
    EXPECT_EQ(log.steps(7).size(), 7u);
    EXPECT_EQ(log.steps(7).at(4).command->source, "MANUAL");
    const auto r9 = log.run(9);
    ASSERT_TRUE(r9.has_value());
    EXPECT_EQ(log.steps(9).size(), 51u); // committed at shutdown
    EXPECT_FALSE(r9->outcome.has_value());
    ASSERT_EQ(log.runs().size(), 3u); // nothing for the other vessel
    const auto live = log.runs().back();
    EXPECT_TRUE(ls::is_live_run_id(live.run_id));
    EXPECT_EQ(live.mode, "live");
    EXPECT_EQ(live.outcome.value_or(""), "STOPPED");
    EXPECT_EQ(log.steps("boat1", live.run_id).size(), 1u);
}

// A logger that falls behind gets a run's last samples well after its terminal event: late, not
// lost. Each sample of an ended run starts its patience (2 s) again, so a run whose samples keep
// coming for 3 s after its end is judged complete, not incomplete at 2 s.
TEST_F(logger_test, samples_still_coming_after_the_end_keep_the_run_undecided)
{
    const auto db = (dir_ / "log.db").string();
    logger_process logger({"--domain", "41", "--vessel", "boat1", "--db", db});
    publisher pub(41);
    ASSERT_TRUE(pub.wait_for_logger(15s)) << logger.output();
    pub.start("boat1", 3, 0.0);
    pub.settle_control();
    for (long long k = 0; k < 4; ++k) {
        pub.state("boat1", 3, k);
        pub.command("boat1", 3, k);
    }
    pub.event("boat1", 3, harbour_msg_EVENT_TIMEOUT, 8, "plant");
    for (long long k = 4; k <= 8; ++k) {
        std::this_thread::sleep_for(750ms); // the last at 3.75 s, well past the patience
        pub.state("boat1", 3, k);
        if (k < 8) {
            pub.command("boat1", 3, k);
        }
    }
    pub.flush();
    std::this_thread::sleep_for(300ms);
    logger.process().signal(SIGTERM);
    const auto st = logger.process().wait_for(10s);
    ASSERT_TRUE(st.has_value());
    EXPECT_TRUE(st->success()) << st->describe();
    const ls::reader log(db);
    const auto r = log.run(3);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(log.steps(3).size(), 9u);
    EXPECT_TRUE(r->complete.value_or(false)) << logger.output();
    EXPECT_EQ(logger.output().find("INCOMPLETE"), std::string::npos) << logger.output();
}

TEST_F(logger_test, live_feeds_truth_and_real_time_runs_fed_by_the_nav_are_logged_and_judged)
{
    const auto db = (dir_ / "log.db").string();
    // Commits come from terminal events, verdicts and the shutdown only.
    logger_process logger(
        {"--domain", "42", "--db", db, "--batch-ms", "60000", "--log-level", "info"});
    publisher pub(42);
    ASSERT_TRUE(pub.wait_for_logger(15s)) << logger.output();

    // harbour-nav on a boat with nobody driving runs: run_id 0, its own counter from 1000, one
    // state published twice (a repeated step is still a sample).
    constexpr int live_states = 300;
    for (long long k = 0; k < live_states; ++k) {
        pub.nav_state("boat1", 0, k == 10 ? 1009 : 1000 + k);
    }
    // Run 5, real time, states from the nav (0..59 at its rate); the pilot answers a few; the
    // plant feeds the simulated receiver and publishes its truth (its own steps 0..120), and
    // ends the run TIMEOUT at its step 120, unrelated to the nav's counter.
    pub.start("boat1", 5, 0.5, true);
    pub.settle_control();
    for (long long k = 0; k <= 120; ++k) {
        pub.truth("boat1", 5, k);
        if (k % 2 == 0) {
            pub.nav_state("boat1", 5, k / 2);
        }
        if (k % 20 == 0) {
            pub.command("boat1", 5, k / 2);
        }
    }
    pub.event("boat1", 5, harbour_msg_EVENT_TIMEOUT, 120, "plant");
    // Run 6, real time, the nav's states with a hole (12 lost), docked by the pilot at the
    // nav's step 20: incomplete, and the verdict says which state.
    pub.start("boat1", 6, 0.0, true);
    pub.settle_control();
    for (long long k = 0; k <= 21; ++k) {
        if (k != 12) {
            pub.nav_state("boat1", 6, k);
        }
    }
    pub.command("boat1", 6, 20);
    pub.event("boat1", 6, harbour_msg_EVENT_DOCKED, 20, "pilot");
    // Run 7, real time, the plant's own states (no truth topic): docked by the pilot at 8.
    pub.start("boat1", 7, 0.0, true);
    pub.settle_control();
    for (long long k = 0; k <= 9; ++k) {
        pub.state("boat1", 7, k);
    }
    pub.command("boat1", 7, 4);
    pub.command("boat1", 7, 8);
    pub.event("boat1", 7, harbour_msg_EVENT_DOCKED, 8, "pilot");
    pub.flush();
    std::this_thread::sleep_for(300ms);

    logger.process().signal(SIGTERM);
    const auto st = logger.process().wait_for(10s);
    ASSERT_TRUE(st.has_value());
    EXPECT_TRUE(st->success()) << st->describe() << "\n" << logger.output();

    const auto res = harbour::test::run_argv(
        harbour_exe, {"runs", "--db", db, "--json"}, dir_ / "runs.out", dir_ / "runs.err");
    ASSERT_EQ(res.status, 0) << res.err;
    const auto runs = nlohmann::json::parse(res.out);
    auto find = [&](const std::string& vessel, auto pred) -> nlohmann::json {
        for (const auto& r : runs) {
            if (r["vessel_id"] == vessel && pred(r["run_id"].get<std::int64_t>())) {
                return r;
            }
        }
        return nullptr;
    };
    auto id_is = [](std::int64_t want) { return [want](std::int64_t id) { return id == want; }; };
    ASSERT_EQ(runs.size(), 5u) << res.out;

    const auto live = find("boat1", [](std::int64_t id) { return ls::is_live_run_id(id); });
    ASSERT_FALSE(live.is_null()) << res.out;
    EXPECT_EQ(live["source"], "gnss");
    EXPECT_EQ(live["mode"], "live");
    EXPECT_EQ(live["outcome"], "STOPPED");
    EXPECT_EQ(live["reason"], "logger stopped");
    EXPECT_EQ(live["steps"], live_states - 1); // every sample, numbered by arrival
    EXPECT_EQ(live["gaps"], 0);
    EXPECT_EQ(live["complete"], true);

    const auto r5 = find("boat1", id_is(5));
    ASSERT_FALSE(r5.is_null());
    EXPECT_EQ(r5["source"], "gnss");
    EXPECT_EQ(r5["mode"], "realtime");
    EXPECT_EQ(r5["outcome"], "TIMEOUT");
    EXPECT_EQ(r5["steps"], 60);
    EXPECT_EQ(r5["complete"], true) << r5.dump();
    const auto t5 = find("boat1.truth", id_is(5));
    ASSERT_FALSE(t5.is_null()) << res.out;
    EXPECT_EQ(t5["source"], "simulation");
    EXPECT_EQ(t5["outcome"], "TIMEOUT"); // its feed's run's
    EXPECT_EQ(t5["steps"], 120);
    EXPECT_EQ(t5["complete"], true) << t5.dump();
    EXPECT_DOUBLE_EQ(t5["initial"]["psi_deg"].get<double>(), 0.5 * 180.0 / std::numbers::pi);

    const auto r6 = find("boat1", id_is(6));
    ASSERT_FALSE(r6.is_null());
    EXPECT_EQ(r6["complete"], false);
    EXPECT_EQ(r6["complete_detail"], "states 12 missing (of 0..21)");
    const auto r7 = find("boat1", id_is(7));
    ASSERT_FALSE(r7.is_null());
    EXPECT_EQ(r7["source"], "simulation");
    EXPECT_EQ(r7["complete"], true) << r7.dump();

    // The database holds what was sent, to the sample; the truth and the feed export apart.
    const ls::reader log(db);
    EXPECT_EQ(log.integrity_check(), "ok");
    const auto live_steps = log.steps("boat1", live["run_id"].get<std::int64_t>());
    ASSERT_EQ(live_steps.size(), static_cast<std::size_t>(live_states));
    ASSERT_TRUE(live_steps[299].nav.has_value());
    EXPECT_DOUBLE_EQ(live_steps[299].nav->lat_deg.value_or(0), 59.9 + 1e-7 * 1299);
    EXPECT_EQ(live_steps[299].nav->fix_quality.value_or(0), 4);
    EXPECT_EQ(live_steps[299].nav->valid, 7);
    EXPECT_EQ(log.steps("boat1.truth", 5).size(), 121u);
    EXPECT_EQ(log.steps("boat1", 5).size(), 61u);
    const auto csv = harbour::test::run_argv(harbour_exe,
        {"export", "--db", db, "--run", "5", "--vessel", "boat1", "--csv", "-"}, dir_ / "csv.out",
        dir_ / "csv.err");
    ASSERT_EQ(csv.status, 0) << csv.err;
    const auto rows = harbour::test::lines(csv.out);
    ASSERT_EQ(rows.size(), 62u);
    EXPECT_EQ(rows[0],
        "t,x,y,psi_deg,u,v,r_deg_s,rudder_deg,rpm,valid,lat_deg,lon_deg,fix_quality,h_accuracy_m,"
        "measured_ns");
    EXPECT_EQ(rows[2].substr(rows[2].find(",7,")),
        ",7,59.900000100,10.700000000,4,0.030,1700000000200000000");
    const auto truth_csv = harbour::test::run_argv(harbour_exe,
        {"export", "--db", db, "--run", "5", "--vessel", "boat1.truth", "--csv", "-"},
        dir_ / "tcsv.out", dir_ / "tcsv.err");
    ASSERT_EQ(truth_csv.status, 0) << truth_csv.err;
    const auto truth_rows = harbour::test::lines(truth_csv.out);
    ASSERT_EQ(truth_rows.size(), 122u);
    EXPECT_EQ(truth_rows[0], "t,x,y,psi_deg,u,v,r_deg_s,rudder_deg,rpm"); // no fix: old columns
    EXPECT_EQ(truth_rows[121].substr(0, 19), "12.000,30.000000,0.");

    const auto out = logger.output();
    EXPECT_NE(out.find("300 live states"), std::string::npos) << out;
    EXPECT_NE(out.find("121 truth states"), std::string::npos) << out;
}

TEST_F(logger_test, bad_flags_and_files_are_one_line_and_exit_2)
{
    const auto junk = (dir_ / "junk.db").string();
    {
        std::ofstream f(junk);
        f << std::string(8192, '#');
    }
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"--bogus"},
             {"--domain", "41"},
             {"--domain", "500", "--db", (dir_ / "x.db").string()},
             {"--domain", "41", "--db", junk},
             {"--domain", "41", "--db", (dir_ / "x.db").string(), "--log-level", "loud"},
         }) {
        logger_process p(args);
        const auto st = p.process().wait_for(10s);
        ASSERT_TRUE(st.has_value());
        const auto out = p.output();
        EXPECT_EQ(st->code, 2) << out;
        EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    }
    logger_process help({"--help"});
    ASSERT_TRUE(help.process().wait().success());
    EXPECT_NE(help.output().find("--db"), std::string::npos);
}

} // namespace
