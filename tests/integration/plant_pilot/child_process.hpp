#pragma once
// A real child process owned by a test: started with fork/exec, its stdout and stderr going to a
// file (a file never fills up and blocks the child, as a pipe would), SIGKILLed and reaped in the
// destructor whatever happened to the test.

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace harbour::test {

class child_process {
public:
    // argv[0] is the executable path. Output goes to `log_path` (truncated).
    child_process(std::vector<std::string> argv, std::string log_path)
        : log_path_(std::move(log_path))
    {
        const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0) {
            throw std::runtime_error("cannot open " + log_path_);
        }
        pid_ = ::fork();
        if (pid_ < 0) {
            ::close(fd);
            throw std::runtime_error("fork failed");
        }
        if (pid_ == 0) {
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
        if (pid_ > 0 && !reaped_) {
            ::kill(pid_, SIGKILL);
            int st = 0;
            ::waitpid(pid_, &st, 0);
        }
    }

    pid_t pid() const { return pid_; }

    void signal(int sig) const
    {
        if (!reaped_) {
            ::kill(pid_, sig);
        }
    }

    // Waits for the child to exit; returns its exit status, 128+signal if killed, or nullopt
    // on timeout (the child is then still running and the destructor kills it).
    std::optional<int> wait_exit(std::chrono::milliseconds timeout)
    {
        if (reaped_) {
            return status_;
        }
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            int st = 0;
            const pid_t r = ::waitpid(pid_, &st, WNOHANG);
            if (r == pid_) {
                reaped_ = true;
                status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
                return status_;
            }
            if (std::chrono::steady_clock::now() >= deadline) {
                return std::nullopt;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    }

    // Everything the child printed so far.
    std::string output() const
    {
        std::ifstream in(log_path_);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }

    // Waits until the output contains `needle`; returns the time it appeared or nullopt.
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

private:
    std::string log_path_;
    pid_t pid_ = -1;
    bool reaped_ = false;
    int status_ = -1;
};

} // namespace harbour::test
