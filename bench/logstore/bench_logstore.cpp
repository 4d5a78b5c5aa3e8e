// What the logger's database costs per sample (docs/benchmarks.md, "Logstore"): a lockstep
// run's worth of ShipState + ShipCommand rows written through logstore::writer with its default
// batching, and the export query reading them back. The log lives in /tmp (tmpfs or disk, as the
// machine has it); each iteration writes a fresh run into the same growing file.

#include "harbour/logstore/reader.hpp"
#include "harbour/logstore/writer.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <unistd.h>

namespace {

namespace ls = harbour::logstore;

std::string bench_db(const char* name)
{
    const auto p = std::filesystem::temp_directory_path()
        / ("harbour-bench-" + std::string(name) + "-" + std::to_string(::getpid()) + ".db");
    for (const char* suffix : {"", "-wal", "-shm"}) {
        std::filesystem::remove(p.string() + suffix);
    }
    return p.string();
}

void remove_db(const std::string& p)
{
    for (const char* suffix : {"", "-wal", "-shm"}) {
        std::filesystem::remove(p + suffix);
    }
}

// One run of `steps` steps: a state and a command per step, then the terminal event.
void write_run(ls::writer& w, std::int64_t id, std::int64_t steps)
{
    ls::run_info r;
    r.run_id = id;
    r.vessel_id = "boat1";
    r.condition = "calm";
    r.commander = "pilot";
    r.mode = "lockstep";
    w.begin_run(r);
    for (std::int64_t k = 0; k <= steps; ++k) {
        const double t = 0.1 * static_cast<double>(k);
        w.add_state({id, k, t, t, 0.5 * t, 0.01 * t, 3.0, 0.1, 0.01});
        if (k < steps) {
            w.add_command({id, k, t, 0.1, 600.0, "PILOT"});
        }
    }
    w.add_event({id, "DOCKED", steps - 1, 0.1 * static_cast<double>(steps - 1), 0, 0, 0, 0, 0, 0,
        "pilot", ""});
}

void BM_write_run(benchmark::State& state)
{
    const auto steps = state.range(0);
    const auto db = bench_db("write");
    {
        ls::writer w(db);
        std::int64_t id = 0;
        for (auto _ : state) {
            write_run(w, ++id, steps);
        }
        w.flush();
    }
    remove_db(db);
    // Rows: a state and a command per step (the run row and events are noise).
    state.SetItemsProcessed(state.iterations() * 2 * steps);
    state.counters["steps/s"] = benchmark::Counter(
        static_cast<double>(state.iterations() * steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_write_run)->Arg(2000)->Unit(benchmark::kMillisecond);

void BM_read_steps(benchmark::State& state)
{
    const auto steps = state.range(0);
    const auto db = bench_db("read");
    {
        ls::writer w(db);
        for (std::int64_t id = 1; id <= 13; ++id) {
            write_run(w, id, steps);
        }
    }
    {
        const ls::reader r(db);
        std::int64_t id = 0;
        for (auto _ : state) {
            benchmark::DoNotOptimize(r.steps(id % 13 + 1));
            ++id;
        }
    }
    remove_db(db);
    state.SetItemsProcessed(state.iterations() * steps);
}
BENCHMARK(BM_read_steps)->Arg(2000)->Unit(benchmark::kMillisecond);

} // namespace
