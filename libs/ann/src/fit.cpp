#include "harbour/ann/fit.hpp"

#include "harbour/common/error.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <numeric>
#include <thread>

namespace harbour::ann {

namespace {

Eigen::MatrixXd transform_or_empty(
    const standard_scaler& s, const Eigen::MatrixXd& m, Eigen::Index rows)
{
    if (m.cols() == 0) {
        return Eigen::MatrixXd(rows, 0);
    }
    return s.transform(m);
}

std::vector<int> layer_sizes(const architecture& a, int inputs, int outputs)
{
    std::vector<int> sizes{inputs};
    for (int l = 0; l < a.layers; ++l) {
        sizes.push_back(a.width);
    }
    sizes.push_back(outputs);
    return sizes;
}

} // namespace

prepared_data prepare(const split_data& raw)
{
    if (raw.x_train.cols() == 0) {
        throw common::input_error("no training samples");
    }
    auto check = [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const char* part) {
        if (x.cols() != y.cols()
            || (x.cols() > 0
                && (x.rows() != raw.x_train.rows() || y.rows() != raw.y_train.rows()))) {
            throw common::input_error(std::string(part) + " data shape does not match training");
        }
    };
    check(raw.x_train, raw.y_train, "training");
    check(raw.x_validation, raw.y_validation, "validation");
    check(raw.x_test, raw.y_test, "test");
    prepared_data p;
    p.input_scaler = standard_scaler::fit(raw.x_train);
    p.output_scaler = standard_scaler::fit(raw.y_train);
    const auto nx = raw.x_train.rows();
    const auto ny = raw.y_train.rows();
    p.x_train = p.input_scaler.transform(raw.x_train);
    p.y_train = p.output_scaler.transform(raw.y_train);
    p.x_validation = transform_or_empty(p.input_scaler, raw.x_validation, nx);
    p.y_validation = transform_or_empty(p.output_scaler, raw.y_validation, ny);
    p.x_test = transform_or_empty(p.input_scaler, raw.x_test, nx);
    p.y_test = transform_or_empty(p.output_scaler, raw.y_test, ny);
    return p;
}

std::string describe(const architecture& a)
{
    return std::string(to_string(a.hidden)) + " " + std::to_string(a.layers) + "×"
        + std::to_string(a.width);
}

std::vector<architecture> paper_grid()
{
    std::vector<architecture> g;
    for (auto act :
        {activation::relu, activation::tanh, activation::logistic, activation::identity}) {
        for (int layers = 1; layers <= 5; ++layers) {
            for (int width = 3; width <= 15; width += 3) {
                g.push_back(architecture{act, layers, width});
            }
        }
    }
    return g;
}

evaluation train_and_evaluate(
    const prepared_data& data, const architecture& arch, const train_options& options)
{
    if (arch.layers < 1 || arch.width < 1) {
        throw common::input_error(
            "a network needs at least one hidden layer of one unit (got " + describe(arch) + ")");
    }
    const auto sizes = layer_sizes(
        arch, static_cast<int>(data.x_train.rows()), static_cast<int>(data.y_train.rows()));
    evaluation e;
    e.arch = arch;
    e.result = train(sizes, arch.hidden, data.x_train, data.y_train, data.x_validation,
        data.y_validation, options);
    e.train_mse = mean_squared_error(e.result.network, data.x_train, data.y_train);
    e.validation_mse = mean_squared_error(e.result.network, data.x_validation, data.y_validation);
    e.test_mse = mean_squared_error(e.result.network, data.x_test, data.y_test);
    return e;
}

double epoch_cost(const architecture& a, int inputs, int outputs)
{
    // Forward, gradient and backward pass each cost one multiply-add per weight; activations
    // and their derivatives a few operations per unit (tanh/logistic: an exp and a division).
    const double w = a.width;
    const double weights = inputs * w + (a.layers - 1) * w * w + w * outputs;
    const double units = a.layers * w;
    const double per_unit = a.hidden == activation::identity ? 1.0
        : a.hidden == activation::relu                       ? 2.0
                                                             : 12.0;
    // + per-sample overhead (shuffle, gather, loss, validation), fitted to a 5000-epoch grid.
    return 3.0 * weights + per_unit * units + 500.0;
}

std::vector<evaluation> run_grid(const prepared_data& data, const std::vector<architecture>& grid,
    const train_options& options, int jobs, const grid_progress& progress)
{
    if (jobs < 1) {
        throw common::input_error("--jobs must be ≥ 1 (got " + std::to_string(jobs) + ")");
    }
    std::vector<evaluation> results(grid.size());
    // Largest configurations first, so that the last one to finish is a small one.
    std::vector<std::size_t> order(grid.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    const int nin = static_cast<int>(data.x_train.rows());
    const int nout = static_cast<int>(data.y_train.rows());
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return epoch_cost(grid[a], nin, nout) > epoch_cost(grid[b], nin, nout);
    });
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&] {
        while (!failed.load()) {
            const std::size_t k = next.fetch_add(1);
            if (k >= order.size()) {
                return;
            }
            const std::size_t c = order[k];
            try {
                train_options o = options;
                if (progress) {
                    o.on_epoch
                        = [&, c](int epoch, double loss, double) { progress(c, epoch, loss); };
                }
                try {
                    results[c] = train_and_evaluate(data, grid[c], o);
                } catch (const common::domain_error& e) {
                    const double nan = std::numeric_limits<double>::quiet_NaN();
                    results[c].arch = grid[c];
                    results[c].train_mse = results[c].validation_mse = results[c].test_mse = nan;
                    results[c].error = e.what();
                }
                if (progress) {
                    progress(c, 0, std::numeric_limits<double>::quiet_NaN());
                }
            } catch (...) {
                std::lock_guard lock(error_mutex);
                if (!error) {
                    error = std::current_exception();
                }
                failed = true;
            }
        }
    };
    const int threads
        = std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(grid.size(), 1)));
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) {
        pool.emplace_back(worker);
    }
    worker();
    for (auto& t : pool) {
        t.join();
    }
    if (error) {
        std::rethrow_exception(error);
    }
    return results;
}

namespace {

std::size_t best_by(
    const std::vector<evaluation>& all, double evaluation::*metric, const char* what)
{
    std::size_t best = all.size();
    for (std::size_t i = 0; i < all.size(); ++i) {
        const double v = all[i].*metric;
        if (std::isfinite(v) && (best == all.size() || v < all[best].*metric)) {
            best = i;
        }
    }
    if (best == all.size()) {
        throw common::input_error(
            std::string("no configuration has a finite ") + what + " error to select by");
    }
    return best;
}

} // namespace

std::size_t best_by_validation(const std::vector<evaluation>& all)
{
    return best_by(all, &evaluation::validation_mse, "validation");
}

std::size_t best_by_training(const std::vector<evaluation>& all)
{
    return best_by(all, &evaluation::train_mse, "training");
}

} // namespace harbour::ann
