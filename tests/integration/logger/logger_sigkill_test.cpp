// harbour-logger killed with SIGKILL at random moments under a producer that outpaces it
// (harbour::flood, domain 211), all on one log file: after every kill PRAGMA integrity_check is
// ok, every stored row is what was sent for its (vessel, run, step), each vessel's stream holds a
// prefix of what was written (no hole, only a lost tail), runs.steps / runs.gaps describe the
// committed rows, and every run the logger had reported LOGGED complete is whole. A last,
// restarted logger appends to the same file: new run ids continue after the largest, its runs
// are logged complete, and the runs the killed ones left without a verdict get one.
//
// HARBOUR_SIGKILL_SEED=N repeats a sequence of kill times; the seed and the times are printed.

#include "collected_process.hpp"
#include "harbour/flood/flood.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/logstore/reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
namespace hl = harbour::launch;
namespace ls = harbour::logstore;
namespace flood = harbour::flood;
using namespace std::chrono_literals;
using steady = std::chrono::steady_clock;

namespace {

constexpr int domain = 211;
constexpr int vessels = 4;
constexpr int max_kills = 10;
constexpr auto kill_budget = 55s; // kills start only within this much of the test's start
const std::string logger_exe = std::string(HARBOUR_BIN_DIR) + "/harbour-logger";

class logger_process : public harbour::test::collected_process {
public:
    logger_process(const std::string& db, const std::string& dds_config)
        : collected_process({"logger", logger_exe,
            {"--domain", std::to_string(domain), "--db", db, "--log-level", "warn"},
            {{"CYCLONEDDS_URI", dds_config}}})
    {
    }
};

std::string dds_config()
{
    const char* env = std::getenv("CYCLONEDDS_URI");
    return flood::campaign_dds_config(env != nullptr ? env : "", vessels);
}

std::uint32_t next_run_id(const std::string& db)
{
    if (!fs::exists(db)) {
        return 1;
    }
    return static_cast<std::uint32_t>(ls::reader(db).max_run_id()) + 1;
}

std::string describe(const flood::check_report& r)
{
    std::string out = "integrity " + r.integrity;
    for (const auto& p : r.problems) {
        out += "\n  " + p;
    }
    return out;
}

class logger_sigkill_random : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir_ = fs::temp_directory_path() / ("harbour-sigkill-" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

TEST_F(logger_sigkill_random, every_committed_sample_survives_and_a_restart_appends)
{
    const auto t_start = steady::now();
    std::uint64_t seed = std::random_device{}();
    if (const char* s = std::getenv("HARBOUR_SIGKILL_SEED"); s != nullptr && *s != '\0') {
        seed = std::strtoull(s, nullptr, 10);
    }
    std::printf("seed %llu (HARBOUR_SIGKILL_SEED=%llu repeats it)\n",
        static_cast<unsigned long long>(seed), static_cast<unsigned long long>(seed));
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> kill_ms(50, 2000); // after the flood starts
    std::uniform_int_distribution<int> run_steps(100, 600); // L of each run of a cycle

    const std::string db = (dir_ / "log.db").string();
    const std::string config = dds_config();
    std::vector<flood::ledger> ledgers;
    std::map<std::pair<std::string, std::uint32_t>, std::pair<std::int64_t, std::int64_t>> found;
    // Runs are numbered as a campaign numbers them, after the largest run id in the file. A run
    // of which nothing was committed (its START and samples all in the killed logger's open
    // batch) leaves no id behind, so the next producer uses its id again: it is dropped from
    // the ledger that sent it.
    const auto renumber = [&](std::uint32_t first_run) {
        for (auto& l : ledgers) {
            for (std::size_t v = 0; v < l.vessels.size(); ++v) {
                std::erase_if(l.vessels[v], [&](const flood::run_sent& r) {
                    if (r.run_id < first_run) {
                        return false;
                    }
                    const auto it
                        = found.find({flood::vessel_name(static_cast<int>(v) + 1), r.run_id});
                    const bool empty
                        = it == found.end() || (it->second.first == 0 && it->second.second == 0);
                    EXPECT_TRUE(empty)
                        << "run " << r.run_id << " has samples but is beyond the largest run id";
                    return true;
                });
            }
        }
    };
    int kills = 0;
    std::int64_t lost_total = 0;
    double stale_max_ms = 0;
    while (kills < max_kills && steady::now() - t_start < kill_budget) {
        flood::plan plan;
        plan.vessels = vessels;
        plan.first_run = next_run_id(db);
        renumber(plan.first_run);
        plan.runs = 0; // until the kill
        plan.last_step = run_steps(rng);
        const int kill_after = kill_ms(rng);

        logger_process logger(db, config);
        auto producer = std::make_unique<flood::producer>(domain, plan, config);
        ASSERT_TRUE(producer->wait_for_logger(20s)) << logger.output();
        std::thread flooding([&] { producer->run(); });
        const auto t_flood = steady::now();
        // What had been written when: to tell how old the newest committed sample is at the
        // kill.
        std::vector<std::pair<steady::time_point, std::int64_t>> written;
        while (steady::now() < t_flood + std::chrono::milliseconds(kill_after)) {
            written.emplace_back(steady::now(), producer->samples_written());
            std::this_thread::sleep_for(2ms);
        }
        logger.process().signal(SIGKILL);
        const auto killed_at = steady::now();
        const auto st = logger.process().wait_for(10s);
        producer->stop();
        flooding.join();
        ASSERT_TRUE(st.has_value());
        EXPECT_EQ(st->signal, SIGKILL) << st->describe() << "\n" << logger.output();
        const auto sent = producer->sent();
        const auto verdicts = producer->verdicts();
        producer.reset();
        ledgers.push_back(sent);
        ++kills;

        // Everything so far: what earlier loggers committed must be untouched too.
        const auto report = flood::check_log(db, ledgers);
        EXPECT_TRUE(report.ok()) << "kill " << kills << ": " << describe(report);
        EXPECT_EQ(report.bad_rows, 0);
        // A run reported on disk whole stays whole, whatever happens after.
        std::size_t whole = 0;
        std::int64_t committed = 0; // this cycle's samples in the file
        for (std::size_t v = 0; v < sent.vessels.size(); ++v) {
            for (const auto& r : sent.vessels[v]) {
                const std::pair<std::string, std::uint32_t> key{
                    flood::vessel_name(static_cast<int>(v) + 1), r.run_id};
                committed += report.found.at(key).first + report.found.at(key).second;
                const auto it = verdicts.find(key);
                if (it == verdicts.end() || !it->second) {
                    continue;
                }
                ++whole;
                const auto found = report.found.at(key);
                EXPECT_EQ(found.first, r.states) << key.first << " run " << r.run_id;
                EXPECT_EQ(found.second, r.commands) << key.first << " run " << r.run_id;
            }
        }
        lost_total += sent.samples() - committed;
        found = report.found;
        // The last moment at which no more had been written than is in the file.
        auto held_until = t_flood;
        for (const auto& [when, n] : written) {
            if (n <= committed) {
                held_until = when;
            }
        }
        const double stale_ms
            = std::chrono::duration<double, std::milli>(killed_at - held_until).count();
        stale_max_ms = std::max(stale_max_ms, stale_ms);
        std::printf("kill %d: SIGKILL %d ms into the flood (%.0f ms measured), runs of %lld "
                    "steps from run %u; sent %lld samples, committed %lld, lost tail %lld (the "
                    "log holds what was written up to %.0f ms before the kill); %zu runs "
                    "reported LOGGED complete, all whole\n",
            kills, kill_after,
            std::chrono::duration<double, std::milli>(killed_at - t_flood).count(),
            static_cast<long long>(plan.last_step), plan.first_run,
            static_cast<long long>(sent.samples()), static_cast<long long>(committed),
            static_cast<long long>(sent.samples() - committed), stale_ms, whole);
        std::fflush(stdout);
        if (HasFailure()) {
            return; // the file is what the next cycle would build on
        }
    }
    ASSERT_GE(kills, 3) << "too few kills fit in the time budget";

    // A logger restarted on the same file: appends, numbers on, decides what was left open.
    flood::plan plan;
    plan.vessels = vessels;
    plan.first_run = next_run_id(db);
    renumber(plan.first_run);
    plan.runs = 2;
    plan.last_step = 300;
    {
        logger_process logger(db, config);
        flood::producer producer(domain, plan, config);
        ASSERT_TRUE(producer.wait_for_logger(20s)) << logger.output();
        producer.run();
        // Every run of this producer logged complete (the verdicts on the killed loggers' runs
        // come too, and are not counted here).
        auto mine = [&] {
            std::size_t n = 0;
            for (const auto& [key, complete] : producer.verdicts()) {
                n += key.second >= plan.first_run && complete ? 1 : 0;
            }
            return n;
        };
        const auto until = steady::now() + 30s;
        while (
            mine() < static_cast<std::size_t>(plan.vessels * plan.runs) && steady::now() < until) {
            std::this_thread::sleep_for(50ms);
        }
        EXPECT_EQ(mine(), static_cast<std::size_t>(plan.vessels * plan.runs)) << logger.output();
        ledgers.push_back(producer.sent());
        logger.process().signal(SIGTERM);
        const auto st = logger.process().wait_for(20s);
        ASSERT_TRUE(st.has_value());
        EXPECT_TRUE(st->success()) << st->describe() << "\n" << logger.output();
    }

    const auto report = flood::check_log(db, ledgers);
    EXPECT_TRUE(report.ok()) << describe(report);
    const ls::reader log(db);
    EXPECT_EQ(log.integrity_check(), "ok");
    EXPECT_EQ(log.max_run_id(), static_cast<std::int64_t>(plan.first_run) + plan.runs - 1);
    std::map<std::pair<std::string, std::uint32_t>, flood::run_sent> sent_runs;
    for (const auto& l : ledgers) {
        for (std::size_t v = 0; v < l.vessels.size(); ++v) {
            for (const auto& r : l.vessels[v]) {
                sent_runs[{flood::vessel_name(static_cast<int>(v) + 1), r.run_id}] = r;
            }
        }
    }
    std::size_t decided = 0, incomplete = 0;
    for (const auto& r : log.runs()) {
        const std::pair<std::string, std::uint32_t> key{
            r.vessel_id, static_cast<std::uint32_t>(r.run_id)};
        if (r.run_id >= plan.first_run) {
            // The restarted logger's own runs: whole, judged complete.
            EXPECT_EQ(r.complete, std::optional<bool>(true)) << key.first << " run " << r.run_id;
            EXPECT_EQ(report.found.at(key).first, plan.last_step + 1);
            EXPECT_EQ(report.found.at(key).second, plan.last_step);
            continue;
        }
        if (r.outcome) {
            // Ended before a kill: the restarted logger gave the verdict a killed one could not,
            // and it is right: complete exactly when the START and every sample sent are in.
            EXPECT_TRUE(r.complete.has_value()) << key.first << " run " << r.run_id;
            ++decided;
            incomplete += r.complete == std::optional<bool>(false) ? 1 : 0;
            const auto& sent = sent_runs.at(key);
            const auto& got = report.found.at(key);
            const bool whole = r.mode == "lockstep" && got.first == sent.states
                && got.second == sent.commands && sent.ended;
            EXPECT_EQ(r.complete.value_or(!whole), whole)
                << key.first << " run " << r.run_id << ": " << r.complete_detail.value_or("");
        }
    }
    std::printf("restart: runs %u..%u of %d vessels logged complete after %d kills (%lld "
                "samples lost in tails, at most %.0f ms of writing); the file holds %lld states "
                "and %lld commands, %zu runs ended before a kill are judged (%zu incomplete); "
                "%.1f s in all\n",
        plan.first_run, plan.first_run + static_cast<std::uint32_t>(plan.runs) - 1, vessels, kills,
        static_cast<long long>(lost_total), stale_max_ms, static_cast<long long>(report.states),
        static_cast<long long>(report.commands), decided, incomplete,
        std::chrono::duration<double>(steady::now() - t_start).count());
}

} // namespace
