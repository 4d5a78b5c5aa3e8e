// `harbour up FILE` as a user runs it: children start with "[name] " prefixed output, Ctrl-C
// (SIGINT) stops them all and exits 0, a child that dies stops the others and exits 1, and a
// broken launch file is one line with exit status 2. The children are shells (no DDS).

#include "harbour/launch/process.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
namespace hl = harbour::launch;
using namespace std::chrono_literals;

namespace {

class up_test : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir_ = fs::temp_directory_path()
            / ("harbour-up-" + std::to_string(::getpid()) + "-"
                + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string write(const std::string& name, const std::string& text)
    {
        const auto p = (dir_ / name).string();
        std::ofstream(p) << text;
        return p;
    }
    // Starts `harbour up FILE [EXTRA...]`, collecting its (already prefixed) output.
    std::unique_ptr<hl::process> up(const std::string& file, std::vector<std::string> extra = {})
    {
        std::vector<std::string> args{"up", file};
        args.insert(args.end(), extra.begin(), extra.end());
        return std::make_unique<hl::process>(
            hl::process_spec{"up", std::string(HARBOUR_BIN_DIR) + "/harbour", args, {}},
            [this](const std::string&, bool, const std::string& line) {
                std::lock_guard lock(m_);
                out_ += line + "\n";
            });
    }
    std::string output()
    {
        std::lock_guard lock(m_);
        return out_;
    }
    bool wait_output(const std::string& needle, std::chrono::milliseconds timeout)
    {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        while (output().find(needle) == std::string::npos) {
            if (std::chrono::steady_clock::now() >= deadline) {
                return false;
            }
            std::this_thread::sleep_for(5ms);
        }
        return true;
    }
    std::vector<pid_t> child_pids()
    {
        std::vector<pid_t> pids;
        const std::string out = output();
        const std::regex re("started [a-z]+ \\(pid ([0-9]+)\\)");
        for (auto it = std::sregex_iterator(out.begin(), out.end(), re);
             it != std::sregex_iterator(); ++it) {
            pids.push_back(static_cast<pid_t>(std::stol((*it)[1].str())));
        }
        return pids;
    }

    fs::path dir_;
    std::mutex m_;
    std::string out_;
};

bool gone(pid_t pid)
{
    return ::kill(pid, 0) != 0 && errno == ESRCH;
}

TEST_F(up_test, sigint_stops_every_child_and_exits_0)
{
    const auto file = write("two.toml", R"(
[env]
HARBOUR_UP_GREETING = "hello"

[[process]]
name = "alpha"
executable = "/bin/sh"
args = ["-c", "echo \"$HARBOUR_UP_GREETING from alpha\"; exec sleep 60"]

[[process]]
name = "beta"
executable = "/bin/sh"
args = ["-c", "trap 'echo beta stopping; exit 0' TERM; echo ready; while :; do sleep 0.05; done"]
)");
    auto p = up(file);
    ASSERT_TRUE(wait_output("[alpha] hello from alpha", 10s)) << output();
    ASSERT_TRUE(wait_output("[beta] ready", 10s)) << output();
    // up's own line can come after the child's first one (two pipes, no common order).
    ASSERT_TRUE(wait_output("[up] started beta", 10s)) << output();
    const auto pids = child_pids();
    ASSERT_EQ(pids.size(), 2u) << output();
    p->signal(SIGINT);
    const auto st = p->wait_for(10s);
    ASSERT_TRUE(st.has_value()) << output();
    EXPECT_TRUE(st->success()) << st->describe() << "\n" << output();
    EXPECT_NE(output().find("[beta] beta stopping"), std::string::npos) << output();
    EXPECT_NE(output().find("[up] beta: exit 0"), std::string::npos) << output();
    for (pid_t pid : pids) {
        EXPECT_TRUE(gone(pid)) << pid;
    }
}

TEST_F(up_test, a_child_that_dies_stops_the_others_and_exits_1)
{
    const auto file = write("crash.toml", R"(
[[process]]
name = "steady"
executable = "/bin/sh"
args = ["-c", "exec sleep 60"]

[[process]]
name = "crasher"
executable = "/bin/sh"
args = ["-c", "sleep 0.3; echo bye >&2; exit 3"]
)");
    auto p = up(file);
    const auto st = p->wait_for(20s);
    ASSERT_TRUE(st.has_value()) << output();
    EXPECT_EQ(st->code, 1) << output();
    EXPECT_NE(output().find("[crasher] bye"), std::string::npos) << output();
    EXPECT_NE(output().find("crasher exited (exit 3)"), std::string::npos) << output();
    for (pid_t pid : child_pids()) {
        EXPECT_TRUE(gone(pid)) << pid;
    }
}

TEST_F(up_test, a_broken_launch_file_is_one_line_and_exit_2)
{
    const auto file = write("bad.toml", "[[process]]\nname = \"x\"\nexecutabel = \"sh\"\n");
    auto p = up(file);
    const auto st = p->wait_for(10s);
    ASSERT_TRUE(st.has_value());
    EXPECT_EQ(st->code, 2) << output();
    EXPECT_NE(output().find("bad.toml:3: process[0].executabel: unknown key"), std::string::npos)
        << output();
    auto missing = up((dir_ / "nope.toml").string());
    const auto st2 = missing->wait_for(10s);
    ASSERT_TRUE(st2.has_value());
    EXPECT_EQ(st2->code, 2) << output();
}

TEST_F(up_test, the_shipped_calm_launch_file_loads)
{
    auto p = up(std::string(HARBOUR_SOURCE_DIR) + "/deploy/launch/calm.toml", {"--print"});
    ASSERT_TRUE(p->wait().success()) << output();
    const auto out = output();
    for (const char* name : {"[logger]", "[plant]", "[pilot]"}) {
        EXPECT_NE(out.find(name), std::string::npos) << out;
    }
    EXPECT_NE(out.find("CYCLONEDDS_URI=file:///"), std::string::npos) << out;
    EXPECT_NE(out.find("cyclonedds-loopback.xml"), std::string::npos) << out;
}

TEST_F(up_test, the_shipped_waves_launch_file_loads_with_a_niced_logger)
{
    auto p = up(std::string(HARBOUR_SOURCE_DIR) + "/deploy/launch/waves.toml", {"--print"});
    ASSERT_TRUE(p->wait().success()) << output();
    const auto out = output();
    for (const char* name : {"[plant]", "[pilot]", "[wave]", "[logger]"}) {
        EXPECT_NE(out.find(name), std::string::npos) << out;
    }
    EXPECT_NE(out.find("--min-state-readers 3"), std::string::npos) << out;
    // The logger line carries its priority; the others run at ours.
    const auto logger = out.find("[logger]");
    ASSERT_NE(logger, std::string::npos);
    const auto line = out.substr(logger, out.find('\n', logger) - logger);
    EXPECT_NE(line.find("nice -n 10 "), std::string::npos) << line;
    EXPECT_EQ(out.find("nice -n"), logger + line.find("nice -n")) << out;
}

TEST_F(up_test, the_shipped_gnss_and_hil_launch_files_load)
{
    auto g = up(std::string(HARBOUR_SOURCE_DIR) + "/deploy/launch/gnss.toml", {"--print"});
    ASSERT_TRUE(g->wait().success()) << output();
    auto out = output();
    for (const char* name : {"[logger]", "[nav]", "[controller]"}) {
        EXPECT_NE(out.find(name), std::string::npos) << out;
    }
    EXPECT_EQ(out.find("[plant]"), std::string::npos) << "no plant on a boat: " << out;
    EXPECT_NE(out.find("--nmea udp://:10110"), std::string::npos) << out;
    EXPECT_NE(out.find("harbours/example.toml"), std::string::npos) << out;
    auto h = up(std::string(HARBOUR_SOURCE_DIR) + "/deploy/launch/hil.toml", {"--print"});
    ASSERT_TRUE(h->wait().success()) << output();
    out = output();
    for (const char* name : {"[plant]", "[nav]", "[controller]", "[logger]"}) {
        EXPECT_NE(out.find(name), std::string::npos) << out;
    }
    EXPECT_NE(out.find("--nmea-out tcp://127.0.0.1:10111"), std::string::npos) << out;
    EXPECT_NE(out.find("--nmea tcp://127.0.0.1:10111"), std::string::npos) << out;
}

TEST_F(up_test, the_shipped_dashboard_launch_file_loads)
{
    auto p = up(std::string(HARBOUR_SOURCE_DIR) + "/deploy/launch/dashboard.toml", {"--print"});
    ASSERT_TRUE(p->wait().success()) << output();
    const auto out = output();
    for (const char* name : {"[logger]", "[plant]", "[controller]", "[pilot]", "[dashboard]"}) {
        EXPECT_NE(out.find(name), std::string::npos) << out;
    }
    // Both commanders in shadow: only the dashboard commands the plant.
    const auto shadows = [&] {
        std::size_t n = 0;
        for (auto at = out.find("--shadow"); at != std::string::npos;
             at = out.find("--shadow", at + 1)) {
            ++n;
        }
        return n;
    }();
    EXPECT_EQ(shadows, 2u) << out;
    EXPECT_NE(out.find("--http 127.0.0.1:8080"), std::string::npos) << out;
}

// The two-host pair: the boat has no plant and no dashboard, the shore no commander; both take
// their DDS configuration from the shipped two-host file.
TEST_F(up_test, the_shipped_boat_and_shore_launch_files_load)
{
    auto b = up(std::string(HARBOUR_SOURCE_DIR) + "/deploy/launch/boat.toml", {"--print"});
    ASSERT_TRUE(b->wait().success()) << output();
    auto out = output();
    for (const char* name : {"[logger]", "[nav]", "[controller]"}) {
        EXPECT_NE(out.find(name), std::string::npos) << out;
    }
    EXPECT_EQ(out.find("[plant]"), std::string::npos) << out;
    EXPECT_EQ(out.find("[dashboard]"), std::string::npos) << out;
    EXPECT_NE(out.find("dds/two-host.xml"), std::string::npos) << out;
    const auto boat_part = out.size();
    auto s = up(std::string(HARBOUR_SOURCE_DIR) + "/deploy/launch/shore.toml", {"--print"});
    ASSERT_TRUE(s->wait().success()) << output();
    out = output().substr(boat_part);
    for (const char* name : {"[logger]", "[dashboard]"}) {
        EXPECT_NE(out.find(name), std::string::npos) << out;
    }
    EXPECT_EQ(out.find("[controller]"), std::string::npos) << out;
    EXPECT_EQ(out.find("[nav]"), std::string::npos) << out;
    EXPECT_NE(out.find("dds/two-host.xml"), std::string::npos) << out;
}

} // namespace
