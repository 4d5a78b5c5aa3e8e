// Ten training epochs of the paper's networks per kernel level (docs/benchmarks.md, "ANN
// trainer"): ann::train on synthetic data shaped like a calm campaign (3 inputs, 2 outputs,
// standardised), reported per 200-sample batch. The levels give bit-identical weights; only the
// time differs.

#include "harbour/ann/fit.hpp"
#include "harbour/ann/isa.hpp"
#include "harbour/ann/random.hpp"
#include "harbour/ann/train.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

namespace ann = harbour::ann;

namespace {

constexpr int samples = 4000; // 20 batches per epoch
constexpr int epochs = 10;

const ann::prepared_data& data()
{
    static const ann::prepared_data d = [] {
        ann::rng r(1);
        ann::split_data s;
        s.x_train.resize(3, samples);
        s.y_train.resize(2, samples);
        for (int j = 0; j < samples; ++j) {
            for (int i = 0; i < 3; ++i) {
                s.x_train(i, j) = r.uniform(-1.7, 1.7);
            }
            s.y_train(0, j) = std::sin(s.x_train(0, j)) * std::cos(s.x_train(1, j));
            s.y_train(1, j) = s.x_train(0, j) * s.x_train(2, j);
        }
        return ann::prepare(s);
    }();
    return d;
}

// Args: level index (0 best … last baseline), activation, layers, width.
void BM_epoch(benchmark::State& state)
{
    const auto levels = ann::runnable_kernel_isas();
    const auto level = static_cast<std::size_t>(state.range(0));
    if (level >= levels.size()) {
        state.SkipWithError("level not runnable on this CPU");
        return;
    }
    ann::set_kernel_isa(levels[level]);
    const ann::architecture arch{static_cast<ann::activation>(state.range(1)),
        static_cast<int>(state.range(2)), static_cast<int>(state.range(3))};
    state.SetLabel(levels[level] + " " + ann::describe(arch));
    ann::train_options o;
    o.epochs = epochs;
    std::vector<int> sizes{3};
    for (int l = 0; l < arch.layers; ++l) {
        sizes.push_back(arch.width);
    }
    sizes.push_back(2);
    const Eigen::MatrixXd none;
    for (auto _ : state) {
        auto r = ann::train(sizes, arch.hidden, data().x_train, data().y_train, none, none, o);
        benchmark::DoNotOptimize(r.history.back().train_loss);
    }
    // Seconds per 200-sample batch (the initialisation shared out over the batches): the unit
    // on which sklearn's Python loop pays its overhead.
    state.counters["per_batch"]
        = benchmark::Counter(static_cast<double>(state.iterations()) * epochs * (samples / 200),
            benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    ann::set_kernel_isa(levels.front());
}

void levels_and_networks(benchmark::internal::Benchmark* b)
{
    const int relu = static_cast<int>(ann::activation::relu);
    const int tanh = static_cast<int>(ann::activation::tanh);
    for (int level = 0; level < 3; ++level) {
        b->Args({level, relu, 5, 15});
        b->Args({level, tanh, 5, 15});
        b->Args({level, relu, 1, 3});
    }
}

} // namespace

BENCHMARK(BM_epoch)->Apply(levels_and_networks)->Unit(benchmark::kMillisecond);
