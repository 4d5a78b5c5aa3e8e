#include "harbour/launch/process.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <map>
#include <mutex>
#include <poll.h>
#include <sched.h>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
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

using clock = std::chrono::steady_clock;

// now + timeout, saturating: nanoseconds::max() (or anything past the clock's end) is forever.
clock::time_point deadline_after(std::chrono::nanoseconds timeout)
{
    const auto now = clock::now();
    if (timeout <= std::chrono::nanoseconds::zero()) {
        return now;
    }
    if (timeout >= clock::time_point::max() - now) {
        return clock::time_point::max();
    }
    return now + std::chrono::duration_cast<clock::duration>(timeout);
}

// poll() until one of `fds` is ready or `deadline` (max: none), with the real remaining time
// (ppoll takes nanoseconds). Returns the number ready; 0 on timeout or an interruption, after
// which the caller looks again. A failing poll (ENOMEM) naps instead, so that waits that must
// end in a reaped child (stop(), the destructor) still get there.
int poll_until(pollfd* fds, nfds_t n, clock::time_point deadline)
{
    timespec ts{};
    timespec* limit = nullptr;
    if (deadline != clock::time_point::max()) {
        const auto left = std::max(deadline - clock::now(), clock::duration::zero());
        const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
        ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
        ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
        limit = &ts;
    }
    const int rc = ::ppoll(fds, n, limit, nullptr);
    if (rc < 0 && errno != EINTR) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return std::max(rc, 0);
}

// Where execvpe would find `file`, decided before fork (the search allocates, which the child
// of a multi-threaded parent must not do): a name with '/' is taken as is; a bare one is the
// first executable regular file in our PATH (glibc's default "/bin:/usr/bin" when unset; an
// empty entry is the current directory). Empty when none, with `err` set to ENOENT, or to
// EACCES if a candidate exists but is not executable.
std::string find_executable(const std::string& file, int& err)
{
    err = ENOENT;
    if (file.empty()) {
        return {};
    }
    if (file.find('/') != std::string::npos) {
        return file;
    }
    std::string search;
    if (const char* path = std::getenv("PATH")) {
        search = path;
    } else {
        search.resize(::confstr(_CS_PATH, nullptr, 0));
        ::confstr(_CS_PATH, search.data(), search.size());
        search.resize(std::strlen(search.c_str()));
    }
    for (std::size_t start = 0;;) {
        const auto colon = search.find(':', start);
        const std::string dir = search.substr(start, colon - start);
        const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + file;
        struct stat st { };
        if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
            if (::access(candidate.c_str(), X_OK) == 0) {
                return candidate;
            }
            err = EACCES;
        }
        if (colon == std::string::npos) {
            return {};
        }
        start = colon + 1;
    }
}

// Signals the child also takes back to their default when ignored here (exec keeps ignored
// dispositions).
constexpr int reset_signals[] = {SIGINT, SIGTERM, SIGPIPE, SIGCHLD, SIGHUP};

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
    int pidfd = -1; // readable once the child has exited (and after it is reaped)
    std::mutex m; // status, reaping and signalling: serialises the threads using the process
    std::optional<exit_info> status; // under m
    line_sink sink;
    int out_fd = -1, err_fd = -1;
    int wake_rd = -1, wake_wr = -1; // wakes the reader at once when the child is reaped
    std::atomic<bool> reaped{false};
    std::thread reader;

    ~impl()
    {
        if (reader.joinable()) {
            reader.join();
        }
        for (int* fd : {&pidfd, &out_fd, &err_fd, &wake_rd, &wake_wr}) {
            close_fd(*fd);
        }
    }

    void read_output();
    // Reaps the child if it has exited (never blocks); true once it is reaped. Needs m.
    bool reap_locked();
    bool try_reap()
    {
        std::lock_guard lock(m);
        return reap_locked();
    }
    std::optional<exit_info> current_status()
    {
        std::lock_guard lock(m);
        reap_locked();
        return status;
    }
    // Until the child is reaped or `deadline` (max: none) passes: poll() on the pidfd.
    std::optional<exit_info> wait_until(clock::time_point deadline);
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
        // Until then no timeout: reaping writes to the wake pipe, which ends the wait.
        const bool draining = reaped.load();
        const int rc = ::poll(p, n, draining ? 0 : -1);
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

bool process::impl::reap_locked()
{
    if (status) {
        return true;
    }
    int st = 0;
    for (;;) {
        const pid_t r = ::waitpid(pid, &st, WNOHANG);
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
        return false; // still running
    }
}

std::optional<exit_info> process::impl::wait_until(clock::time_point deadline)
{
    for (bool woken = false;;) {
        if (auto st = current_status()) {
            return st;
        }
        if (clock::now() >= deadline) {
            return std::nullopt;
        }
        if (woken) {
            // Readable but not reapable: not something the kernel does, but never spin on it.
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        pollfd p{pidfd, POLLIN, 0};
        woken = poll_until(&p, 1, deadline) > 0;
    }
}

process::process(const process_spec& spec, line_sink sink)
    : impl_(std::make_unique<impl>())
{
    impl_->name = spec.name;
    impl_->sink = std::move(sink);

    // Everything the child needs is built before fork: after it, only async-signal-safe calls.
    int find_errno = 0;
    std::string path = find_executable(spec.executable, find_errno);
    if (path.empty()) {
        throw launch_error("cannot start " + spec.name + " (" + spec.executable
            + "): " + std::strerror(find_errno));
    }
    std::vector<std::string> argv_s;
    argv_s.push_back(spec.executable);
    argv_s.insert(argv_s.end(), spec.args.begin(), spec.args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    // A file without "#!" is run by /bin/sh, as execvp does.
    std::string sh = "/bin/sh";
    std::vector<char*> sh_argv{sh.data(), path.data()};
    sh_argv.insert(sh_argv.end(), argv.begin() + 1, argv.end());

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
    // Every signal blocked across fork: none can run one of our handlers in the child before it
    // has reset them; what arrives meanwhile stays pending and meets the default action.
    sigset_t all, old_mask;
    sigfillset(&all);
    ::pthread_sigmask(SIG_SETMASK, &all, &old_mask);
    const pid_t pid = ::fork();
    if (pid == 0) {
        // Child: async-signal-safe calls only (plain system calls), no allocation. First no
        // handler of ours may run here (shutdown_signals' would write to the parent's pipes):
        // every handled signal back to its default before the mask is lifted.
        struct sigaction dfl { };
        dfl.sa_handler = SIG_DFL;
        for (int sig = 1; sig < NSIG; ++sig) {
            struct sigaction cur { };
            if (::sigaction(sig, nullptr, &cur) == 0 && cur.sa_handler != SIG_DFL
                && cur.sa_handler != SIG_IGN) {
                ::sigaction(sig, &dfl, nullptr);
            }
        }
        for (const int sig : reset_signals) {
            ::sigaction(sig, &dfl, nullptr);
        }
        // Dies with its parent, even one killed by SIGKILL.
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
        ::dup2(out.fd[1], STDOUT_FILENO);
        ::dup2(err.fd[1], STDERR_FILENO);
        ::execve(path.c_str(), argv.data(), envp.data());
        if (errno == ENOEXEC) {
            ::execve(sh.c_str(), sh_argv.data(), envp.data());
        }
        const int e = errno;
        [[maybe_unused]] ssize_t w = ::write(exec_report.fd[1], &e, sizeof e);
        ::_exit(127);
    }
    const int fork_errno = errno;
    ::pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
    if (pid < 0) {
        throw launch_error("cannot start " + spec.name + ": fork: " + std::strerror(fork_errno));
    }
    impl_->pid = pid;
    // Our child cannot have been reaped yet (only we reap it), so its pid is still the one we
    // forked; glibc 2.36 declares pidfd_open, older ones do not, the system call is the same.
    impl_->pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
    const int pidfd_errno = errno;
    close_fd(out.fd[1]);
    close_fd(err.fd[1]);
    close_fd(exec_report.fd[1]);
    int exec_errno = 0;
    ssize_t got;
    do {
        got = ::read(exec_report.fd[0], &exec_errno, sizeof exec_errno);
    } while (got < 0 && errno == EINTR);
    const bool exec_failed = got == static_cast<ssize_t>(sizeof exec_errno);
    if (exec_failed || (impl_->pidfd < 0 && pidfd_errno != ESRCH)) {
        if (!exec_failed) {
            ::kill(pid, SIGKILL);
        }
        int st = 0;
        while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) { }
        impl_->status = decode(st);
        if (exec_failed) {
            throw launch_error("cannot start " + spec.name + " (" + spec.executable
                + "): " + std::strerror(exec_errno));
        }
        throw launch_error("cannot start " + spec.name
            + ": pidfd_open: " + std::strerror(pidfd_errno) + " (Linux 5.3 or later is needed)");
    }
    impl_->out_fd = std::exchange(out.fd[0], -1);
    impl_->err_fd = std::exchange(err.fd[0], -1);
    pipe_pair wake;
    impl_->wake_rd = std::exchange(wake.fd[0], -1);
    impl_->wake_wr = std::exchange(wake.fd[1], -1);
    impl_->reader = std::thread([p = impl_.get()] { p->read_output(); });
    if (impl_->pidfd < 0) {
        // ESRCH: already exited and reaped behind our back (SIGCHLD ignored): nothing to wait on.
        std::lock_guard lock(impl_->m);
        impl_->status = exit_info{};
        impl_->finish_output();
    }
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
    // ~impl joins the reader and closes the descriptors.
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
    return !impl_->try_reap();
}

std::optional<exit_info> process::exit_status()
{
    return impl_->current_status();
}

std::optional<exit_info> process::wait_for(std::chrono::milliseconds timeout)
{
    return impl_->wait_until(deadline_after(timeout));
}

exit_info process::wait()
{
    return *impl_->wait_until(clock::time_point::max());
}

void process::signal(int sig)
{
    // Until reaped the pid stays ours (a zombie holds it), and nobody reaps while we hold the
    // lock, so this never hits a stranger.
    std::lock_guard lock(impl_->m);
    if (!impl_->reap_locked()) {
        ::kill(impl_->pid, sig);
    }
}

exit_info process::stop(std::chrono::milliseconds grace)
{
    if (auto st = impl_->current_status()) {
        return *st;
    }
    signal(SIGTERM);
    if (auto st = wait_for(grace)) {
        return *st;
    }
    signal(SIGKILL);
    return wait();
}

// The exit watcher of on_exit(): its thread, and a pipe that start() and the destructor write
// to so that it looks at the children again.
struct process_group::watcher {
    exit_callback fn;
    int wake[2] = {-1, -1};
    std::atomic<bool> stopping{false};
    std::thread thread;

    void poke() const
    {
        const char byte = 1;
        // Non-blocking: a full pipe already holds a pending wake-up.
        [[maybe_unused]] ssize_t w = ::write(wake[1], &byte, 1);
    }
    ~watcher()
    {
        close_fd(wake[0]);
        close_fd(wake[1]);
    }
};

process_group::process_group() = default;

process_group::~process_group()
{
    if (watcher_) {
        watcher_->stopping = true;
        watcher_->poke();
        if (watcher_->thread.joinable()) {
            watcher_->thread.join();
        }
    }
    stop_all();
}

process& process_group::start(const process_spec& spec, line_sink sink)
{
    auto child = std::make_unique<process>(spec, std::move(sink));
    {
        std::lock_guard lock(mutex_);
        children_.push_back(std::move(child));
        returned_.push_back(false);
    }
    if (watcher_) {
        watcher_->poke();
    }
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

process* process_group::wait_any(std::chrono::nanoseconds timeout, int wake_fd)
{
    const auto deadline = deadline_after(timeout);
    std::vector<pollfd> fds;
    bool child_ready = false; // a pidfd was readable
    bool woken = false; // wake_fd was
    for (;;) {
        // The children first, so that one that exited with wake_fd's event wins.
        fds.clear();
        for (std::size_t i = 0; i < children_.size(); ++i) {
            if (returned_[i]) {
                continue;
            }
            if (children_[i]->impl_->try_reap()) {
                returned_[i] = true;
                return children_[i].get();
            }
            fds.push_back(pollfd{children_[i]->impl_->pidfd, POLLIN, 0});
        }
        if (fds.empty() || woken || clock::now() >= deadline) {
            return nullptr; // nothing left to wait for, woken, or out of time
        }
        if (child_ready) {
            // A pidfd readable without a child to reap: not something the kernel does, but
            // never spin on it.
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        if (wake_fd >= 0) {
            fds.push_back(pollfd{wake_fd, POLLIN, 0});
        }
        const bool ready = poll_until(fds.data(), fds.size(), deadline) > 0;
        woken = ready && wake_fd >= 0 && fds.back().revents != 0;
        child_ready = ready && !woken;
    }
}

void process_group::on_exit(exit_callback fn)
{
    if (watcher_) {
        throw std::logic_error("process_group::on_exit: a watcher is already running");
    }
    auto w = std::make_unique<watcher>();
    w->fn = std::move(fn);
    if (::pipe2(w->wake, O_CLOEXEC | O_NONBLOCK) != 0) {
        throw launch_error(std::string("process_group::on_exit: pipe: ") + std::strerror(errno));
    }
    w->thread = std::thread([this, p = w.get()] { watch(*p); });
    watcher_ = std::move(w);
}

void process_group::watch(watcher& w)
{
    std::vector<bool> reported; // by index into children_
    std::vector<std::pair<std::size_t, process*>> polled; // index and child, taken under mutex_
    std::vector<pollfd> fds; // the wake pipe, then the pidfds of `polled`
    auto report = [&](std::size_t k) {
        auto [i, p] = polled[k];
        if (const auto st = p->impl_->current_status()) {
            reported[i] = true;
            try {
                w.fn(p->name(), *st);
            } catch (...) {
                // Nobody to hand it to on this thread (documented: dropped).
            }
        }
    };
    for (;;) {
        polled.clear();
        fds.assign(1, pollfd{w.wake[0], POLLIN, 0});
        {
            // start() may grow children_ meanwhile (and pokes us), never removes or moves a child.
            std::lock_guard lock(mutex_);
            reported.resize(children_.size(), false);
            for (std::size_t i = 0; i < children_.size(); ++i) {
                if (!reported[i]) {
                    polled.emplace_back(i, children_[i].get());
                    fds.push_back(pollfd{children_[i]->impl_->pidfd, POLLIN, 0});
                }
            }
        }
        for (std::size_t k = 0; k < polled.size(); ++k) {
            if (fds[k + 1].fd < 0) {
                report(k); // no pidfd: it was gone already at start
            }
        }
        const int ready = poll_until(fds.data(), fds.size(), clock::time_point::max());
        if (w.stopping.load()) {
            return;
        }
        if (ready <= 0) {
            continue;
        }
        if (fds[0].revents != 0) {
            char buf[64];
            while (::read(w.wake[0], buf, sizeof buf) > 0) { }
        }
        for (std::size_t k = 0; k < polled.size(); ++k) {
            if (fds[k + 1].revents != 0) {
                report(k);
            }
        }
    }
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
