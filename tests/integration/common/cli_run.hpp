#pragma once
// Running the `harbour` CLI binary as a user would, for the CLI suites: the exit status and the
// text it wrote, plus the small text helpers their checks use. Three ways to run it, as the
// suites need them: argv with no shell (stdout and stderr into files), a shell command line
// under `timeout` (a hang fails instead of stalling), and a shell command line through popen
// (stdout only; the caller redirects stderr in the command).

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <system_error>
#include <unistd.h>
#include <vector>

namespace harbour::test {

struct cli_result {
    int status = -1; // exit status; -1 when it did not exit normally (or could not start)
    std::string out, err;
};

// The whole file as a string (empty when it cannot be read).
inline std::string slurp(const std::filesystem::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// `text` split at '\n' (no empty last line for a trailing newline).
inline std::vector<std::string> lines(const std::string& text)
{
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) {
        out.push_back(l);
    }
    return out;
}

// `s` as one POSIX shell word, single-quoted.
inline std::string quote(const std::string& s)
{
    std::string q = "'";
    for (const char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

// Runs `exe ARGS` with argv as given (no shell), stdout into `out_file` and stderr into
// `err_file` (both truncated), `env` entries ("NAME=value") added to the child's environment.
// The child is always waited for, so no process outlives the test. Everything but the
// environment is built before fork.
inline cli_result run_argv(const std::string& exe, const std::vector<std::string>& args,
    const std::filesystem::path& out_file, const std::filesystem::path& err_file,
    const std::vector<std::string>& env = {})
{
    std::vector<std::string> all{exe};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    std::vector<std::string> vars(env);
    const pid_t pid = ::fork();
    if (pid < 0) {
        ADD_FAILURE() << "fork failed for " << exe;
        return {};
    }
    if (pid == 0) {
        const int o = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int e = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (o < 0 || e < 0) {
            ::_exit(127);
        }
        ::dup2(o, 1);
        ::dup2(e, 2);
        for (auto& kv : vars) {
            ::putenv(kv.data());
        }
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    cli_result r;
    int wstatus = 0;
    EXPECT_EQ(::waitpid(pid, &wstatus, 0), pid);
    r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
    r.out = slurp(out_file);
    r.err = slurp(err_file);
    return r;
}

// Runs `exe ARGS` through the shell under `timeout -k 5 WALL_S` (status 124 when it had to stop
// it), stdin from /dev/null, stdout and stderr captured separately in `base`.out / `base`.err,
// which are removed afterwards.
inline cli_result run_with_timeout(const std::string& exe, const std::vector<std::string>& args,
    int wall_s, const std::filesystem::path& base)
{
    const std::string out_file = base.string() + ".out", err_file = base.string() + ".err";
    // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on literal + string.
    std::string cmd = "timeout -k 5 ";
    cmd.append(std::to_string(wall_s)).append(" ").append(quote(exe));
    for (const auto& a : args) {
        cmd.append(" ").append(quote(a));
    }
    cmd.append(" >").append(quote(out_file));
    cmd.append(" 2>").append(quote(err_file)).append(" </dev/null");
    const int raw = std::system(cmd.c_str());
    cli_result r;
    r.status = raw != -1 && WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = slurp(out_file);
    r.err = slurp(err_file);
    std::error_code ec;
    std::filesystem::remove(out_file, ec);
    std::filesystem::remove(err_file, ec);
    return r;
}

// Runs the shell command line `cmd` through popen and returns its exit status and stdout (`err`
// stays empty: the command line says where stderr goes).
inline cli_result run_shell(const std::string& cmd)
{
    cli_result r;
    std::FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) {
        return r;
    }
    std::array<char, 4096> buf{};
    std::size_t n = 0;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) {
        r.out.append(buf.data(), n);
    }
    const int st = ::pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

} // namespace harbour::test
