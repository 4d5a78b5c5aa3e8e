#pragma once
// A child process for a test: fork/exec with stdout+stderr into a file (a file cannot fill up
// and stall the child as a pipe can), killed with the test runner (PR_SET_PDEATHSIG) and, in any
// case, SIGKILLed and reaped by the destructor, so a failing assertion never leaves one behind.

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace harbour::controller_test {

class process {
public:
    process(std::vector<std::string> argv, std::string log_path)
        : log_(std::move(log_path))
    {
        const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0) {
            throw std::runtime_error("cannot open " + log_);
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
    process(const process&) = delete;
    process& operator=(const process&) = delete;
    ~process()
    {
        if (pid_ > 0 && !status_) {
            ::kill(pid_, SIGKILL);
            int st = 0;
            ::waitpid(pid_, &st, 0);
        }
    }

    void signal(int sig) const
    {
        if (!status_) {
            ::kill(pid_, sig);
        }
    }

    // Exit status, 128 + signal if killed, nullopt if still running after `timeout`.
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

    std::string output() const
    {
        std::ifstream in(log_);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }

    // When `needle` first showed up in the output (polled every 2 ms), or nullopt.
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
    std::string log_;
    pid_t pid_ = -1;
    std::optional<int> status_;
};

} // namespace harbour::controller_test
