// launch: children print through the prefix sink, get their environment, are stopped with
// SIGTERM then SIGKILL, and are reaped on every path out of a scope, exceptions included.

#include "harbour/common/error.hpp"
#include "harbour/launch/launch_file.hpp"
#include "harbour/launch/process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <mutex>
#include <sched.h>
#include <stdexcept>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace hl = harbour::launch;
using namespace std::chrono_literals;

namespace {

struct captured {
    std::mutex m;
    std::vector<std::string> lines; // "name|out|text" or "name|err|text"
    hl::line_sink sink()
    {
        return [this](const std::string& name, bool err, const std::string& line) {
            std::lock_guard lock(m);
            lines.push_back(name + (err ? "|err|" : "|out|") + line);
        };
    }
};

hl::process_spec sh(const std::string& name, const std::string& script)
{
    return hl::process_spec{name, "/bin/sh", {"-c", script}, {}};
}

// True while `pid` names a process (a zombie counts: it has not been reaped).
bool pid_exists(pid_t pid)
{
    return ::kill(pid, 0) == 0 || errno != ESRCH;
}

TEST(process, output_lines_are_prefixed_by_stream_and_the_exit_status_is_kept)
{
    captured c;
    {
        hl::process p(sh("talker", "echo one; echo two >&2; printf 'tail'; exit 3"), c.sink());
        const auto st = p.wait();
        EXPECT_TRUE(st.exited);
        EXPECT_EQ(st.code, 3);
        EXPECT_EQ(st.describe(), "exit 3");
    } // the destructor joins the reader: every line is in by now
    std::lock_guard lock(c.m);
    EXPECT_NE(std::find(c.lines.begin(), c.lines.end(), "talker|out|one"), c.lines.end());
    EXPECT_NE(std::find(c.lines.begin(), c.lines.end(), "talker|err|two"), c.lines.end());
    EXPECT_NE(std::find(c.lines.begin(), c.lines.end(), "talker|out|tail"), c.lines.end());
}

TEST(process, every_line_is_in_the_sink_when_wait_returns)
{
    captured c;
    hl::process p(
        sh("burst", "i=0; while [ $i -lt 500 ]; do echo line$i; i=$((i+1)); done"), c.sink());
    ASSERT_TRUE(p.wait().success());
    std::lock_guard lock(c.m); // still in scope: no destructor has joined anything yet
    ASSERT_EQ(c.lines.size(), 500u);
    EXPECT_EQ(c.lines.back(), "burst|out|line499");
}

TEST(process, environment_additions_reach_the_child_and_override)
{
    ::setenv("HARBOUR_LAUNCH_TEST_A", "parent", 1);
    captured c;
    {
        auto spec = sh("env", "echo \"$HARBOUR_LAUNCH_TEST_A/$HARBOUR_LAUNCH_TEST_B/$HOME\"");
        spec.env = {{"HARBOUR_LAUNCH_TEST_A", "child"}, {"HARBOUR_LAUNCH_TEST_B", "b"}};
        hl::process p(spec, c.sink());
        EXPECT_TRUE(p.wait().success());
    }
    const char* home = std::getenv("HOME");
    ASSERT_EQ(c.lines.size(), 1u);
    EXPECT_EQ(c.lines[0], std::string("env|out|child/b/") + (home ? home : ""));
}

TEST(process, nice_lowers_the_childs_priority_and_is_checked)
{
    errno = 0;
    const int ours = ::getpriority(PRIO_PROCESS, 0);
    ASSERT_EQ(errno, 0);
    captured c;
    {
        auto spec = sh("nice", "nice");
        spec.nice = 7;
        hl::process p(spec, c.sink());
        EXPECT_TRUE(p.wait().success());
    }
    ASSERT_EQ(c.lines.size(), 1u);
    // The kernel caps nice at 19.
    EXPECT_EQ(c.lines[0], "nice|out|" + std::to_string(std::min(ours + 7, 19)));
    auto bad = sh("bad", "true");
    bad.nice = 20;
    EXPECT_THROW(hl::process(bad, c.sink()), hl::launch_error);
    bad.nice = -1;
    EXPECT_THROW(hl::process(bad, c.sink()), hl::launch_error);
}

TEST(process, cpus_pin_the_child)
{
    cpu_set_t ours;
    ASSERT_EQ(::sched_getaffinity(0, sizeof ours, &ours), 0);
    int last = -1;
    for (int c = 0; c < CPU_SETSIZE; ++c) {
        if (CPU_ISSET(c, &ours)) {
            last = c;
        }
    }
    ASSERT_GE(last, 0);
    captured c;
    {
        // Cpus_allowed_list of the child itself, as the kernel reports it.
        auto spec = sh("cpus", "grep Cpus_allowed_list /proc/self/status | cut -f2");
        spec.cpus = {last};
        hl::process p(spec, c.sink());
        EXPECT_TRUE(p.wait().success());
    }
    ASSERT_EQ(c.lines.size(), 1u);
    EXPECT_EQ(c.lines[0], "cpus|out|" + std::to_string(last));
    auto bad = sh("bad", "true");
    bad.cpus = {-1};
    EXPECT_THROW(hl::process(bad, c.sink()), hl::launch_error);
}

TEST(process, a_missing_executable_fails_at_start)
{
    try {
        hl::process p({"ghost", "/nonexistent/harbour-ghost", {}, {}});
        FAIL() << "started a missing binary";
    } catch (const hl::launch_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("ghost"), std::string::npos) << what;
        EXPECT_NE(what.find("No such file"), std::string::npos) << what;
    }
}

TEST(process, stop_sends_sigterm_first)
{
    hl::process p(sh("sleeper", "exec sleep 30"), nullptr);
    ASSERT_TRUE(p.running());
    const auto t0 = std::chrono::steady_clock::now();
    const auto st = p.stop(5s);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
    EXPECT_FALSE(st.exited);
    EXPECT_EQ(st.signal, SIGTERM);
    EXPECT_FALSE(p.running());
    EXPECT_FALSE(pid_exists(p.pid())); // reaped, not a zombie
}

TEST(process, stop_escalates_to_sigkill_after_the_grace_period)
{
    // exec keeps the ignored SIGTERM disposition: only SIGKILL ends this one.
    hl::process p(sh("stubborn", "trap '' TERM; exec sleep 30"), nullptr);
    std::this_thread::sleep_for(100ms); // let the shell install the trap
    const auto t0 = std::chrono::steady_clock::now();
    const auto st = p.stop(300ms);
    const auto took = std::chrono::steady_clock::now() - t0;
    EXPECT_EQ(st.signal, SIGKILL) << st.describe();
    EXPECT_GE(took, 290ms);
    EXPECT_LT(took, 3s);
    EXPECT_FALSE(pid_exists(p.pid()));
}

TEST(process, a_child_is_reaped_when_the_scope_throws)
{
    pid_t pid = -1;
    try {
        hl::process p(sh("doomed", "exec sleep 30"), nullptr);
        pid = p.pid();
        ASSERT_TRUE(pid_exists(pid));
        throw std::runtime_error("test failure in the middle of a scenario");
    } catch (const std::runtime_error&) {
    }
    ASSERT_GT(pid, 0);
    EXPECT_FALSE(pid_exists(pid)); // gone and reaped by the destructor
}

TEST(process, a_group_stops_every_child_even_when_one_already_died)
{
    std::vector<pid_t> pids;
    try {
        hl::process_group g;
        pids.push_back(g.start(sh("a", "exec sleep 30"), nullptr).pid());
        pids.push_back(g.start(sh("b", "exit 0"), nullptr).pid());
        pids.push_back(g.start(sh("c", "trap '' TERM; exec sleep 30"), nullptr).pid());
        g.children()[1]->wait();
        EXPECT_EQ(g.first_exited(), g.children()[1].get());
        throw std::logic_error("leave the scope abnormally");
    } catch (const std::logic_error&) {
    }
    for (pid_t pid : pids) {
        EXPECT_FALSE(pid_exists(pid)) << pid;
    }
}

TEST(process, a_grandchild_holding_the_pipe_does_not_hang_the_destructor)
{
    const auto t0 = std::chrono::steady_clock::now();
    {
        // The shell exits at once; its background sleep keeps the output pipe open.
        hl::process p(sh("parent", "sleep 3 & echo started"), nullptr);
        p.wait();
    }
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
}

TEST(process, resolve_prefers_siblings_then_path)
{
    EXPECT_EQ(hl::resolve_executable("sh", "/bin"), "/bin/sh");
    EXPECT_EQ(hl::resolve_executable("sh", "/nonexistent"), "sh");
    EXPECT_EQ(hl::resolve_executable("./x", "/bin"), "./x");
}

TEST(launch_file, processes_args_and_env_are_read_and_expanded)
{
    ::setenv("HARBOUR_LAUNCH_TEST_DB", "/tmp/x.db", 1);
    const auto lf = hl::parse_launch_file(R"(
[env]
COMMON = "c"

[[process]]
name = "logger"
executable = "sh"
args = ["--db", "${env:HARBOUR_LAUNCH_TEST_DB}", "--bin", "${bin}"]

[[process]]
name = "plant"
executable = "/usr/bin/env"
env = { ONLY_PLANT = "p" }
nice = 5
cpus = [0, 1]
)",
        "t.toml", "/bin");
    ASSERT_EQ(lf.processes.size(), 2u);
    const auto& a = lf.processes[0];
    EXPECT_EQ(a.name, "logger");
    EXPECT_EQ(a.executable, "/bin/sh"); // a sibling of the launcher
    EXPECT_EQ(a.args, (std::vector<std::string>{"--db", "/tmp/x.db", "--bin", "/bin"}));
    ASSERT_EQ(a.env.size(), 1u);
    EXPECT_EQ(a.env[0].first, "COMMON");
    const auto& b = lf.processes[1];
    EXPECT_EQ(b.executable, "/usr/bin/env");
    ASSERT_EQ(b.env.size(), 2u);
    EXPECT_EQ(b.env[1].first, "ONLY_PLANT");
    EXPECT_EQ(a.nice, 0);
    EXPECT_EQ(b.nice, 5);
    EXPECT_TRUE(a.cpus.empty());
    EXPECT_EQ(b.cpus, (std::vector<int>{0, 1}));
}

void expect_config_error(const std::string& text, const std::string& needle)
{
    try {
        (void)hl::parse_launch_file(text, "bad.toml", "/bin");
        ADD_FAILURE() << "accepted: " << text;
    } catch (const harbour::common::config_error& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        EXPECT_EQ(e.file(), "bad.toml");
    }
}

TEST(launch_file, mistakes_name_the_line_and_key)
{
    expect_config_error("[[process]]\nname = \"a\"\nexecutable = \"sh\"\nargz = []\n",
        "bad.toml:4: process[0].argz: unknown key");
    expect_config_error("[[process]]\nname = \"a\"\n", "process[0].executable: missing");
    expect_config_error(
        "[[process]]\nname = \"a\"\nexecutable = \"sh\"\nargs = [1]\n", "array of strings");
    expect_config_error("[[process]]\nname=\"a\"\nexecutable=\"sh\"\n[[process]]\nname=\"a\"\n"
                        "executable=\"sh\"\n",
        "duplicate process name 'a'");
    expect_config_error(
        "[[process]]\nname=\"a\"\nexecutable=\"${nope}\"\n", "unknown variable ${nope}");
    expect_config_error(
        "[env]\nX = 1\n[[process]]\nname=\"a\"\nexecutable=\"sh\"\n", "env.X: must be a string");
    expect_config_error("title = \"x\"\n", "bad.toml:1: title: unknown key");
    expect_config_error("[env]\n", "no [[process]]");
    expect_config_error("[[process]]\nname = \"a\"\nexecutable = \"sh\"\nnice = 25\n",
        "bad.toml:4: process[0].nice: must be an integer in 0..19");
    expect_config_error("[[process]]\nname = \"a\"\nexecutable = \"sh\"\ncpus = [\"0\"]\n",
        "bad.toml:4: process[0].cpus: must be an array of CPU numbers");
    expect_config_error("[[process]\n", "bad.toml:1");
}

} // namespace
