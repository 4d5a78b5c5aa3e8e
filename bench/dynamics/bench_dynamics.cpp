// Speed of the plant model and of `harbour simulate` as a whole process.
//
//   BM_rk4_step        plant_model::step(Δt = 0.1 s, 10 substeps) along a manoeuvring path;
//                      the "substeps" counter is RK4 substeps per second (bar: ≥ 5 million).
//   BM_derivative      one evaluation of the right-hand side of Eq. (1).
//   BM_harbour_simulate_200s  fork + exec of `harbour simulate` for the paper's longest docking
//                      (200 s of sim time, Δt 0.1 s, 10 substeps, a command schedule), wall time.

#include "harbour/dynamics/model.hpp"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using harbour::dynamics::command;
using harbour::dynamics::plant_model;
using harbour::dynamics::ship_params;
using harbour::dynamics::state;

constexpr double deg = std::numbers::pi / 180.0;

void BM_rk4_step(benchmark::State& bench)
{
    plant_model model{ship_params{}};
    state s{0.0, 0.0, 0.0, 1.0, 0.0, 0.0};
    const int substeps = static_cast<int>(bench.range(0));
    long long k = 0;
    for (auto _ : bench) {
        // Alternate the rudder every 30 s so the path stays a real manoeuvre, not a fixed point.
        const command c{((k / 300) % 2 == 0 ? 20.0 : -20.0) * deg, 600.0};
        s = model.step(s, c, {}, 0.1, substeps);
        benchmark::DoNotOptimize(s);
        ++k;
    }
    bench.counters["substeps"] = benchmark::Counter(
        static_cast<double>(bench.iterations()) * substeps, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_rk4_step)->Arg(10)->Arg(100);

void BM_derivative(benchmark::State& bench)
{
    plant_model model{ship_params{}};
    state s{1.0, 2.0, 0.3, 1.0, 0.1, 0.02};
    for (auto _ : bench) {
        benchmark::DoNotOptimize(s);
        auto d = model.derivative(s, {0.2, 600.0}, {});
        benchmark::DoNotOptimize(d);
    }
}
BENCHMARK(BM_derivative);

void BM_harbour_simulate_200s(benchmark::State& bench)
{
    namespace fs = std::filesystem;
    const fs::path dir
        = fs::temp_directory_path() / ("harbour_bench_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string commands = (dir / "docking.csv").string();
    const std::string out = (dir / "out.csv").string();
    // A docking-like schedule: accelerate, turn towards the berth, straighten, stop and coast.
    std::ofstream(commands) << "t,rudder_deg,rpm\n0,0,600\n20,15,600\n45,-5,600\n90,0,400\n"
                               "150,0,0\n";
    for (auto _ : bench) {
        const pid_t pid = ::fork();
        if (pid == 0) {
            if (std::freopen("/dev/null", "w", stderr) == nullptr) {
                ::_exit(127);
            }
            ::execl(HARBOUR_BIN, HARBOUR_BIN, "simulate", "--initial", "0,0,0", "--commands",
                commands.c_str(), "--duration", "200", "--out", out.c_str(),
                static_cast<char*>(nullptr));
            ::_exit(127);
        }
        int status = 0;
        ::waitpid(pid, &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
            bench.SkipWithError("harbour simulate failed");
            break;
        }
    }
    fs::remove_all(dir);
}
BENCHMARK(BM_harbour_simulate_200s)->Unit(benchmark::kMillisecond)->UseRealTime();

} // namespace
