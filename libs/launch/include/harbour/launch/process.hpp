#pragma once
// Child processes that can never be left behind (a small pAntler / ros2 launch core).
//
// `process` owns one child started with fork/exec: its stdout and stderr are piped and re-printed
// line by line with a "[name] " prefix (or handed to a callback), the environment is the
// parent's plus the given additions, and the destructor stops it (SIGTERM, then SIGKILL after the
// grace period) and reaps it, whatever path leaves the scope (return, exception). The child also
// gets PR_SET_PDEATHSIG(SIGTERM), so even a parent killed with SIGKILL takes its children along.
//
// Thread-safety: a process object is used from one thread; its output thread only reads the
// child's pipes and calls the sink (serialised by a mutex shared by every process). Once a call
// (running(), wait(), stop(), ...) finds the child reaped, it also joins the output thread, so
// every line the child wrote has reached the sink: a sink must therefore never wait for the
// thread that owns the process.

#include <chrono>
#include <functional>
#include <memory>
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
    std::string executable; // path; a bare name is looked up in PATH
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
    // Starts the child. Throws launch_error when it cannot be started (the exec failure is
    // reported by the child through a close-on-exec pipe, so a missing binary fails here, not
    // later as an exit status 127).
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
    // Waits up to `timeout` for the child to exit on its own.
    std::optional<exit_info> wait_for(std::chrono::milliseconds timeout);
    // Waits as long as it takes.
    exit_info wait();
    // Sends a signal (no-op once reaped; never signals a recycled pid).
    void signal(int sig);
    // SIGTERM, wait up to `grace`, then SIGKILL; always reaps. Returns how it ended.
    exit_info stop(std::chrono::milliseconds grace = std::chrono::milliseconds(2000));

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

// Several children started together and stopped together, in reverse order of start.
class process_group {
public:
    process_group() = default;
    ~process_group(); // stops every child still running
    process_group(const process_group&) = delete;
    process_group& operator=(const process_group&) = delete;

    process& start(const process_spec& spec, line_sink sink = prefixed_output());
    std::vector<std::unique_ptr<process>>& children() { return children_; }
    // The first child found not running, or nullptr.
    process* first_exited();
    void stop_all(std::chrono::milliseconds grace = std::chrono::milliseconds(2000));

private:
    std::vector<std::unique_ptr<process>> children_;
};

// Resolves an executable name: a path with '/' is taken as is; a bare name is looked for in
// `dir` first (sibling programs of the running binary), then left to PATH.
std::string resolve_executable(const std::string& name, const std::string& dir);

} // namespace harbour::launch
