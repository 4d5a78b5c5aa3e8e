#pragma once
// gpsd's tools for the navigation suites: a free loopback port, and gpsfake (which starts a gpsd
// of its own) in a process group of its own, so that the group is killed and gpsfake reaped
// whatever happens to the test.

#include <arpa/inet.h>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <fcntl.h>
#include <netinet/in.h>
#include <optional>
#include <stdexcept>
#include <string>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace harbour::test {

inline constexpr const char* gpsfake_exe = "/usr/bin/gpsfake";
inline constexpr const char* gpsd_exe = "/usr/sbin/gpsd";

// A TCP port on 127.0.0.1 nothing listens on now (the kernel's pick; another process may take it
// before the test binds it).
inline unsigned free_loopback_port()
{
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
        throw std::runtime_error("socket failed");
    }
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0
        && ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
    ::close(fd);
    if (!ok) {
        throw std::runtime_error("no free port on 127.0.0.1");
    }
    return ntohs(a.sin_port);
}

class gpsfake {
public:
    // Runs `gpsfake ARGS` with its output in `out_path`.
    gpsfake(const std::vector<std::string>& args, const std::string& out_path)
    {
        const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (out < 0) {
            throw std::runtime_error("cannot open " + out_path);
        }
        std::vector<std::string> argv{gpsfake_exe};
        argv.insert(argv.end(), args.begin(), args.end());
        std::vector<char*> c;
        for (auto& a : argv) {
            c.push_back(a.data());
        }
        c.push_back(nullptr);
        const pid_t parent = ::getpid();
        pid_ = ::fork();
        if (pid_ == 0) {
            ::setpgid(0, 0);
            ::prctl(PR_SET_PDEATHSIG, SIGKILL);
            if (::getppid() != parent) {
                ::_exit(127);
            }
            ::dup2(out, 1);
            ::dup2(out, 2);
            ::execv(c[0], c.data());
            ::_exit(127);
        }
        ::close(out);
        if (pid_ < 0) {
            throw std::runtime_error("fork failed");
        }
        ::setpgid(pid_, pid_); // also from here, so that the group exists before any kill
    }
    ~gpsfake()
    {
        ::kill(-pid_, SIGTERM); // gpsfake and the gpsd it started
        if (!wait_exit(std::chrono::seconds(2))) {
            ::kill(-pid_, SIGKILL);
            int st = 0;
            ::waitpid(pid_, &st, 0);
        }
        ::kill(-pid_, SIGKILL); // a gpsd that outlived gpsfake by a moment
    }
    gpsfake(const gpsfake&) = delete;
    gpsfake& operator=(const gpsfake&) = delete;

    // gpsfake's exit status once it has exited within `timeout`.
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
            // A child's exit has no descriptor to poll without a pidfd of our own.
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return status_;
    }

    // Whether gpsfake's gpsd accepts connections on 127.0.0.1:`port` within `timeout`. gpsfake
    // feeds its log as soon as that gpsd is up, whether or not a client is there: a client
    // started earlier waits out its reconnection back-off (0.5, 1, 2, 4 s) and can miss a short
    // log whole on a loaded machine.
    static bool wait_listening(unsigned port, std::chrono::milliseconds timeout)
    {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
            sockaddr_in a{};
            a.sin_family = AF_INET;
            a.sin_port = htons(static_cast<std::uint16_t>(port));
            a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
            const bool up = fd >= 0
                && ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
            if (fd >= 0) {
                ::close(fd);
            }
            if (up) {
                return true;
            }
            if (std::chrono::steady_clock::now() >= deadline) {
                return false;
            }
            // A port that nobody listens on yet has nothing to wait on but time.
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    }

private:
    pid_t pid_ = -1;
    std::optional<int> status_;
};

} // namespace harbour::test
