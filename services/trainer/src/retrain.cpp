// One retraining and its verdict (retrain.hpp).

#include "harbour/trainer/retrain.hpp"

#include "harbour/common/error.hpp"

#include <cmath>
#include <limits>

namespace harbour::trainer {

using json = nlohmann::json;

double relative_test_error(const ann::model& m, const ann::split_data& raw)
{
    const auto n = raw.x_test.cols();
    if (n == 0) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    if (static_cast<std::size_t>(raw.x_test.rows()) != m.features.size()) {
        throw common::input_error("model takes " + std::to_string(m.features.size())
            + " features, the data has " + std::to_string(raw.x_test.rows()));
    }
    const Eigen::MatrixXd p = m.predict_batch(raw.x_test);
    double sum = 0.0;
    for (Eigen::Index t = 0; t < raw.y_test.rows(); ++t) {
        const double mean = raw.y_test.row(t).mean();
        const double var = (raw.y_test.row(t).array() - mean).square().mean();
        const double mse = (p.row(t) - raw.y_test.row(t)).squaredNorm() / static_cast<double>(n);
        // A target that never varies (all rpm at one value) is judged by its plain error.
        sum += var > 0.0 ? mse / var : mse;
    }
    return sum;
}

retrain_result retrain(const retrain_request& r, const ann::model* previous,
    const std::function<void(int, double)>& on_epoch)
{
    const dataset::samples s = dataset::load(r.db, r.selection, r.features);
    fit_outcome fit = fit_one(s, r.selection, r.fit, r.command_line, on_epoch);
    const ann::split_data raw = dataset::gather(s, fit.split);
    retrain_result out;
    out.runs = s.runs.size();
    out.samples = static_cast<long long>(s.x.cols());
    out.score = relative_test_error(fit.model, raw);
    out.better = true;
    if (previous != nullptr && previous->feature_set == fit.model.feature_set) {
        out.previous_score = relative_test_error(*previous, raw);
        out.better = !(out.score >= *out.previous_score);
    }
    fit.model.metrics["relative_test_error"] = std::isfinite(out.score) ? json(out.score) : json();
    out.model = std::move(fit.model);
    out.evaluation = std::move(fit.evaluation);
    return out;
}

namespace {

double recorded(const json& j, const char* key, double fallback)
{
    return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

} // namespace

fit_request recorded_request(const ann::model& m)
{
    return recorded_request(m.training, m.provenance);
}

fit_request recorded_request(const json& t, const json& provenance)
{
    const json split = provenance.is_object() ? provenance.value("split", json::object()) : json();
    fit_request f;
    f.arch.layers = static_cast<int>(std::llround(recorded(t, "hidden_layers", 5)));
    f.arch.width = static_cast<int>(std::llround(recorded(t, "width", 15)));
    if (t.is_object() && t.contains("activation") && t["activation"].is_string()) {
        f.arch.hidden = ann::activation_from_string(t["activation"].get<std::string>());
    }
    f.train.epochs = static_cast<int>(std::llround(recorded(t, "epochs", 5000)));
    f.train.batch_size = static_cast<int>(std::llround(recorded(t, "batch_size", 200)));
    f.train.alpha = recorded(t, "alpha", 1e-4);
    f.train.adam.learning_rate = recorded(t, "learning_rate", 1e-3);
    const auto seed = static_cast<std::uint64_t>(std::llround(recorded(provenance, "seed", 0)));
    f.train.seed = seed;
    f.split.seed = seed;
    f.split.kind = dataset::split_kind::random;
    f.split.test_fraction = recorded(split, "test_fraction", 0.25);
    f.split.validation_fraction = recorded(split, "validation_fraction", 0.1);
    return f;
}

} // namespace harbour::trainer
