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
#include <initializer_list>
#include <sstream>
#include <string>
#include <sys/file.h>
#include <sys/stat.h>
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

// `exit N` with both streams, for a failed check's message.
inline std::string describe(const cli_result& r)
{
    return "exit " + std::to_string(r.status) + "\nstdout:\n" + r.out + "\nstderr:\n" + r.err;
}

// Files a suite builds once per build tree (a campaign log, a model trained on it) and shares
// between its tests, which ctest runs in processes of their own, side by side: the first to come
// builds them under an exclusive lock, the others wait for it and reuse them. A stamp of the
// binaries that make them (size and mtime) makes a rebuilt binary rebuild them.
//
//     built_once once(dir, bin_dir, {"harbour", "harbour-plant"}, {db, model});
//     if (once.stale()) { once.clear(); ... build db and model ...; once.done(); }
class built_once {
public:
    built_once(const std::filesystem::path& dir, const std::filesystem::path& bin_dir,
        std::initializer_list<const char*> makers, std::vector<std::filesystem::path> files)
        : dir_(dir)
        , files_(std::move(files))
    {
        std::filesystem::create_directories(dir_);
        const auto lock_file = dir_.parent_path() / (dir_.filename().string() + ".lock");
        fd_ = ::open(lock_file.c_str(), O_CREAT | O_RDWR, 0644);
        EXPECT_GE(fd_, 0) << lock_file;
        if (fd_ >= 0) {
            EXPECT_EQ(::flock(fd_, LOCK_EX), 0) << lock_file;
        }
        for (const char* exe : makers) {
            struct stat st { };
            const auto p = bin_dir / exe;
            ::stat(p.c_str(), &st);
            stamp_ += std::string(exe) + " " + std::to_string(st.st_size) + " "
                + std::to_string(st.st_mtim.tv_sec) + "\n";
        }
    }
    built_once(const built_once&) = delete;
    built_once& operator=(const built_once&) = delete;
    ~built_once()
    {
        if (fd_ >= 0) {
            ::flock(fd_, LOCK_UN);
            ::close(fd_);
        }
    }

    // Whether the files must be (re)built: one is missing, or a maker changed since done().
    bool stale() const
    {
        for (const auto& f : files_) {
            if (!std::filesystem::exists(f)) {
                return true;
            }
        }
        return slurp(dir_ / "stamp") != stamp_;
    }
    // Removes the files (a log with its -wal and -shm) and the stamp.
    void clear() const
    {
        std::error_code ec;
        for (const auto& f : files_) {
            for (const char* ext : {"", "-wal", "-shm"}) {
                std::filesystem::remove(f.string() + ext, ec);
            }
        }
        std::filesystem::remove(dir_ / "stamp", ec);
    }
    // The files are built: the stamp says by which binaries.
    void done() const { std::ofstream(dir_ / "stamp") << stamp_; }

private:
    std::filesystem::path dir_;
    std::vector<std::filesystem::path> files_;
    std::string stamp_;
    int fd_ = -1;
};

} // namespace harbour::test
