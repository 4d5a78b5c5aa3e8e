#pragma once
// A child process owned by a test: fork/exec with stdout and stderr into a file (a file never
// fills up and stalls the child as a pipe can; truncated before the child starts, so a reader
// never sees an earlier run's log), killed with the test runner (PR_SET_PDEATHSIG) and, in any
// case, SIGKILLed and reaped by the destructor, so a failing assertion never leaves one behind.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fcntl.h>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace harbour::test {

class child_process {
public:
    // argv[0] is the executable's path. Output goes to `log_path` (truncated).
    child_process(std::vector<std::string> argv, std::string log_path)
        : log_path_(std::move(log_path))
    {
        const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0) {
            throw std::runtime_error("cannot open " + log_path_);
        }
        const pid_t parent = ::getpid();
        pid_ = ::fork();
        if (pid_ < 0) {
            ::close(fd);
            throw std::runtime_error("fork failed");
        }
        if (pid_ == 0) {
            ::prctl(PR_SET_PDEATHSIG, SIGKILL);
            if (::getppid() != parent) {
                ::_exit(127); // the parent died before prctl took effect
            }
            ::dup2(fd, 1);
            ::dup2(fd, 2);
            std::vector<char*> args;
            for (auto& a : argv) {
                args.push_back(a.data());
            }
            args.push_back(nullptr);
            ::execv(args[0], args.data());
            std::perror("execv");
            ::_exit(127);
        }
        ::close(fd);
    }
    child_process(const child_process&) = delete;
    child_process& operator=(const child_process&) = delete;
    ~child_process()
    {
        if (pid_ > 0 && !status_) {
            ::kill(pid_, SIGKILL);
            int st = 0;
            ::waitpid(pid_, &st, 0);
        }
    }

    pid_t pid() const { return pid_; }

    // Sends `sig`, unless the child has been reaped (its pid may then be another process's).
    void signal(int sig) const
    {
        if (!status_) {
            ::kill(pid_, sig);
        }
    }

    // Waits for the child to exit: its exit status, 128 + signal if killed, or nullopt if it is
    // still running after `timeout` (the destructor then kills it). Once reaped, the same status.
    std::optional<int> wait_exit(std::chrono::milliseconds timeout)
    {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        while (!status_) {
            int st = 0;
            if (::waitpid(pid_, &st, WNOHANG) == pid_) {
                status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
                break;
            }
            if (std::chrono::steady_clock::now() >= deadline) {
                break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        return status_;
    }

    // Everything the child printed so far.
    std::string output() const
    {
        std::ifstream in(log_path_);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }

    // When `needle` first showed up in the output (polled every 2 ms), or nullopt after `timeout`.
    std::optional<std::chrono::steady_clock::time_point> wait_output(
        const std::string& needle, std::chrono::milliseconds timeout) const
    {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            if (output().find(needle) != std::string::npos) {
                return std::chrono::steady_clock::now();
            }
            if (std::chrono::steady_clock::now() >= deadline) {
                return std::nullopt;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
    }

    // When the child logged the first line holding `needle`, read from the line's own stamp
    // (log_line_stamp), waiting up to `timeout` for it. Unlike wait_output it does not depend on
    // when this test got to look, which on a loaded machine can be much later. nullopt: no such
    // line, or no stamp on it.
    std::optional<std::chrono::system_clock::time_point> logged_at(
        const std::string& needle, std::chrono::milliseconds timeout) const;

private:
    std::string log_path_;
    pid_t pid_ = -1;
    std::optional<int> status_;
};

// The "[HH:MM:SS.mmm]" stamp (a harbour service's log pattern, local time) that opens the line
// of `out` holding position `at`. The stamp has no date: the day (yesterday, today, tomorrow)
// that puts it closest to now is taken, which is right across midnight too.
inline std::optional<std::chrono::system_clock::time_point> log_line_stamp(
    const std::string& out, std::size_t at)
{
    if (at >= out.size()) {
        return std::nullopt;
    }
    const auto begin = at == 0 ? std::string::npos : out.rfind('\n', at - 1);
    const std::string line = out.substr(begin == std::string::npos ? 0 : begin + 1, 16);
    int h = 0, m = 0, sec = 0, ms = 0;
    if (std::sscanf(line.c_str(), "[%2d:%2d:%2d.%3d]", &h, &m, &sec, &ms) != 4) {
        return std::nullopt;
    }
    const auto now = std::chrono::system_clock::now();
    const std::time_t now_t = std::chrono::system_clock::to_time_t(now);
    std::optional<std::chrono::system_clock::time_point> best;
    for (int day = -1; day <= 1; ++day) {
        std::tm tm{};
        localtime_r(&now_t, &tm);
        tm.tm_mday += day;
        tm.tm_hour = h;
        tm.tm_min = m;
        tm.tm_sec = sec;
        tm.tm_isdst = -1;
        const auto t = std::chrono::system_clock::from_time_t(std::mktime(&tm))
            + std::chrono::milliseconds(ms);
        if (!best || std::chrono::abs(t - now) < std::chrono::abs(*best - now)) {
            best = t;
        }
    }
    return best;
}

inline std::optional<std::chrono::system_clock::time_point> child_process::logged_at(
    const std::string& needle, std::chrono::milliseconds timeout) const
{
    if (!wait_output(needle, timeout)) {
        return std::nullopt;
    }
    const std::string out = output();
    return log_line_stamp(out, out.find(needle));
}

// Where a suite's test cases keep their files, `dir`/<the running case's name>_<name> (so that no
// two cases share one), and how they start harbour nodes with their output there.
class suite_files {
public:
    explicit suite_files(std::string dir)
        : dir_(std::move(dir))
    {
    }

    std::string path(const std::string& name) const
    {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        return dir_ + "/" + info->name() + "_" + name;
    }

    // Starts `exe --domain <domain> <extra...>`, its output in path(<log_name>.log).
    std::unique_ptr<child_process> start(const std::string& exe, const std::string& log_name,
        int domain, const std::vector<std::string>& extra = {}) const
    {
        std::vector<std::string> argv{exe, "--domain", std::to_string(domain)};
        argv.insert(argv.end(), extra.begin(), extra.end());
        return std::make_unique<child_process>(std::move(argv), path(log_name + ".log"));
    }

private:
    std::string dir_;
};

} // namespace harbour::test
