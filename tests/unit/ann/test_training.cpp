// Training behaviour a user relies on: it learns, it is reproducible, and its parallel grid and
// its per-CPU kernel builds do not change the result.

#include "harbour/ann/fit.hpp"
#include "harbour/ann/isa.hpp"
#include "harbour/ann/random.hpp"
#include "harbour/ann/train.hpp"
#include "harbour/common/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace ann = harbour::ann;

namespace {

// A smooth two-output function of three inputs on [−1.7, 1.7]³, standing in for (x, y, ψ) →
// (rudder, rpm): y₁ = sin(x₁)·cos(x₂), y₂ = x₁·x₃ + 0.5·x₂.
ann::split_data smooth_problem(int n_train, int n_test, std::uint64_t seed)
{
    ann::rng r(seed);
    auto fill = [&](Eigen::MatrixXd& x, Eigen::MatrixXd& y, int n) {
        x.resize(3, n);
        y.resize(2, n);
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < 3; ++i) {
                x(i, j) = r.uniform(-1.7, 1.7);
            }
            y(0, j) = std::sin(x(0, j)) * std::cos(x(1, j));
            y(1, j) = x(0, j) * x(2, j) + 0.5 * x(1, j);
        }
    };
    ann::split_data d;
    fill(d.x_train, d.y_train, n_train);
    fill(d.x_validation, d.y_validation, n_test / 2);
    fill(d.x_test, d.y_test, n_test);
    return d;
}

bool same_weights(const ann::mlp& a, const ann::mlp& b)
{
    if (a.layer_sizes() != b.layer_sizes()) {
        return false;
    }
    for (std::size_t l = 0; l < a.layers().size(); ++l) {
        // Bit-for-bit: == on every coefficient (no tolerance).
        if (a.layers()[l].weights != b.layers()[l].weights
            || a.layers()[l].bias != b.layers()[l].bias) {
            return false;
        }
    }
    return true;
}

} // namespace

TEST(ann_rng, engine_is_the_standard_mt19937_64)
{
    // [rand.predef]: the 10000th output of a default-seeded mt19937_64 is 9981545732273789042.
    ann::rng r(5489u);
    std::uint64_t v = 0;
    for (int i = 0; i < 10000; ++i) {
        v = r.next();
    }
    EXPECT_EQ(v, 9981545732273789042ull);
}

TEST(ann_rng, distributions_stay_in_range_and_cover_it)
{
    ann::rng r(7);
    double lo = 1.0, hi = 0.0;
    std::vector<int> counts(10, 0);
    for (int i = 0; i < 100000; ++i) {
        const double u = r.uniform01();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        lo = std::min(lo, u);
        hi = std::max(hi, u);
        ++counts[static_cast<std::size_t>(r.below(10))];
    }
    EXPECT_LT(lo, 1e-3);
    EXPECT_GT(hi, 1.0 - 1e-3);
    for (int c : counts) {
        EXPECT_NEAR(c, 10000, 500); // ±5σ for a binomial(100000, 0.1)
    }
    std::vector<std::size_t> p(50);
    for (std::size_t i = 0; i < p.size(); ++i) {
        p[i] = i;
    }
    r.shuffle(p);
    EXPECT_EQ(std::set<std::size_t>(p.begin(), p.end()).size(), 50u); // a permutation
}

TEST(ann_scaler, matches_sklearn_standard_scaler)
{
    Eigen::MatrixXd x(2, 4);
    x << 1, 2, 3, 4, //
        5, 5, 5, 5; // constant row: scale 1, as sklearn
    const auto s = ann::standard_scaler::fit(x);
    EXPECT_DOUBLE_EQ(s.mean(0), 2.5);
    EXPECT_DOUBLE_EQ(s.scale(0), std::sqrt(1.25)); // population std (ddof 0)
    EXPECT_DOUBLE_EQ(s.scale(1), 1.0);
    const Eigen::MatrixXd back = s.inverse_transform(s.transform(x));
    EXPECT_LT((back - x).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(ann_training, learns_a_smooth_function)
{
    // Stated bar: a tanh 2×15 network, 400 epochs of Adam on 2000 samples, reaches a test MSE
    // below 0.005 on the standardised targets (an untrained network is at ~1).
    const auto data = ann::prepare(smooth_problem(2000, 1000, 11));
    ann::train_options o;
    o.epochs = 400;
    o.seed = 3;
    const auto e = ann::train_and_evaluate(data, {ann::activation::tanh, 2, 15}, o);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", e.test_mse);
    RecordProperty("test_mse", buf);
    EXPECT_LT(e.test_mse, 0.005);
    EXPECT_LT(e.train_mse, 0.005);
    // The loss went down: the last epoch is far below the first.
    EXPECT_LT(e.result.history.back().train_loss, 0.05 * e.result.history.front().train_loss);
}

TEST(ann_training, same_seed_same_weights_other_seed_other_weights)
{
    const auto data = ann::prepare(smooth_problem(700, 200, 5));
    ann::train_options o;
    o.epochs = 30;
    o.seed = 42;
    const auto a = ann::train_and_evaluate(data, {ann::activation::relu, 3, 9}, o);
    const auto b = ann::train_and_evaluate(data, {ann::activation::relu, 3, 9}, o);
    EXPECT_TRUE(same_weights(a.result.network, b.result.network));
    EXPECT_EQ(a.test_mse, b.test_mse);
    o.seed = 43;
    const auto c = ann::train_and_evaluate(data, {ann::activation::relu, 3, 9}, o);
    EXPECT_FALSE(same_weights(a.result.network, c.result.network));
}

TEST(ann_training, every_kernel_level_gives_the_same_weights)
{
    const auto data = ann::prepare(smooth_problem(613, 100, 9)); // 613: a ragged last batch
    ann::train_options o;
    o.epochs = 20;
    o.seed = 1;
    const std::string original(ann::kernel_isa());
    const auto levels = ann::runnable_kernel_isas();
    ASSERT_FALSE(levels.empty());
    for (auto act : {ann::activation::tanh, ann::activation::logistic, ann::activation::relu}) {
        ann::set_kernel_isa(levels.back()); // baseline
        const auto reference = ann::train_and_evaluate(data, {act, 2, 7}, o);
        for (const auto& level : levels) {
            ann::set_kernel_isa(level);
            const auto e = ann::train_and_evaluate(data, {act, 2, 7}, o);
            EXPECT_TRUE(same_weights(reference.result.network, e.result.network))
                << level << " differs from baseline for " << ann::to_string(act);
        }
    }
    ann::set_kernel_isa(original);
    EXPECT_THROW(ann::set_kernel_isa("z80"), harbour::common::input_error);
}

TEST(ann_grid, results_do_not_depend_on_the_thread_count)
{
    const auto data = ann::prepare(smooth_problem(400, 100, 2));
    std::vector<ann::architecture> grid{{ann::activation::relu, 1, 3},
        {ann::activation::tanh, 2, 6}, {ann::activation::logistic, 1, 9},
        {ann::activation::identity, 3, 3}, {ann::activation::relu, 2, 12}};
    ann::train_options o;
    o.epochs = 15;
    o.seed = 8;
    const auto one = ann::run_grid(data, grid, o, 1);
    const auto three = ann::run_grid(data, grid, o, 3);
    ASSERT_EQ(one.size(), grid.size());
    ASSERT_EQ(three.size(), grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) {
        EXPECT_EQ(ann::describe(one[i].arch), ann::describe(grid[i]));
        EXPECT_TRUE(same_weights(one[i].result.network, three[i].result.network)) << i;
        EXPECT_EQ(one[i].validation_mse, three[i].validation_mse) << i;
    }
    EXPECT_EQ(ann::best_by_validation(one), ann::best_by_validation(three));
}

TEST(ann_grid, paper_grid_is_4_by_5_by_5)
{
    const auto g = ann::paper_grid();
    ASSERT_EQ(g.size(), 100u);
    std::set<std::string> names;
    for (const auto& a : g) {
        names.insert(ann::describe(a));
    }
    EXPECT_EQ(names.size(), 100u);
    EXPECT_TRUE(names.count("relu 5×15"));
    EXPECT_TRUE(names.count("identity 1×3"));
}

TEST(ann_training, early_stopping_keeps_the_best_validation_weights)
{
    // Few samples and a big network: validation error turns up while training error falls.
    const auto data = ann::prepare(smooth_problem(60, 400, 4));
    ann::train_options o;
    o.epochs = 3000;
    o.seed = 2;
    o.batch_size = 20;
    o.stop = ann::stopping::validation;
    o.patience = 30;
    const auto e = ann::train_and_evaluate(data, {ann::activation::relu, 3, 15}, o);
    EXPECT_TRUE(e.result.stopped_early);
    EXPECT_LT(e.result.epochs_run, 3000);
    ASSERT_GE(e.result.best_epoch, 1);
    EXPECT_LT(e.result.best_epoch, e.result.epochs_run);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& h : e.result.history) {
        best = std::min(best, h.validation_mse);
    }
    // The returned network is the one of the best epoch.
    EXPECT_DOUBLE_EQ(e.validation_mse, best);
    EXPECT_DOUBLE_EQ(
        e.result.history[static_cast<std::size_t>(e.result.best_epoch - 1)].validation_mse, best);
}

TEST(ann_training, bad_input_is_refused)
{
    Eigen::MatrixXd x(3, 10), y(2, 10), none;
    x.setZero();
    y.setZero();
    ann::train_options o;
    EXPECT_THROW(ann::train({3, 4, 2}, ann::activation::relu, Eigen::MatrixXd(3, 0),
                     Eigen::MatrixXd(2, 0), none, none, o),
        harbour::common::input_error);
    EXPECT_THROW(ann::train({4, 4, 2}, ann::activation::relu, x, y, none, none, o),
        harbour::common::input_error);
    o.epochs = 0;
    EXPECT_THROW(ann::train({3, 4, 2}, ann::activation::relu, x, y, none, none, o),
        harbour::common::input_error);
    o.epochs = 5;
    o.stop = ann::stopping::validation;
    EXPECT_THROW(ann::train({3, 4, 2}, ann::activation::relu, x, y, none, none, o),
        harbour::common::input_error);
    // A non-finite sample makes the loss non-finite: a domain error, not a silent NaN model.
    x(1, 3) = std::numeric_limits<double>::quiet_NaN();
    o.stop = ann::stopping::none;
    EXPECT_THROW(ann::train({3, 4, 2}, ann::activation::tanh, x, y, none, none, o),
        harbour::common::domain_error);
}
