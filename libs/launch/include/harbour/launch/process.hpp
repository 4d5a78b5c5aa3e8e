#pragma once
// Child processes that can never be left behind (a small pAntler / ros2 launch core).
//
// `process` owns one child started with fork/exec: its stdout and stderr are piped and re-printed
// line by line with a "[name] " prefix (or handed to a callback), the environment is the
// parent's plus the given additions, and the destructor stops it (SIGTERM, then SIGKILL after the
// grace period) and reaps it, whatever path leaves the scope (return, exception). The child also
// gets PR_SET_PDEATHSIG(SIGTERM), so even a parent killed with SIGKILL takes its children along.
// Everything the child needs (the executable's absolute path, argv, envp) is built before fork,
// so the child itself only makes async-signal-safe calls up to execve, which a multi-threaded
// parent requires. Waits are event-driven: each child has a pidfd (Linux 5.3 or later) that
// poll() reports readable when it exits.
//
// Thread-safety: the methods of a process (running(), wait_for(), wait(), signal(), stop(), ...)
// may be called from several threads at once; reaping and signalling are serialised by a mutex
// per process, so a signal never reaches a recycled pid. Moving or destroying one is for a single
// thread. Its output thread only reads the child's pipes and calls the sink (serialised by a mutex
// shared by every process). Once a call finds the child reaped, it also joins the output thread,
// so every line the child wrote has reached the sink: a sink must therefore never wait for a
// thread that uses the process (its owner, or a process_group's exit watcher).

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <sys/types.h>
#include <utility>
#include <vector>

namespace harbour::launch {

// A child could not be started (no such executable, not executable, fork failed).
class launch_error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct process_spec {
    std::string name; // prefix of every output line, and the name in messages
    std::string executable; // path; a bare name is looked up in our PATH (as execvp would)
    std::vector<std::string> args; // after argv[0]
    std::vector<std::pair<std::string, std::string>> env; // added to (or replacing in) ours
    // Added to the child's nice value before exec (0..19; positive: lower CPU priority). For a
    // process off the critical path, such as the logger of a lockstep campaign, so that on a
    // machine with few cores it yields to the processes the next step waits for.
    int nice = 0;
    // CPUs the child may run on (sched_setaffinity before exec); empty: ours. A lockstep
    // co-simulation on a two-core machine runs faster with the plant and the process it waits on
    // sharing a core (cosim_session's placement, docs/benchmarks.md).
    std::vector<int> cpus{};
};

// How a child ended.
struct exit_info {
    bool exited = false; // by exit(): `code` is its status
    int code = 0;
    int signal = 0; // killed by this signal when !exited
    bool success() const { return exited && code == 0; }
    std::string describe() const; // "exit 0", "exit 2", "killed by SIGKILL"
};

// Receives each output line of a child, without the newline. `is_stderr` tells the stream.
using line_sink
    = std::function<void(const std::string& name, bool is_stderr, const std::string& line)>;

// The default sink: "[name] line" to our stdout or stderr (whichever the child used).
line_sink prefixed_output();

class process {
public:
    // Starts the child. Throws launch_error when it cannot be started: a bare name found nowhere
    // in PATH fails before fork, and an exec failure is reported by the child through a
    // close-on-exec pipe, so a missing binary fails here, not later as an exit status 127.
    explicit process(const process_spec& spec, line_sink sink = prefixed_output());
    // Stops (grace 2 s) and reaps the child if it still runs; joins the output thread.
    ~process();
    process(process&&) noexcept;
    process& operator=(process&&) noexcept;
    process(const process&) = delete;
    process& operator=(const process&) = delete;

    pid_t pid() const;
    const std::string& name() const;

    // Non-blocking: true while the child has not exited (reaps it when it has).
    bool running();
    // How it ended, once it has (empty while it runs).
    std::optional<exit_info> exit_status();
    // Waits up to `timeout` for the child to exit on its own (poll() on its pidfd, no naps).
    std::optional<exit_info> wait_for(std::chrono::milliseconds timeout);
    // Waits as long as it takes.
    exit_info wait();
    // Sends a signal (no-op once reaped; never signals a recycled pid).
    void signal(int sig);
    // SIGTERM, wait up to `grace`, then SIGKILL; always reaps. Returns how it ended.
    exit_info stop(std::chrono::milliseconds grace = std::chrono::milliseconds(2000));

private:
    friend class process_group; // polls the pidfd
    struct impl;
    std::unique_ptr<impl> impl_;
};

// Several children started together and stopped together, in reverse order of start.
//
// Thread-safety: start(), children(), first_exited(), wait_any(), on_exit(), stop_all() and the
// destructor belong to one thread, the owner. The only other thread is the exit watcher that
// on_exit() starts; it reaps through the children's own mutexes, so the owner's calls on a
// process never race with it.
class process_group {
public:
    // How a child ended, as on_exit() reports it.
    using exit_callback = std::function<void(const std::string& name, const exit_info&)>;

    process_group();
    // Stops the exit watcher (no callback runs after that), then every child still running.
    ~process_group();
    process_group(const process_group&) = delete;
    process_group& operator=(const process_group&) = delete;

    process& start(const process_spec& spec, line_sink sink = prefixed_output());
    std::vector<std::unique_ptr<process>>& children() { return children_; }
    // The first child found not running, or nullptr. Never blocks.
    process* first_exited();
    // Blocks until a child exits, and returns it reaped (all its output delivered); a child
    // that exited earlier is returned at once, the earliest started first. Each child is
    // returned once: a later call waits for the others. Returns nullptr when `timeout` passes,
    // when `wake_fd` (if >= 0) becomes readable — e.g. common::shutdown_signals::wake_fd(), so
    // a signal wakes it — or at once when every child has already been returned. A child that
    // exits together with wake_fd's event wins. Does not read `wake_fd`.
    process* wait_any(std::chrono::nanoseconds timeout, int wake_fd = -1);
    // Starts one watcher thread that calls `fn(name, status)` once per child when it exits —
    // children started before or after this call alike — after it is reaped and its output
    // delivered. `fn` runs on the watcher thread, one call at a time; it may use the processes
    // (their methods are thread-safe) but not the group: hand the event to the owner's loop
    // (a flag, a pipe, a guard condition). An exception from `fn` is dropped. Reporting here is
    // independent of wait_any(). Call at most once (std::logic_error otherwise).
    void on_exit(exit_callback fn);
    void stop_all(std::chrono::milliseconds grace = std::chrono::milliseconds(2000));

private:
    struct watcher;
    void watch(watcher& w);
    std::vector<std::unique_ptr<process>> children_; // only start() changes it, under mutex_
    std::vector<bool> returned_; // by wait_any(); the owner's only
    std::mutex mutex_; // children_ against the watcher thread
    std::unique_ptr<watcher> watcher_;
};

// Resolves an executable name: a path with '/' is taken as is; a bare name is looked for in
// `dir` first (sibling programs of the running binary), then left to PATH.
std::string resolve_executable(const std::string& name, const std::string& dir);

} // namespace harbour::launch
