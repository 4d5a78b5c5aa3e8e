// harbour-bench-logger-flood: the logger's ceiling (docs/benchmarks.md, "The logger under load").
//
//   harbour-bench-logger-flood [--domain 210] [--vessels 8] [--runs 8] [--steps 2000]
//       [--logger PATH] [--batch-ms 100] [--drain-ms 5] [--no-batch] [--hold-ms 0] [--keep DIR]
//
// 1. Starts harbour-logger on a fresh file and floods it (harbour::flood::producer): per vessel
//    and run a START, states 0..L and commands 0..L-1 with the plant's and pilot's QoS, as fast
//    as the logger's readers acknowledge. The logger's rate is the samples over the wall time
//    from the first write to the last run's LOGGED verdict (every run on disk, judged).
// 2. SIGTERM; the log is checked row by row against what was sent (harbour::flood::check_log),
//    with PRAGMA integrity_check.
// 3. SQLite alone, in the same run: the same rows, in the same order, into a fresh file with the
//    logger's schema (copied from the log), WAL and synchronous NORMAL, through the logger's own
//    INSERT statements prepared once, in transactions of 4096 rows (the logger's batch).
// 4. The ratio of the two, and each side's CPU (the logger's per thread).
//
// --no-batch: without write batching (a datagram per sample, as one plant per vessel sends).
// --hold-ms: pause between discovery and the flood, printing the logger's pid (to attach perf).
//
// Exit status 0 when every sample was stored intact, 1 when not, 2 on a bad flag.

#include "harbour/flood/flood.hpp"

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/launch/process.hpp"

#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using steady = std::chrono::steady_clock;

namespace {

constexpr int batch_rows = 4096; // the logger's writer_options::batch_samples
constexpr double nominal_rate = 20.0; // one boat at 10 Hz: a state and a command per step (1/s)

std::string fmt_seconds(double s)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f s", s);
    return buf;
}

double seconds_since(steady::time_point t0)
{
    return std::chrono::duration<double>(steady::now() - t0).count();
}

// A sqlite3 call that must succeed.
void ok(sqlite3* db, int rc, const char* what)
{
    if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW) {
        throw std::runtime_error(std::string(what) + ": " + sqlite3_errmsg(db));
    }
}

void exec(sqlite3* db, const std::string& sql)
{
    char* err = nullptr;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
        const std::string msg = err != nullptr ? err : "?";
        sqlite3_free(err);
        throw std::runtime_error(sql.substr(0, 40) + ": " + msg);
    }
}

double thread_cpu_now()
{
    timespec ts{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct timing {
    double wall = 0, cpu = 0; // s
};

// SQLite alone: every row of `plan` (in the producer's order) into a fresh `path` with the
// tables of `log`. Returns the wall and CPU time of the inserts.
timing sqlite_alone(const std::string& log, const std::string& path, const harbour::flood::plan& p)
{
    sqlite3* src = nullptr;
    sqlite3* db = nullptr;
    std::string schema;
    ok(src, sqlite3_open_v2(log.c_str(), &src, SQLITE_OPEN_READONLY, nullptr), log.c_str());
    {
        sqlite3_stmt* q = nullptr;
        ok(src,
            sqlite3_prepare_v2(src,
                "SELECT sql FROM sqlite_master WHERE type = 'table' AND name IN ('states', "
                "'commands')",
                -1, &q, nullptr),
            "schema");
        while (sqlite3_step(q) == SQLITE_ROW) {
            schema += reinterpret_cast<const char*>(sqlite3_column_text(q, 0));
            schema += ";\n";
        }
        sqlite3_finalize(q);
    }
    sqlite3_close(src);
    ok(db, sqlite3_open(path.c_str(), &db), path.c_str());
    exec(db, "PRAGMA journal_mode = WAL");
    exec(db, "PRAGMA synchronous = NORMAL");
    exec(db, schema);
    sqlite3_stmt* ins_state = nullptr;
    sqlite3_stmt* ins_command = nullptr;
    // The logger's statements (libs/logstore writer.cpp).
    ok(db,
        sqlite3_prepare_v2(db,
            "INSERT OR IGNORE INTO states (vessel_id, run_id, step, t, x, y, psi, u, v, r, "
            "valid, lat_deg, lon_deg, fix_quality, measured_ns, h_accuracy_m, datum_lat_deg, "
            "datum_lon_deg) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            -1, &ins_state, nullptr),
        "prepare states");
    ok(db,
        sqlite3_prepare_v2(db,
            "INSERT OR IGNORE INTO commands (vessel_id, run_id, step, t, rudder, rpm, source) "
            "VALUES (?, ?, ?, ?, ?, ?, ?)",
            -1, &ins_command, nullptr),
        "prepare commands");
    std::vector<std::string> names;
    for (int v = 1; v <= p.vessels; ++v) {
        names.push_back(harbour::flood::vessel_name(v));
    }
    int in_batch = 0;
    const auto row_done = [&] {
        if (++in_batch == batch_rows) {
            exec(db, "COMMIT; BEGIN");
            in_batch = 0;
        }
    };
    const auto t0 = steady::now();
    const double cpu0 = thread_cpu_now();
    exec(db, "BEGIN");
    for (int r = 0; r < p.runs; ++r) {
        const std::uint32_t run = p.first_run + static_cast<std::uint32_t>(r);
        for (std::int64_t k = 0; k <= p.last_step; ++k) {
            for (int v = 1; v <= p.vessels; ++v) {
                const auto& name = names[static_cast<std::size_t>(v - 1)];
                const auto s = harbour::flood::state_sample(v, run, k);
                sqlite3_bind_text(ins_state, 1, name.c_str(), -1, SQLITE_STATIC);
                sqlite3_bind_int64(ins_state, 2, s.run_id);
                sqlite3_bind_int64(ins_state, 3, s.step);
                sqlite3_bind_double(ins_state, 4, s.t);
                sqlite3_bind_double(ins_state, 5, s.x);
                sqlite3_bind_double(ins_state, 6, s.y);
                sqlite3_bind_double(ins_state, 7, s.psi);
                sqlite3_bind_double(ins_state, 8, s.u);
                sqlite3_bind_double(ins_state, 9, s.v);
                sqlite3_bind_double(ins_state, 10, s.r);
                sqlite3_bind_int64(ins_state, 11, s.valid);
                for (int c = 12; c <= 14; ++c) {
                    sqlite3_bind_null(ins_state, c);
                }
                sqlite3_bind_int64(ins_state, 15, s.measured_ns);
                sqlite3_bind_double(ins_state, 16, s.h_accuracy_m);
                sqlite3_bind_null(ins_state, 17);
                sqlite3_bind_null(ins_state, 18);
                ok(db, sqlite3_step(ins_state), "insert state");
                sqlite3_reset(ins_state);
                row_done();
                if (k == p.last_step) {
                    continue;
                }
                const auto c = harbour::flood::command_sample(v, run, k);
                sqlite3_bind_text(ins_command, 1, name.c_str(), -1, SQLITE_STATIC);
                sqlite3_bind_int64(ins_command, 2, c.run_id);
                sqlite3_bind_int64(ins_command, 3, c.step);
                sqlite3_bind_double(ins_command, 4, c.t);
                sqlite3_bind_double(ins_command, 5, c.rudder);
                sqlite3_bind_double(ins_command, 6, c.rpm);
                sqlite3_bind_text(ins_command, 7, "PILOT", -1, SQLITE_STATIC);
                ok(db, sqlite3_step(ins_command), "insert command");
                sqlite3_reset(ins_command);
                row_done();
            }
        }
    }
    exec(db, "COMMIT");
    const timing took{seconds_since(t0), thread_cpu_now() - cpu0};
    sqlite3_finalize(ins_state);
    sqlite3_finalize(ins_command);
    sqlite3_close(db);
    return took;
}

std::string self_dir()
{
    std::error_code ec;
    const auto exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? std::string(".") : exe.parent_path().string();
}

// CPU time (user + system, s) in a /proc/.../stat file, and the name it gives; -1 when it cannot
// be read.
std::pair<std::string, double> stat_cpu(const std::string& path)
{
    std::ifstream f(path);
    std::string line;
    if (!std::getline(f, line) || line.rfind(')') == std::string::npos) {
        return {"", -1};
    }
    // The name is in parentheses (it may hold blanks); the fields after it start at field 3.
    const auto open = line.find('(');
    const auto close = line.rfind(')');
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    unsigned long long utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
        if (i == 14) {
            utime = std::stoull(field);
        } else if (i == 15) {
            stime = std::stoull(field);
        }
    }
    return {line.substr(open + 1, close - open - 1),
        static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK))};
}

double cpu_seconds(pid_t pid)
{
    return stat_cpu("/proc/" + std::to_string(pid) + "/stat").second;
}

// CPU time (s) of each thread of a process, summed by thread name.
std::map<std::string, double> thread_cpu(pid_t pid)
{
    std::map<std::string, double> out;
    std::error_code ec;
    for (const auto& t : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
        const auto [name, cpu] = stat_cpu((t.path() / "stat").string());
        if (cpu >= 0) {
            out[name] += cpu;
        }
    }
    return out;
}

std::string load_average()
{
    std::ifstream f("/proc/loadavg");
    std::string a, b, c;
    f >> a >> b >> c;
    return a + " " + b + " " + c;
}

int bench(int argc, char** argv)
{
    int domain = 210;
    harbour::flood::plan plan;
    std::string logger = harbour::launch::resolve_executable("harbour-logger", self_dir());
    std::string batch_ms = "100", drain_ms = "5";
    long long hold_ms = 0;
    std::string keep;
    bool batch = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                throw harbour::common::input_error(a + ": missing value");
            }
            return argv[++i];
        };
        if (a == "--domain") {
            domain = static_cast<int>(harbour::common::parse_integer(next(), a, 0, 232));
        } else if (a == "--vessels") {
            plan.vessels = static_cast<int>(harbour::common::parse_integer(next(), a, 1, 64));
        } else if (a == "--runs") {
            plan.runs = static_cast<int>(harbour::common::parse_integer(next(), a, 1, 10'000));
        } else if (a == "--steps") {
            plan.last_step = harbour::common::parse_integer(next(), a, 1, 10'000'000);
        } else if (a == "--logger") {
            logger = next();
        } else if (a == "--batch-ms") {
            batch_ms = std::to_string(harbour::common::parse_integer(next(), a, 1, 60'000));
        } else if (a == "--drain-ms") {
            drain_ms = std::to_string(harbour::common::parse_integer(next(), a, 0, 1'000));
        } else if (a == "--hold-ms") {
            hold_ms = harbour::common::parse_integer(next(), a, 0, 600'000);
        } else if (a == "--no-batch") {
            batch = false;
        } else if (a == "--keep") {
            keep = next();
        } else {
            throw harbour::common::input_error("unknown argument '" + a + "'");
        }
    }
    if (::access(logger.c_str(), X_OK) != 0) {
        throw harbour::common::input_error("--logger " + logger + ": not an executable");
    }
    // A campaign's network configuration (flood::campaign_dds_config); --no-batch: without
    // write batching, as one plant process per vessel would send.
    std::string base;
    if (const char* env = std::getenv("CYCLONEDDS_URI"); env != nullptr && *env != '\0') {
        base = env;
    } else {
        base = "file://"
            + harbour::config::find_share_file("dds/cyclonedds-loopback.xml", self_dir());
    }
    const std::string uri = harbour::flood::campaign_dds_config(base, batch ? plan.vessels : 1);
    std::string dir_template = (fs::temp_directory_path() / "harbour-flood-XXXXXX").string();
    if (::mkdtemp(dir_template.data()) == nullptr) {
        throw std::runtime_error("cannot make a temporary directory");
    }
    const fs::path dir = dir_template;
    struct remove_dir {
        fs::path p;
        ~remove_dir()
        {
            std::error_code ec;
            fs::remove_all(p, ec);
        }
    } cleanup{dir};
    const std::string db = (dir / "log.db").string();

    std::printf("flood: %u cores, load %s; %d vessels x %d runs, states 0..%lld and commands "
                "0..%lld per run, domain %d, write batching %s\n",
        std::thread::hardware_concurrency(), load_average().c_str(), plan.vessels, plan.runs,
        static_cast<long long>(plan.last_step), static_cast<long long>(plan.last_step - 1), domain,
        batch && plan.vessels > 1 ? "on" : "off");
    std::fflush(stdout);

    std::mutex out_m;
    std::vector<std::string> logger_out;
    harbour::launch::process proc(
        {"logger", logger,
            {"--db", db, "--domain", std::to_string(domain), "--log-level", "info", "--batch-ms",
                batch_ms, "--drain-ms", drain_ms},
            {{"CYCLONEDDS_URI", uri}}},
        [&](const std::string&, bool, const std::string& line) {
            std::lock_guard lock(out_m);
            logger_out.push_back(line);
        });
    harbour::flood::producer producer(domain, plan, uri);
    if (!producer.wait_for_logger(std::chrono::seconds(20))) {
        std::fprintf(stderr,
            "harbour-bench-logger-flood: the logger's readers were not matched "
            "within 20 s\n");
        return 1;
    }
    if (hold_ms > 0) {
        std::printf("logger pid %d; flooding in %lld ms\n", static_cast<int>(proc.pid()), hold_ms);
        std::fflush(stdout);
        std::this_thread::sleep_for(std::chrono::milliseconds(hold_ms));
    }
    // A logger that dies would leave the producer waiting for acknowledgements for ever.
    std::atomic<bool> produced{false};
    std::thread watchdog([&] {
        while (!produced.load()) {
            if (!proc.running()) {
                producer.stop();
                return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    });
    const double logger_cpu0 = cpu_seconds(proc.pid());
    const auto logger_threads0 = thread_cpu(proc.pid());
    const double self_cpu0 = cpu_seconds(::getpid());
    const auto t0 = steady::now();
    producer.run();
    const double written_s = seconds_since(t0);
    produced.store(true);
    watchdog.join();
    const auto runs = static_cast<std::size_t>(plan.vessels) * static_cast<std::size_t>(plan.runs);
    const bool all_logged = producer.wait_for_verdicts(runs, std::chrono::seconds(120));
    const double logged_s = seconds_since(t0);
    const double logger_cpu = cpu_seconds(proc.pid()) - logger_cpu0;
    auto logger_threads = thread_cpu(proc.pid());
    for (const auto& [name, cpu] : logger_threads0) {
        logger_threads[name] -= cpu;
    }
    const double self_cpu = cpu_seconds(::getpid()) - self_cpu0;
    proc.signal(SIGTERM);
    const auto st = proc.wait_for(std::chrono::seconds(30));
    const auto verdicts = producer.verdicts();
    std::size_t complete = 0;
    for (const auto& [key, whole] : verdicts) {
        (void)key;
        complete += whole ? 1 : 0;
    }
    const auto sent = producer.sent();
    const auto report = harbour::flood::check_log(db, {sent});
    const double rate = static_cast<double>(sent.samples()) / logged_s;
    std::printf("logger: %lld samples (%lld states, %lld commands) written in %.3f s (%lld "
                "writes had to wait for acknowledgements, %.3f s in all), every run "
                "logged in %.3f s: %.0f samples/s = %.0fx one boat at 10 Hz; verdicts %zu/%zu "
                "complete; stored %lld/%lld, %lld bad rows, integrity %s; logger %s\n",
        static_cast<long long>(sent.samples()), static_cast<long long>(sent.states),
        static_cast<long long>(sent.commands), written_s, static_cast<long long>(sent.refused),
        sent.waited_s, logged_s, rate, rate / nominal_rate, complete, runs,
        static_cast<long long>(report.states + report.commands),
        static_cast<long long>(sent.samples()), static_cast<long long>(report.bad_rows),
        report.integrity.c_str(), st ? st->describe().c_str() : "did not stop in 30 s");
    {
        std::lock_guard lock(out_m);
        // Its warnings and errors, and its summary (commits, duplicates); not a line per run.
        for (const auto& line : logger_out) {
            if (line.find("[info]") == std::string::npos
                || line.find(" commits to ") != std::string::npos) {
                std::printf("  [logger] %s\n", line.c_str());
            }
        }
    }
    std::string threads;
    for (const auto& [name, cpu] : logger_threads) {
        if (cpu >= 0.005) {
            threads += (threads.empty() ? "" : ", ") + name + " " + fmt_seconds(cpu);
        }
    }
    std::printf("cpu while flooding: logger %.2f s (%.0f%% of one core; %s), producer %.2f s "
                "(%.0f%%); logger %.2f us per sample\n",
        logger_cpu, 100 * logger_cpu / logged_s, threads.c_str(), self_cpu,
        100 * self_cpu / logged_s, 1e6 * logger_cpu / static_cast<double>(sent.samples()));
    for (const auto& p : report.problems) {
        std::printf("  problem: %s\n", p.c_str());
    }
    const auto raw = sqlite_alone(db, (dir / "raw.db").string(), plan);
    const double raw_rate = static_cast<double>(sent.samples()) / raw.wall;
    std::printf("sqlite alone: the same %lld rows in %.3f s: %.0f rows/s (%d-row transactions); "
                "%.2f s CPU, %.2f us per row\n",
        static_cast<long long>(sent.samples()), raw.wall, raw_rate, batch_rows, raw.cpu,
        1e6 * raw.cpu / static_cast<double>(sent.samples()));
    const double ratio = rate / raw_rate;
    std::printf("logger / sqlite: %.2f (bar 0.50: %s)\n", ratio, ratio >= 0.5 ? "met" : "NOT met");
    if (!keep.empty()) {
        fs::create_directories(keep);
        fs::copy_file(db, fs::path(keep) / "log.db", fs::copy_options::overwrite_existing);
    }
    const bool intact = all_logged && complete == runs && report.ok()
        && report.states + report.commands == sent.samples() && st && st->success();
    return intact ? 0 : 1;
}

} // namespace

int main(int argc, char** argv)
{
    try {
        return bench(argc, argv);
    } catch (const harbour::common::input_error& e) {
        std::fprintf(stderr, "harbour-bench-logger-flood: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "harbour-bench-logger-flood: %s\n", e.what());
        return 1;
    }
}
