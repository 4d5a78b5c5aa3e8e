// What one WaveForce costs the wave provider: evaluate() of each model for a moving ship.

#include "harbour/waves/models.hpp"

#include <benchmark/benchmark.h>

#include <sstream>

namespace {

namespace waves = harbour::waves;

void run(benchmark::State& state, const waves::wave_model& m)
{
    long long k = 0;
    for (auto _ : state) {
        const double t = 0.1 * static_cast<double>(k++);
        auto r = m.evaluate({0.8 * t, 0.3 * t, 0.26}, {0.9, 0.02, 0.001},
            harbour::common::sim_time(harbour::common::sim_duration::from_seconds(t)));
        benchmark::DoNotOptimize(r);
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_regular(benchmark::State& state)
{
    const waves::regular_waves m(waves::wave_params{}, {});
    run(state, m);
}
BENCHMARK(BM_regular);

void BM_table(benchmark::State& state)
{
    std::stringstream csv;
    std::vector<double> betas, lambdas;
    for (int b = 0; b < 360; b += 5) {
        betas.push_back(b);
    }
    for (int i = 0; i <= 35; ++i) {
        lambdas.push_back(0.25 + 0.05 * i);
    }
    waves::write_regular_table(csv, {}, 0.5, 0.0, betas, lambdas);
    const waves::table_waves m(waves::wave_params{}, {}, waves::force_table::parse(csv, "bench"));
    run(state, m);
}
BENCHMARK(BM_table);

void BM_irregular(benchmark::State& state)
{
    waves::wave_params p;
    p.model = "irregular";
    p.components = static_cast<int>(state.range(0));
    const waves::irregular_waves m(p, {});
    run(state, m);
}
BENCHMARK(BM_irregular)->Arg(64)->Arg(256);

} // namespace
