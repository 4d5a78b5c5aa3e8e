// harbour-logger as a process (domains 40–41): what a publisher sends is in the database after
// SIGTERM (exit 0, even with a batch interval far longer than the test), a hole in a run's steps
// is reported as a warning and counted in runs.gaps, samples of other vessels or of no run are
// left out, and bad flags are one line with exit status 2.

#include "harbour/dds/dds.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/logstore/reader.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <mutex>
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

class logger_process {
public:
    explicit logger_process(std::vector<std::string> args)
        : proc_({"logger", logger_exe, std::move(args), {}},
            [this](const std::string&, bool, const std::string& line) {
                std::lock_guard lock(m_);
                out_ += line + "\n";
            })
    {
    }
    hl::process& proc() { return proc_; }
    std::string output()
    {
        std::lock_guard lock(m_);
        return out_;
    }

private:
    std::mutex m_;
    std::string out_;
    hl::process proc_;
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
        , w_state_(pp_, t_state_, dds::qos::state_stream())
        , w_command_(pp_, t_command_, dds::qos::state_stream())
        , w_event_(pp_, t_event_, dds::qos::events())
        , w_control_(pp_, t_control_, dds::qos::latched())
    {
    }
    bool wait_for_logger(std::chrono::milliseconds timeout)
    {
        return w_state_.wait_for_readers(1, timeout) && w_command_.wait_for_readers(1, timeout)
            && w_event_.wait_for_readers(1, timeout) && w_control_.wait_for_readers(1, timeout);
    }
    void start(const char* vessel, std::uint32_t run, double psi0)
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
    void event(const char* vessel, std::uint32_t run, harbour_msg_EventKind kind, long long k)
    {
        harbour_msg_RunEvent e{};
        dds::set_string(e.vessel_id, vessel);
        e.run_id = run;
        e.kind = kind;
        e.step = k;
        e.t = 0.1 * static_cast<double>(k);
        dds::set_string(e.origin, "test");
        dds::set_string(e.reason, "test end");
        w_event_.write(e);
    }
    void flush()
    {
        w_state_.wait_for_acks(5s);
        w_command_.wait_for_acks(5s);
        w_event_.wait_for_acks(5s);
    }

private:
    dds::participant pp_;
    dds::topic<harbour_msg_ShipState> t_state_;
    dds::topic<harbour_msg_ShipCommand> t_command_;
    dds::topic<harbour_msg_RunEvent> t_event_;
    dds::topic<harbour_msg_RunControl> t_control_;
    dds::writer<harbour_msg_ShipState> w_state_;
    dds::writer<harbour_msg_ShipCommand> w_command_;
    dds::writer<harbour_msg_RunEvent> w_event_;
    dds::writer<harbour_msg_RunControl> w_control_;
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
    logger_process logger({"--domain", "40", "--vessel", "boat1", "--db", db, "--batch-ms",
        "60000", "--log-level", "info"});
    publisher pub(40);
    ASSERT_TRUE(pub.wait_for_logger(15s)) << logger.output();

    pub.start("boat1", 7, 0.25);
    for (long long k : {0, 1, 2, 3, 6, 7, 8}) { // states 4 and 5 never sent
        pub.state("boat1", 7, k);
        pub.command("boat1", 7, k);
    }
    pub.event("boat1", 7, harbour_msg_EVENT_TIMEOUT, 8);
    pub.state("boat1", 9, 0); // run 9: no START; still logged under its run id
    pub.state("boat1", 0, 0); // no run: left out
    pub.state("otherboat", 7, 9); // another vessel: left out (--vessel boat1)
    for (long long k = 0; k < 50; ++k) {
        pub.state("boat1", 9, k + 1); // after the terminal event of run 7: only SIGTERM commits
    }
    pub.flush();
    std::this_thread::sleep_for(200ms);

    logger.proc().signal(SIGTERM);
    const auto st = logger.proc().wait_for(10s);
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
    EXPECT_EQ(log.runs().size(), 2u); // nothing for run 0 or the other vessel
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
        const auto st = p.proc().wait_for(10s);
        ASSERT_TRUE(st.has_value());
        const auto out = p.output();
        EXPECT_EQ(st->code, 2) << out;
        EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    }
    logger_process help({"--help"});
    ASSERT_TRUE(help.proc().wait().success());
    EXPECT_NE(help.output().find("--db"), std::string::npos);
}

} // namespace
