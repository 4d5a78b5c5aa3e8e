#include "harbour/launch/process.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <map>
#include <mutex>
#include <poll.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace harbour::launch {

namespace {

std::mutex& output_mutex()
{
    static std::mutex m;
    return m;
}

std::string signal_name(int sig)
{
    const char* abbrev = sigabbrev_np(sig);
    return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

exit_info decode(int status)
{
    exit_info e;
    if (WIFEXITED(status)) {
        e.exited = true;
        e.code = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
        e.signal = WTERMSIG(status);
    }
    return e;
}

void close_fd(int& fd)
{
    if (fd >= 0) {
        ::close(fd);
        fd = -1;
    }
}

// Pipe ends that close themselves when a start fails half-way.
struct pipe_pair {
    int fd[2] = {-1, -1};
    pipe_pair()
    {
        if (::pipe2(fd, O_CLOEXEC) != 0) {
            throw launch_error(std::string("pipe: ") + std::strerror(errno));
        }
    }
    ~pipe_pair()
    {
        close_fd(fd[0]);
        close_fd(fd[1]);
    }
};

} // namespace

std::string exit_info::describe() const
{
    if (exited) {
        return "exit " + std::to_string(code);
    }
    if (signal != 0) {
        return "killed by " + signal_name(signal);
    }
    return "unknown";
}

line_sink prefixed_output()
{
    return [](const std::string& name, bool is_stderr, const std::string& line) {
        std::FILE* out = is_stderr ? stderr : stdout;
        const std::string text = "[" + name + "] " + line + "\n";
        std::fwrite(text.data(), 1, text.size(), out);
        std::fflush(out);
    };
}

struct process::impl {
    std::string name;
    pid_t pid = -1;
    std::optional<exit_info> status;
    line_sink sink;
    int out_fd = -1, err_fd = -1;
    int wake_rd = -1, wake_wr = -1; // wakes the reader at once when the child is reaped
    std::atomic<bool> reaped{false};
    std::thread reader;

    void read_output();
    bool reap(int flags);
    // Once the child is reaped: wakes the reader, which drains what the pipes still hold, and
    // joins it, so every line of the child has reached the sink when wait()/stop() return.
    void finish_output()
    {
        reaped = true;
        if (wake_wr >= 0) {
            const char byte = 1;
            [[maybe_unused]] ssize_t w = ::write(wake_wr, &byte, 1);
        }
        if (reader.joinable() && reader.get_id() != std::this_thread::get_id()) {
            reader.join();
        }
    }
};

void process::impl::read_output()
{
    std::string pending[2];
    int fds[3] = {out_fd, err_fd, wake_rd};
    auto emit = [this](int which, const std::string& line) {
        if (!sink) {
            return;
        }
        std::lock_guard lock(output_mutex());
        try {
            sink(name, which == 1, line);
        } catch (...) {
            // A failing sink must not take the reader (and the child's pipe) down.
        }
    };
    char buf[4096];
    while (fds[0] >= 0 || fds[1] >= 0) {
        pollfd p[3];
        nfds_t n = 0;
        int which[3];
        for (int i = 0; i < 3; ++i) {
            if (fds[i] >= 0) {
                p[n] = pollfd{fds[i], POLLIN, 0};
                which[n++] = i;
            }
        }
        // Once the child is reaped, only drain what is already there: a grandchild that keeps
        // the pipe open must not keep us (and the destructor) waiting.
        const bool draining = reaped.load();
        const int rc = ::poll(p, n, draining ? 0 : 1000);
        if (rc < 0 && errno == EINTR) {
            continue;
        }
        if (rc <= 0) {
            if (draining) {
                break;
            }
            continue;
        }
        for (nfds_t k = 0; k < n; ++k) {
            if ((p[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) {
                continue;
            }
            const int i = which[k];
            if (i == 2) {
                fds[2] = -1; // woken: the child is reaped; drain the pipes and stop
                continue;
            }
            const ssize_t got = ::read(fds[i], buf, sizeof buf);
            if (got <= 0) {
                if (got < 0 && errno == EINTR) {
                    continue;
                }
                fds[i] = -1; // EOF: the child (and everyone holding its pipe) closed it
                continue;
            }
            pending[i].append(buf, static_cast<std::size_t>(got));
            std::size_t start = 0;
            for (std::size_t nl; (nl = pending[i].find('\n', start)) != std::string::npos;) {
                emit(i, pending[i].substr(start, nl - start));
                start = nl + 1;
            }
            pending[i].erase(0, start);
        }
    }
    for (int i = 0; i < 2; ++i) {
        if (!pending[i].empty()) {
            emit(i, pending[i]);
        }
    }
}

bool process::impl::reap(int flags)
{
    if (status) {
        return true;
    }
    int st = 0;
    for (;;) {
        const pid_t r = ::waitpid(pid, &st, flags);
        if (r == pid) {
            status = decode(st);
            finish_output();
            return true;
        }
        if (r < 0 && errno == EINTR) {
            continue;
        }
        if (r < 0) {
            // ECHILD: someone else reaped it (SIGCHLD set to SIG_IGN?); treat as gone.
            status = exit_info{};
            finish_output();
            return true;
        }
        return false; // WNOHANG and still running
    }
}

process::process(const process_spec& spec, line_sink sink)
    : impl_(std::make_unique<impl>())
{
    impl_->name = spec.name;
    impl_->sink = std::move(sink);

    // Everything the child needs is built before fork: after it, only async-signal-safe calls.
    std::vector<std::string> argv_s;
    argv_s.push_back(spec.executable);
    argv_s.insert(argv_s.end(), spec.args.begin(), spec.args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);

    std::map<std::string, std::string> env_map;
    std::vector<std::string> env_order;
    for (char** e = environ; e && *e; ++e) {
        std::string kv = *e;
        const auto eq = kv.find('=');
        const std::string key = kv.substr(0, eq);
        if (!env_map.count(key)) {
            env_order.push_back(key);
        }
        env_map[key] = eq == std::string::npos ? "" : kv.substr(eq + 1);
    }
    for (const auto& [k, v] : spec.env) {
        if (!env_map.count(k)) {
            env_order.push_back(k);
        }
        env_map[k] = v;
    }
    std::vector<std::string> env_s;
    for (const auto& k : env_order) {
        env_s.push_back(k + "=" + env_map[k]);
    }
    std::vector<char*> envp;
    for (auto& e : env_s) {
        envp.push_back(e.data());
    }
    envp.push_back(nullptr);

    if (spec.nice < 0 || spec.nice > 19) {
        throw launch_error("cannot start " + spec.name + ": nice " + std::to_string(spec.nice)
            + " is outside 0..19");
    }
    const int spec_nice = spec.nice;
    cpu_set_t cpu_set;
    CPU_ZERO(&cpu_set);
    for (const int c : spec.cpus) {
        if (c < 0 || c >= CPU_SETSIZE) {
            throw launch_error(
                "cannot start " + spec.name + ": CPU " + std::to_string(c) + " does not exist");
        }
        CPU_SET(c, &cpu_set);
    }
    const bool set_cpus = !spec.cpus.empty();
    pipe_pair out, err, exec_report;
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
        throw launch_error("cannot start " + spec.name + ": fork: " + std::strerror(errno));
    }
    if (pid == 0) {
        // Child. Dies with its parent, even one killed by SIGKILL.
        ::prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (::getppid() != parent) {
            ::_exit(127);
        }
        // Its own process group: a terminal's Ctrl-C reaches only the launcher, which stops the
        // children in order.
        ::setpgid(0, 0);
        if (spec_nice != 0) {
            // Best effort: a lower priority is always allowed; failure leaves the child as is.
            errno = 0;
            [[maybe_unused]] const int n = ::nice(spec_nice);
        }
        if (set_cpus) {
            // Best effort, like nice: a CPU outside our own set fails and leaves ours.
            ::sched_setaffinity(0, sizeof cpu_set, &cpu_set);
        }
        sigset_t none;
        sigemptyset(&none);
        ::sigprocmask(SIG_SETMASK, &none, nullptr);
        for (int sig : {SIGINT, SIGTERM, SIGPIPE, SIGCHLD, SIGHUP}) {
            ::signal(sig, SIG_DFL);
        }
        ::dup2(out.fd[1], STDOUT_FILENO);
        ::dup2(err.fd[1], STDERR_FILENO);
        ::execvpe(argv[0], argv.data(), envp.data());
        const int e = errno;
        [[maybe_unused]] ssize_t w = ::write(exec_report.fd[1], &e, sizeof e);
        ::_exit(127);
    }
    impl_->pid = pid;
    close_fd(out.fd[1]);
    close_fd(err.fd[1]);
    close_fd(exec_report.fd[1]);
    int exec_errno = 0;
    ssize_t got;
    do {
        got = ::read(exec_report.fd[0], &exec_errno, sizeof exec_errno);
    } while (got < 0 && errno == EINTR);
    if (got == static_cast<ssize_t>(sizeof exec_errno)) {
        impl_->reap(0);
        throw launch_error("cannot start " + spec.name + " (" + spec.executable
            + "): " + std::strerror(exec_errno));
    }
    impl_->out_fd = std::exchange(out.fd[0], -1);
    impl_->err_fd = std::exchange(err.fd[0], -1);
    pipe_pair wake;
    impl_->wake_rd = std::exchange(wake.fd[0], -1);
    impl_->wake_wr = std::exchange(wake.fd[1], -1);
    impl_->reader = std::thread([p = impl_.get()] { p->read_output(); });
}

process::~process()
{
    if (!impl_) {
        return;
    }
    try {
        stop();
    } catch (...) {
        // stop() only throws on allocation failure; the child is signalled regardless.
    }
    if (impl_->reader.joinable()) {
        impl_->reader.join();
    }
    close_fd(impl_->out_fd);
    close_fd(impl_->err_fd);
    close_fd(impl_->wake_rd);
    close_fd(impl_->wake_wr);
}

process::process(process&&) noexcept = default;

process& process::operator=(process&& other) noexcept
{
    if (this != &other) {
        process dying(std::move(*this));
        impl_ = std::move(other.impl_);
    }
    return *this;
}

pid_t process::pid() const
{
    return impl_->pid;
}

const std::string& process::name() const
{
    return impl_->name;
}

bool process::running()
{
    return !impl_->reap(WNOHANG);
}

std::optional<exit_info> process::exit_status()
{
    impl_->reap(WNOHANG);
    return impl_->status;
}

std::optional<exit_info> process::wait_for(std::chrono::milliseconds timeout)
{
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    auto nap = std::chrono::microseconds(200);
    while (!impl_->reap(WNOHANG)) {
        if (std::chrono::steady_clock::now() >= deadline) {
            return std::nullopt;
        }
        std::this_thread::sleep_for(nap);
        nap = std::min(nap * 2, std::chrono::microseconds(10'000));
    }
    return impl_->status;
}

exit_info process::wait()
{
    impl_->reap(0);
    return *impl_->status;
}

void process::signal(int sig)
{
    // Until reaped the pid stays ours (a zombie holds it), so this never hits a stranger.
    if (!impl_->reap(WNOHANG)) {
        ::kill(impl_->pid, sig);
    }
}

exit_info process::stop(std::chrono::milliseconds grace)
{
    if (impl_->reap(WNOHANG)) {
        return *impl_->status;
    }
    ::kill(impl_->pid, SIGTERM);
    if (auto st = wait_for(grace)) {
        return *st;
    }
    ::kill(impl_->pid, SIGKILL);
    return wait();
}

process_group::~process_group()
{
    stop_all();
}

process& process_group::start(const process_spec& spec, line_sink sink)
{
    children_.push_back(std::make_unique<process>(spec, std::move(sink)));
    return *children_.back();
}

process* process_group::first_exited()
{
    for (auto& c : children_) {
        if (!c->running()) {
            return c.get();
        }
    }
    return nullptr;
}

void process_group::stop_all(std::chrono::milliseconds grace)
{
    // Signal everyone first so they shut down in parallel, then collect in reverse start order.
    for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
        (*it)->signal(SIGTERM);
    }
    const auto deadline = std::chrono::steady_clock::now() + grace;
    for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (!(*it)->wait_for(std::max(left, std::chrono::milliseconds(0)))) {
            (*it)->signal(SIGKILL);
            (*it)->wait();
        }
    }
}

std::string resolve_executable(const std::string& name, const std::string& dir)
{
    if (name.find('/') != std::string::npos || dir.empty()) {
        return name;
    }
    const auto candidate = std::filesystem::path(dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0) {
        return candidate.string();
    }
    return name;
}

} // namespace harbour::launch
