// One network trained on a log's samples and made into a model file (training.hpp).

#include "harbour/trainer/training.hpp"

#include "harbour/ann/isa.hpp"
#include "harbour/common/error.hpp"

#include <cmath>
#include <ctime>

namespace harbour::trainer {

using json = nlohmann::json;

json number_or_null(double v)
{
    return std::isfinite(v) ? json(v) : json(nullptr);
}

json evaluation_json(const ann::evaluation& e)
{
    const auto& h = e.result.history;
    return json{{"architecture", ann::describe(e.arch)}, {"train_mse", number_or_null(e.train_mse)},
        {"validation_mse", number_or_null(e.validation_mse)},
        {"test_mse", number_or_null(e.test_mse)},
        {"final_train_loss", h.empty() ? json(nullptr) : number_or_null(h.back().train_loss)},
        {"train_seconds", e.result.seconds}, {"epochs_run", e.result.epochs_run},
        {"best_epoch", e.result.best_epoch}, {"stopped_early", e.result.stopped_early}};
}

json metrics_json(const ann::evaluation& e)
{
    json m = evaluation_json(e);
    m["mse_definition"] = "mean over samples and outputs of the squared error on the "
                          "standardised targets (no 1/2, no L2 term)";
    m["final_train_loss_definition"] = "scikit-learn's loss_: 1/2 mean squared error + "
                                       "alpha/(2 n_batch) sum W^2, averaged over the last "
                                       "epoch's batches";
    return m;
}

json physical_test_mse(const ann::model& m, const ann::split_data& raw)
{
    if (raw.x_test.cols() == 0) {
        return nullptr;
    }
    const Eigen::MatrixXd p = m.predict_batch(raw.x_test);
    json j = json::object();
    for (Eigen::Index t = 0; t < p.rows(); ++t) {
        const double mse
            = (p.row(t) - raw.y_test.row(t)).squaredNorm() / static_cast<double>(p.cols());
        j[m.targets[static_cast<std::size_t>(t)].name + "_"
            + m.targets[static_cast<std::size_t>(t)].unit + "2"]
            = mse;
    }
    return j;
}

std::string utc_now()
{
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

json training_json(const ann::train_options& t, const ann::architecture& a)
{
    return json{{"hidden_layers", a.layers}, {"width", a.width},
        {"activation", std::string(ann::to_string(a.hidden))}, {"epochs", t.epochs},
        {"batch_size", t.batch_size}, {"alpha", t.alpha}, {"solver", "adam"},
        {"learning_rate", t.adam.learning_rate}, {"beta1", t.adam.beta1}, {"beta2", t.adam.beta2},
        {"epsilon", t.adam.epsilon}, {"shuffle", t.shuffle}, {"init", "glorot-uniform (sklearn)"},
        {"early_stopping", t.stop == ann::stopping::validation}, {"patience", t.patience},
        {"tol", t.tol}};
}

ann::model make_model(const ann::train_options& t, const dataset::samples& s,
    const ann::prepared_data& p, const ann::evaluation& e, json metrics, json provenance)
{
    ann::model m;
    m.network = e.result.network;
    m.input_scaler = p.input_scaler;
    m.output_scaler = p.output_scaler;
    m.features = ann::feature_quantities(s.features);
    m.targets = ann::target_quantities();
    m.feature_set = std::string(ann::to_string(s.features));
    m.metrics = std::move(metrics);
    m.training = training_json(t, e.arch);
    m.provenance = std::move(provenance);
    return m;
}

fit_outcome fit_one(const dataset::samples& s, const dataset::selection& sel, const fit_request& r,
    const std::string& command_line, const std::function<void(int, double)>& on_epoch)
{
    fit_outcome out;
    out.split = dataset::make_split(s, r.split);
    const ann::split_data raw = dataset::gather(s, out.split);
    const ann::prepared_data p = ann::prepare(raw);
    ann::train_options o = r.train;
    if (on_epoch) {
        o.on_epoch = [&](int epoch, double loss, double) { on_epoch(epoch, loss); };
    }
    out.evaluation = ann::train_and_evaluate(p, r.arch, o);
    if (!out.evaluation.error.empty()) {
        throw common::domain_error(out.evaluation.error);
    }
    const json provenance{{"data", dataset::data_json(s, sel)},
        {"split", dataset::split_json(s, out.split)}, {"seed", r.train.seed},
        {"epochs", r.train.epochs}, {"grid", nullptr}, {"created_utc", utc_now()},
        {"harbour_version", "0.1.0"}, {"kernel_isa", std::string(ann::kernel_isa())},
        {"command", command_line}};
    out.model = make_model(r.train, s, p, out.evaluation, metrics_json(out.evaluation), provenance);
    out.model.metrics["test_mse_physical"] = physical_test_mse(out.model, raw);
    return out;
}

} // namespace harbour::trainer
