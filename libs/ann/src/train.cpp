#include "harbour/ann/train.hpp"

#include "harbour/ann/random.hpp"
#include "harbour/common/error.hpp"
#include "kernels.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>

namespace harbour::ann {

namespace {

using matrix = Eigen::MatrixXd;

kernels::act to_kernel(activation a)
{
    return static_cast<kernels::act>(static_cast<int>(a));
}

Eigen::Index round_up_rows(Eigen::Index n)
{
    return (n + kernels::kernel_rows - 1) / kernels::kernel_rows * kernels::kernel_rows;
}

// The forward/backward machine the trainer runs. All parameters sit in one flat vector θ (per
// layer: W column-major (out × in), then b) so that Adam is one pass; activations and deltas are
// batch-major buffers (kernels.hpp) sized for the largest batch up front, so nothing is
// allocated per batch. A batch of nb samples uses the leading dimension rows = nb rounded up to
// kernel_rows; the padding rows hold zeros in the input and zero deltas.
class engine {
public:
    engine(const std::vector<int>& sizes, activation act, Eigen::Index max_batch)
        : sizes_(sizes)
        , act_(to_kernel(act))
        , max_batch_(max_batch)
        , max_rows_(round_up_rows(max_batch))
    {
        Eigen::Index n = 0;
        for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
            w_off_.push_back(n);
            n += static_cast<Eigen::Index>(sizes_[l + 1]) * sizes_[l];
            b_off_.push_back(n);
            n += sizes_[l + 1];
        }
        theta_ = Eigen::VectorXd::Zero(n);
        grad_ = Eigen::VectorXd::Zero(n);
        for (int s : sizes_) {
            a_.emplace_back(static_cast<std::size_t>(max_rows_ * s), 0.0);
        }
        for (std::size_t l = 1; l < sizes_.size(); ++l) {
            d_.emplace_back(static_cast<std::size_t>(max_rows_ * sizes_[l]), 0.0);
        }
        y_.assign(static_cast<std::size_t>(max_rows_ * sizes_.back()), 0.0);
    }
    engine(const engine&) = delete;
    engine& operator=(const engine&) = delete;

    Eigen::Index max_batch() const { return max_batch_; }
    Eigen::VectorXd& theta() { return theta_; }
    const Eigen::VectorXd& gradient() const { return grad_; }

    // Copies the columns cols[0..nb) of x (and of y, if given) into the input (target) buffer,
    // batch-major with leading dimension rows(nb), and zeroes the padding rows.
    template <class Index>
    void gather(const matrix& x, const matrix* y, const Index* cols, Eigen::Index nb)
    {
        const Eigen::Index r = round_up_rows(nb);
        fill(a_.front(), x, cols, nb, r);
        if (y != nullptr) {
            fill(y_, *y, cols, nb, r);
        }
    }
    // Same for the contiguous columns [start, start + nb).
    void gather_range(const matrix& x, const matrix* y, Eigen::Index start, Eigen::Index nb)
    {
        const Eigen::Index r = round_up_rows(nb);
        fill_range(a_.front(), x, start, nb, r);
        if (y != nullptr) {
            fill_range(y_, *y, start, nb, r);
        }
    }

    void load(const mlp& net)
    {
        for (std::size_t l = 0; l < w_off_.size(); ++l) {
            weights(theta_, l) = net.layers()[l].weights;
            bias(theta_, l) = net.layers()[l].bias;
        }
    }
    void store(mlp& net) const
    {
        for (std::size_t l = 0; l < w_off_.size(); ++l) {
            net.layers()[l].weights = weights(theta_, l);
            net.layers()[l].bias = bias(theta_, l);
        }
    }
    void store_gradient(mlp& g) const
    {
        for (std::size_t l = 0; l < w_off_.size(); ++l) {
            g.layers()[l].weights = weights(grad_, l);
            g.layers()[l].bias = bias(grad_, l);
        }
    }

    // Forward pass of the gathered batch of nb samples.
    void forward(Eigen::Index nb)
    {
        const Eigen::Index r = round_up_rows(nb);
        const std::size_t layers = w_off_.size();
        for (std::size_t l = 0; l < layers; ++l) {
            kernels::dense_forward(l + 1 < layers ? act_ : kernels::act::identity, a_[l + 1].data(),
                a_[l].data(), theta_.data() + w_off_[l], theta_.data() + b_off_[l], r,
                sizes_[l + 1], sizes_[l]);
        }
    }

    // Forward and backward pass of the gathered batch; fills gradient().
    batch_loss forward_backward(Eigen::Index nb, double alpha)
    {
        forward(nb);
        const Eigen::Index r = round_up_rows(nb);
        const std::size_t layers = w_off_.size();
        const double sq = kernels::output_delta(
            d_.back().data(), a_.back().data(), y_.data(), r, nb, sizes_.back());
        double penalty = 0.0;
        for (std::size_t l = 0; l < layers; ++l) {
            penalty += kernels::sum_squares(
                theta_.data() + w_off_[l], static_cast<Eigen::Index>(sizes_[l + 1]) * sizes_[l]);
        }
        const double n = static_cast<double>(nb);
        for (std::size_t l = layers; l-- > 0;) {
            kernels::dense_gradient(grad_.data() + w_off_[l], grad_.data() + b_off_[l],
                d_[l].data(), a_[l].data(), theta_.data() + w_off_[l], alpha, n, r, sizes_[l + 1],
                sizes_[l]);
            if (l > 0) {
                kernels::dense_backward(act_, d_[l - 1].data(), d_[l].data(),
                    theta_.data() + w_off_[l], a_[l].data(), r, sizes_[l + 1], sizes_[l]);
            }
        }
        batch_loss out;
        out.squared_error = sq;
        out.objective = 0.5 * sq / n + 0.5 * alpha * penalty / n;
        out.sklearn_loss
            = 0.5 * sq / (n * static_cast<double>(sizes_.back())) + 0.5 * alpha * penalty / n;
        return out;
    }

    // Σ (ŷ − y)² over every column of (x, y), in chunks of max_batch through the buffers.
    double squared_error(const matrix& x, const matrix& y)
    {
        double sum = 0.0;
        for (Eigen::Index start = 0; start < x.cols(); start += max_batch_) {
            const Eigen::Index nb = std::min(max_batch_, x.cols() - start);
            gather_range(x, &y, start, nb);
            forward(nb);
            sum += kernels::output_delta(d_.back().data(), a_.back().data(), y_.data(),
                round_up_rows(nb), nb, sizes_.back());
        }
        return sum;
    }

private:
    Eigen::Map<const matrix> weights(const Eigen::VectorXd& v, std::size_t l) const
    {
        return {v.data() + w_off_[l], sizes_[l + 1], sizes_[l]};
    }
    Eigen::Map<matrix> weights(Eigen::VectorXd& v, std::size_t l)
    {
        return {v.data() + w_off_[l], sizes_[l + 1], sizes_[l]};
    }
    Eigen::Map<const Eigen::VectorXd> bias(const Eigen::VectorXd& v, std::size_t l) const
    {
        return {v.data() + b_off_[l], sizes_[l + 1]};
    }
    Eigen::Map<Eigen::VectorXd> bias(Eigen::VectorXd& v, std::size_t l)
    {
        return {v.data() + b_off_[l], sizes_[l + 1]};
    }
    template <class Index>
    static void fill(std::vector<double>& buf, const matrix& m, const Index* cols, Eigen::Index nb,
        Eigen::Index r)
    {
        for (Eigen::Index k = 0; k < m.rows(); ++k) {
            double* dst = buf.data() + k * r;
            for (Eigen::Index j = 0; j < nb; ++j) {
                dst[j] = m(k, static_cast<Eigen::Index>(cols[j]));
            }
            for (Eigen::Index j = nb; j < r; ++j) {
                dst[j] = 0.0;
            }
        }
    }
    static void fill_range(std::vector<double>& buf, const matrix& m, Eigen::Index start,
        Eigen::Index nb, Eigen::Index r)
    {
        for (Eigen::Index k = 0; k < m.rows(); ++k) {
            double* dst = buf.data() + k * r;
            for (Eigen::Index j = 0; j < nb; ++j) {
                dst[j] = m(k, start + j);
            }
            for (Eigen::Index j = nb; j < r; ++j) {
                dst[j] = 0.0;
            }
        }
    }

    std::vector<int> sizes_;
    kernels::act act_;
    Eigen::Index max_batch_;
    Eigen::Index max_rows_;
    std::vector<Eigen::Index> w_off_, b_off_;
    Eigen::VectorXd theta_, grad_;
    std::vector<std::vector<double>> a_; // a_[0] input batch, a_[l] output of layer l
    std::vector<std::vector<double>> d_; // d_[l]: n·∂J/∂z of layer l + 1's pre-activation
    std::vector<double> y_;
};

// Adam as sklearn's AdamOptimizer: the bias correction folded into the step size.
class adam {
public:
    adam(Eigen::Index n, const adam_options& o)
        : o_(o)
        , m_(Eigen::VectorXd::Zero(n))
        , v_(Eigen::VectorXd::Zero(n))
    {
    }
    void update(Eigen::VectorXd& theta, const Eigen::VectorXd& grad)
    {
        // β^t as running products rather than std::pow: the same IEEE operations on every
        // platform (pow's last bit is the C library's business), at a relative error of about
        // t·2⁻⁵³, i.e. < 1e−10 after a million steps.
        beta1_t_ *= o_.beta1;
        beta2_t_ *= o_.beta2;
        const double lr = o_.learning_rate * std::sqrt(1.0 - beta2_t_) / (1.0 - beta1_t_);
        kernels::adam_step(theta.data(), m_.data(), v_.data(), grad.data(), theta.size(), o_.beta1,
            o_.beta2, lr, o_.epsilon);
    }

private:
    adam_options o_;
    Eigen::VectorXd m_, v_;
    double beta1_t_ = 1.0, beta2_t_ = 1.0;
};

void check_data(const std::vector<int>& sizes, const matrix& x, const matrix& y, const char* what)
{
    if (x.rows() != sizes.front() || y.rows() != sizes.back()) {
        throw common::input_error(std::string(what) + " data has " + std::to_string(x.rows())
            + " features and " + std::to_string(y.rows()) + " targets; the network wants "
            + std::to_string(sizes.front()) + " and " + std::to_string(sizes.back()));
    }
    if (x.cols() != y.cols()) {
        throw common::input_error(std::string(what) + " data: " + std::to_string(x.cols())
            + " input samples but " + std::to_string(y.cols()) + " target samples");
    }
}

} // namespace

train_result train(const std::vector<int>& layer_sizes, activation hidden, const matrix& x,
    const matrix& y, const matrix& x_val, const matrix& y_val, const train_options& options)
{
    const auto t0 = std::chrono::steady_clock::now();
    mlp net(layer_sizes, hidden);
    check_data(layer_sizes, x, y, "training");
    if (x.cols() < 1) {
        throw common::input_error("no training samples");
    }
    const bool have_val = x_val.cols() > 0;
    if (have_val) {
        check_data(layer_sizes, x_val, y_val, "validation");
    }
    if (options.epochs < 1) {
        throw common::input_error(
            "epochs must be ≥ 1 (got " + std::to_string(options.epochs) + ")");
    }
    if (options.batch_size < 1) {
        throw common::input_error(
            "batch size must be ≥ 1 (got " + std::to_string(options.batch_size) + ")");
    }
    if (options.stop == stopping::validation && !have_val) {
        throw common::input_error("early stopping needs a validation set");
    }

    rng r(options.seed);
    net.glorot_init(r);

    const Eigen::Index n = x.cols();
    const Eigen::Index batch = std::min<Eigen::Index>(options.batch_size, n);
    engine e(layer_sizes, hidden, batch);
    e.load(net);
    adam opt(e.theta().size(), options.adam);
    Eigen::VectorXd best_theta = e.theta();

    std::vector<std::size_t> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), std::size_t{0});

    train_result result;
    result.history.reserve(static_cast<std::size_t>(options.epochs));
    double best_score = std::numeric_limits<double>::infinity();
    int no_improvement = 0;
    const double outputs = static_cast<double>(layer_sizes.back());
    const double val_count = static_cast<double>(x_val.cols()) * outputs;

    for (int epoch = 1; epoch <= options.epochs; ++epoch) {
        if (options.shuffle) {
            r.shuffle(order);
        }
        double loss_sum = 0.0;
        double sq_sum = 0.0;
        for (Eigen::Index start = 0; start < n; start += batch) {
            const Eigen::Index nb = std::min(batch, n - start);
            e.gather(x, &y, order.data() + start, nb);
            const batch_loss bl = e.forward_backward(nb, options.alpha);
            loss_sum += bl.sklearn_loss * static_cast<double>(nb);
            sq_sum += bl.squared_error;
            opt.update(e.theta(), e.gradient());
        }
        epoch_record rec;
        rec.epoch = epoch;
        rec.train_loss = loss_sum / static_cast<double>(n);
        rec.train_mse = sq_sum / (static_cast<double>(n) * outputs);
        if (!std::isfinite(rec.train_loss)) {
            throw common::domain_error(
                "training diverged at epoch " + std::to_string(epoch) + " (loss is not finite)");
        }
        if (have_val) {
            rec.validation_mse = e.squared_error(x_val, y_val) / val_count;
        }
        result.history.push_back(rec);
        result.epochs_run = epoch;
        if (options.on_epoch) {
            options.on_epoch(epoch, rec.train_loss, rec.validation_mse);
        }

        if (options.stop == stopping::none) {
            continue;
        }
        const double score
            = options.stop == stopping::validation ? rec.validation_mse : rec.train_loss;
        no_improvement = score > best_score - options.tol ? no_improvement + 1 : 0;
        if (score < best_score) {
            best_score = score;
            if (options.stop == stopping::validation) {
                best_theta = e.theta();
                result.best_epoch = epoch;
            }
        }
        if (no_improvement > options.patience) {
            result.stopped_early = true;
            break;
        }
    }
    if (options.stop == stopping::validation) {
        e.theta() = best_theta;
    } else {
        result.best_epoch = result.epochs_run;
    }
    e.store(net);
    result.network = std::move(net);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

double mean_squared_error(const mlp& net, const matrix& x, const matrix& y)
{
    if (x.cols() == 0) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    const matrix p = net.forward(x);
    if (p.rows() != y.rows() || p.cols() != y.cols()) {
        throw common::input_error("target matrix shape does not match the network output");
    }
    return (p - y).squaredNorm() / static_cast<double>(y.size());
}

batch_loss loss_and_gradient(
    const mlp& net, const matrix& x, const matrix& y, double alpha, mlp& grad)
{
    check_data(net.layer_sizes(), x, y, "batch");
    if (x.cols() < 1) {
        throw common::input_error("empty batch");
    }
    engine e(net.layer_sizes(), net.hidden_activation(), x.cols());
    e.load(net);
    e.gather_range(x, &y, 0, x.cols());
    const batch_loss r = e.forward_backward(x.cols(), alpha);
    grad = mlp(net.layer_sizes(), net.hidden_activation());
    e.store_gradient(grad);
    return r;
}

} // namespace harbour::ann
