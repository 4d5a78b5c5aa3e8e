// launch: children print through the prefix sink, get their environment, are stopped with
// SIGTERM then SIGKILL, and are reaped on every path out of a scope, exceptions included; waits
// on children (wait_for, wait_any, on_exit) are woken by the kernel, not by naps.

#include "harbour/common/error.hpp"
#include "harbour/common/signals.hpp"
#include "harbour/launch/launch_file.hpp"
#include "harbour/launch/process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sched.h>
#include <stdexcept>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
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

TEST(process, a_missing_or_unexecutable_binary_fails_at_start_by_name_or_path)
{
    const auto dir
        = std::filesystem::temp_directory_path() / ("harbour-launch-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto plain = dir / "harbour-not-executable";
    std::ofstream(plain) << "#!/bin/sh\necho hi\n";
    const char* old_path = std::getenv("PATH");
    const std::string saved = old_path ? old_path : "";
    ::setenv("PATH", (dir.string() + ":" + saved).c_str(), 1);
    auto what_of = [](const std::string& executable) {
        try {
            hl::process p({"ghost", executable, {}, {}}, nullptr);
        } catch (const hl::launch_error& e) {
            return std::string(e.what());
        }
        return std::string("started");
    };
    const auto bare_missing = what_of("harbour-ghost-that-is-nowhere");
    const auto bare_plain = what_of("harbour-not-executable");
    const auto path_plain = what_of(plain.string());
    ::setenv("PATH", saved.c_str(), 1);
    std::filesystem::remove_all(dir);
    EXPECT_NE(bare_missing.find("No such file"), std::string::npos) << bare_missing;
    EXPECT_NE(bare_plain.find("Permission denied"), std::string::npos) << bare_plain;
    EXPECT_NE(path_plain.find("Permission denied"), std::string::npos) << path_plain;
}

TEST(process, bare_names_are_found_in_path_and_scripts_without_hashbang_run_in_sh)
{
    captured c;
    {
        hl::process p({"bare", "sh", {"-c", "echo found"}, {}}, c.sink());
        EXPECT_TRUE(p.wait().success());
    }
    const auto script = std::filesystem::temp_directory_path()
        / ("harbour-launch-script-" + std::to_string(::getpid()));
    std::ofstream(script) << "echo \"no hashbang $1\"\n";
    std::filesystem::permissions(script, std::filesystem::perms::owner_all);
    {
        hl::process p({"script", script.string(), {"arg"}, {}}, c.sink());
        EXPECT_TRUE(p.wait().success());
    }
    std::filesystem::remove(script);
    ASSERT_EQ(c.lines.size(), 2u);
    EXPECT_EQ(c.lines[0], "bare|out|found");
    EXPECT_EQ(c.lines[1], "script|out|no hashbang arg");
}

TEST(process, wait_for_returns_when_the_child_exits_and_times_out_otherwise)
{
    hl::process quick(sh("quick", "sleep 0.1; exit 6"), nullptr);
    auto t0 = std::chrono::steady_clock::now();
    const auto st = quick.wait_for(10s);
    ASSERT_TRUE(st.has_value());
    EXPECT_EQ(st->code, 6);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);

    hl::process sleeper(sh("sleeper", "exec sleep 30"), nullptr);
    t0 = std::chrono::steady_clock::now();
    EXPECT_FALSE(sleeper.wait_for(150ms).has_value());
    const auto took = std::chrono::steady_clock::now() - t0;
    EXPECT_GE(took, 150ms);
    EXPECT_LT(took, 1s);
}

TEST(process, two_threads_waiting_on_one_child_both_get_its_status)
{
    hl::process p(sh("shared", "sleep 0.2; exit 9"), nullptr);
    hl::exit_info other;
    std::thread t([&] { other = p.wait(); });
    const auto mine = p.wait();
    t.join();
    EXPECT_EQ(mine.code, 9);
    EXPECT_EQ(other.code, 9);
}

TEST(process_group, wait_any_returns_the_child_that_exits_first_with_its_status)
{
    hl::process_group g;
    g.start(sh("steady", "exec sleep 30"), nullptr);
    g.start(sh("late", "sleep 0.8; exit 5"), nullptr);
    g.start(sh("early", "sleep 0.2; exit 4"), nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    auto* first = g.wait_any(10s);
    ASSERT_NE(first, nullptr);
    EXPECT_EQ(first->name(), "early");
    EXPECT_EQ(first->exit_status()->code, 4);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 800ms);
    // Each child once: the next call waits for the next one.
    auto* second = g.wait_any(10s);
    ASSERT_NE(second, nullptr);
    EXPECT_EQ(second->name(), "late");
    EXPECT_EQ(second->exit_status()->code, 5);
    EXPECT_TRUE(g.children()[0]->running());
}

TEST(process_group, wait_any_times_out_and_returns_at_once_when_nothing_is_left)
{
    hl::process_group g;
    g.start(sh("a", "exec sleep 30"), nullptr);
    g.start(sh("b", "exec sleep 30"), nullptr);
    auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(g.wait_any(200ms), nullptr);
    const auto took = std::chrono::steady_clock::now() - t0;
    EXPECT_GE(took, 200ms);
    EXPECT_LT(took, 1s);
    EXPECT_EQ(g.wait_any(0ns), nullptr); // a non-blocking look
    g.stop_all();
    // Reaped by stop_all, still each returned once by wait_any.
    EXPECT_NE(g.wait_any(0ns), nullptr);
    EXPECT_NE(g.wait_any(0ns), nullptr);
    t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(g.wait_any(10s), nullptr);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
}

TEST(process_group, wait_any_is_woken_by_wake_fd)
{
    hl::process_group g;
    g.start(sh("a", "exec sleep 30"), nullptr);
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    std::thread t([&] {
        std::this_thread::sleep_for(100ms);
        const char b = 1;
        [[maybe_unused]] ssize_t w = ::write(fds[1], &b, 1);
    });
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(g.wait_any(std::chrono::nanoseconds::max(), fds[0]), nullptr);
    const auto took = std::chrono::steady_clock::now() - t0;
    t.join();
    EXPECT_GE(took, 90ms);
    EXPECT_LT(took, 5s);
    EXPECT_TRUE(g.children()[0]->running());
    ::close(fds[0]);
    ::close(fds[1]);
}

TEST(process_group, a_shutdown_signal_wakes_wait_any)
{
    harbour::common::shutdown_signals signals;
    hl::process_group g;
    g.start(sh("a", "exec sleep 30"), nullptr);
    std::thread t([] {
        std::this_thread::sleep_for(100ms);
        std::raise(SIGTERM);
    });
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(g.wait_any(30s, signals.wake_fd()), nullptr);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
    t.join();
    EXPECT_EQ(harbour::common::shutdown_signals::signal_number(), SIGTERM);
}

TEST(process_group, on_exit_fires_once_per_child_with_its_status)
{
    std::mutex m;
    std::condition_variable cv;
    std::multimap<std::string, hl::exit_info> seen;
    captured c;
    {
        hl::process_group g;
        g.start(sh("zero", "echo last words; exit 0"), c.sink());
        g.start(sh("three", "sleep 0.1; exit 3"), nullptr);
        g.start(sh("stubborn", "exec sleep 30"), nullptr);
        g.on_exit([&](const std::string& name, const hl::exit_info& st) {
            std::lock_guard lock(m);
            if (name == "zero") {
                // Its output is all delivered before the exit is reported.
                std::lock_guard out(c.m);
                EXPECT_EQ(c.lines, std::vector<std::string>{"zero|out|last words"});
            }
            seen.emplace(name, st);
            cv.notify_all();
        });
        g.start(sh("after", "sleep 0.2; exit 7"), nullptr); // started after the watcher
        // The owner reaps one itself meanwhile: still reported once.
        EXPECT_EQ(g.children()[1]->wait().code, 3);
        {
            std::unique_lock lock(m);
            ASSERT_TRUE(cv.wait_for(lock, 10s, [&] { return seen.size() == 3; }));
        }
        g.stop_all();
        std::unique_lock lock(m);
        ASSERT_TRUE(cv.wait_for(lock, 10s, [&] { return seen.size() == 4; }));
        EXPECT_THROW(g.on_exit([](const std::string&, const hl::exit_info&) {}), std::logic_error);
    }
    ASSERT_EQ(seen.size(), 4u);
    for (const char* name : {"zero", "three", "stubborn", "after"}) {
        EXPECT_EQ(seen.count(name), 1u) << name;
    }
    EXPECT_TRUE(seen.find("zero")->second.success());
    EXPECT_EQ(seen.find("three")->second.code, 3);
    EXPECT_EQ(seen.find("after")->second.code, 7);
    EXPECT_EQ(seen.find("stubborn")->second.signal, SIGTERM);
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
