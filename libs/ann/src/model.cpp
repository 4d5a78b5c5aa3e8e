#include "harbour/ann/model.hpp"

#include "harbour/common/error.hpp"
#include "harbour/common/version.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace harbour::ann {

namespace {

using json = nlohmann::json;

json vector_json(const Eigen::VectorXd& v)
{
    json a = json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) {
        a.push_back(v(i));
    }
    return a;
}

json scaler_json(const standard_scaler& s)
{
    return json{{"mean", vector_json(s.mean)}, {"scale", vector_json(s.scale)}};
}

json quantities_json(const std::vector<quantity>& q)
{
    json a = json::array();
    for (const auto& e : q) {
        a.push_back(json{{"name", e.name}, {"unit", e.unit}});
    }
    return a;
}

// Reads a model file with every failure naming the JSON path, so a user can find it.
class reader {
public:
    explicit reader(std::string origin)
        : origin_(std::move(origin))
    {
    }

    [[noreturn]] void fail(const std::string& path, const std::string& what) const
    {
        throw common::input_error(origin_ + ": " + path + ": " + what);
    }

    const json& member(const json& obj, const std::string& path, const char* key) const
    {
        if (!obj.is_object()) {
            fail(path, "expected an object");
        }
        auto it = obj.find(key);
        if (it == obj.end()) {
            fail(path, std::string("missing \"") + key + "\"");
        }
        return *it;
    }

    std::string string_at(const json& obj, const std::string& path, const char* key) const
    {
        const json& v = member(obj, path, key);
        if (!v.is_string()) {
            fail(path + "/" + key, "expected a string");
        }
        return v.get<std::string>();
    }

    double finite(const json& v, const std::string& path) const
    {
        if (!v.is_number()) {
            fail(path, "expected a number");
        }
        const double d = v.get<double>();
        if (!std::isfinite(d)) {
            fail(path, "not a finite number");
        }
        return d;
    }

    Eigen::VectorXd vector_at(
        const json& obj, const std::string& path, const char* key, Eigen::Index expected) const
    {
        const json& v = member(obj, path, key);
        const std::string p = path + "/" + key;
        if (!v.is_array()) {
            fail(p, "expected an array");
        }
        if (static_cast<Eigen::Index>(v.size()) != expected) {
            fail(p,
                "expected " + std::to_string(expected) + " values, found "
                    + std::to_string(v.size()));
        }
        Eigen::VectorXd out(expected);
        for (Eigen::Index i = 0; i < expected; ++i) {
            out(i) = finite(v[static_cast<std::size_t>(i)], p + "/" + std::to_string(i));
        }
        return out;
    }

    standard_scaler scaler_at(
        const json& obj, const std::string& path, const char* key, Eigen::Index n) const
    {
        const json& s = member(obj, path, key);
        const std::string p = path + "/" + key;
        standard_scaler out;
        out.mean = vector_at(s, p, "mean", n);
        out.scale = vector_at(s, p, "scale", n);
        for (Eigen::Index i = 0; i < n; ++i) {
            if (!(out.scale(i) > 0.0)) {
                fail(p + "/scale/" + std::to_string(i), "scale must be > 0");
            }
        }
        return out;
    }

    std::vector<quantity> quantities_at(
        const json& obj, const std::string& path, const char* key) const
    {
        const json& v = member(obj, path, key);
        const std::string p = path + "/" + key;
        if (!v.is_array() || v.empty()) {
            fail(p, "expected a non-empty array");
        }
        std::vector<quantity> out;
        for (std::size_t i = 0; i < v.size(); ++i) {
            const std::string pi = p + "/" + std::to_string(i);
            out.push_back(quantity{string_at(v[i], pi, "name"), string_at(v[i], pi, "unit")});
        }
        return out;
    }

    const std::string& origin() const { return origin_; }

private:
    std::string origin_;
};

} // namespace

Eigen::VectorXd model::predict(const Eigen::VectorXd& x) const
{
    return predict_batch(Eigen::MatrixXd(x)).col(0);
}

Eigen::MatrixXd model::predict_batch(const Eigen::MatrixXd& x) const
{
    if (x.rows() != static_cast<Eigen::Index>(features.size())) {
        throw common::input_error("model expects " + std::to_string(features.size())
            + " features per sample, got " + std::to_string(x.rows()));
    }
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
            if (!std::isfinite(x(i, j))) {
                throw common::domain_error("model input '"
                    + features[static_cast<std::size_t>(i)].name + "' is not finite");
            }
        }
    }
    Eigen::MatrixXd y = output_scaler.inverse_transform(network.forward(input_scaler.transform(x)));
    if (!y.allFinite()) {
        throw common::domain_error("model output is not finite");
    }
    return y;
}

json to_json(const model& m)
{
    json layers = json::array();
    for (const auto& l : m.network.layers()) {
        json rows = json::array();
        for (Eigen::Index o = 0; o < l.weights.rows(); ++o) {
            json row = json::array();
            for (Eigen::Index i = 0; i < l.weights.cols(); ++i) {
                row.push_back(l.weights(o, i));
            }
            rows.push_back(std::move(row));
        }
        layers.push_back(json{{"weights", std::move(rows)}, {"bias", vector_json(l.bias)}});
    }
    json j;
    j["format"] = std::string(model_format);
    j["version"] = model_version;
    j["feature_set"] = m.feature_set;
    j["features"] = quantities_json(m.features);
    j["targets"] = quantities_json(m.targets);
    j["input_scaler"] = scaler_json(m.input_scaler);
    j["output_scaler"] = scaler_json(m.output_scaler);
    j["network"] = json{{"layer_sizes", m.network.layer_sizes()},
        {"hidden_activation", std::string(to_string(m.network.hidden_activation()))},
        {"output_activation", "identity"}, {"layers", std::move(layers)}};
    j["metrics"] = m.metrics;
    j["training"] = m.training;
    j["provenance"] = m.provenance;
    j["harbour_version"] = common::version; // the build that wrote the file
    return j;
}

model model_from_json(const json& j, const std::string& origin)
{
    const reader r(origin);
    if (!j.is_object()) {
        r.fail("/", "not a JSON object");
    }
    const auto fmt = j.find("format");
    if (fmt == j.end() || !fmt->is_string() || fmt->get<std::string>() != model_format) {
        r.fail(
            "/format", "not a harbour model file (expected \"" + std::string(model_format) + "\")");
    }
    const json& ver = r.member(j, "", "version");
    if (!ver.is_number_integer() || ver.get<long long>() != model_version) {
        r.fail("/version",
            "unsupported model file version " + ver.dump() + " (this harbour reads "
                + std::to_string(model_version) + ")");
    }
    model m;
    m.feature_set = r.string_at(j, "", "feature_set");
    m.features = r.quantities_at(j, "", "features");
    m.targets = r.quantities_at(j, "", "targets");

    const json& net = r.member(j, "", "network");
    const json& sizes_json = r.member(net, "/network", "layer_sizes");
    if (!sizes_json.is_array() || sizes_json.size() < 2) {
        r.fail("/network/layer_sizes", "expected at least two layer sizes");
    }
    std::vector<int> sizes;
    for (std::size_t i = 0; i < sizes_json.size(); ++i) {
        const json& s = sizes_json[i];
        if (!s.is_number_integer() || s.get<long long>() < 1 || s.get<long long>() > 100000) {
            r.fail("/network/layer_sizes/" + std::to_string(i), "expected a positive integer");
        }
        sizes.push_back(s.get<int>());
    }
    if (static_cast<std::size_t>(sizes.front()) != m.features.size()) {
        r.fail("/network/layer_sizes",
            std::to_string(sizes.front()) + " inputs but " + std::to_string(m.features.size())
                + " features");
    }
    if (static_cast<std::size_t>(sizes.back()) != m.targets.size()) {
        r.fail("/network/layer_sizes",
            std::to_string(sizes.back()) + " outputs but " + std::to_string(m.targets.size())
                + " targets");
    }
    activation act = activation::relu;
    try {
        act = activation_from_string(r.string_at(net, "/network", "hidden_activation"));
    } catch (const common::input_error& e) {
        r.fail("/network/hidden_activation", e.what());
    }
    if (r.string_at(net, "/network", "output_activation") != "identity") {
        r.fail("/network/output_activation", "only \"identity\" (linear output) is supported");
    }
    m.network = mlp(sizes, act);
    const json& layers = r.member(net, "/network", "layers");
    if (!layers.is_array() || layers.size() != sizes.size() - 1) {
        r.fail("/network/layers", "expected " + std::to_string(sizes.size() - 1) + " layers");
    }
    for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
        const std::string p = "/network/layers/" + std::to_string(l);
        auto& dst = m.network.layers()[l];
        const json& rows = r.member(layers[l], p, "weights");
        if (!rows.is_array() || static_cast<int>(rows.size()) != sizes[l + 1]) {
            r.fail(p + "/weights", "expected " + std::to_string(sizes[l + 1]) + " rows");
        }
        for (int o = 0; o < sizes[l + 1]; ++o) {
            const json& row = rows[static_cast<std::size_t>(o)];
            const std::string pr = p + "/weights/" + std::to_string(o);
            if (!row.is_array() || static_cast<int>(row.size()) != sizes[l]) {
                r.fail(pr, "expected " + std::to_string(sizes[l]) + " weights");
            }
            for (int i = 0; i < sizes[l]; ++i) {
                dst.weights(o, i)
                    = r.finite(row[static_cast<std::size_t>(i)], pr + "/" + std::to_string(i));
            }
        }
        dst.bias = r.vector_at(layers[l], p, "bias", sizes[l + 1]);
    }
    m.input_scaler = r.scaler_at(j, "", "input_scaler", sizes.front());
    m.output_scaler = r.scaler_at(j, "", "output_scaler", sizes.back());
    auto object_or_empty = [&](const char* key) {
        auto it = j.find(key);
        if (it == j.end()) {
            return json::object();
        }
        if (!it->is_object()) {
            r.fail(std::string("/") + key, "expected an object");
        }
        return *it;
    };
    m.metrics = object_or_empty("metrics");
    m.training = object_or_empty("training");
    m.provenance = object_or_empty("provenance");
    return m;
}

std::string to_text(const model& m)
{
    return to_json(m).dump(1) + "\n";
}

model parse_model(std::string_view text, const std::string& origin)
{
    json j;
    try {
        j = json::parse(text.begin(), text.end());
    } catch (const json::exception& e) {
        // parse_error for broken syntax, out_of_range for a number JSON cannot hold (1e400).
        throw common::input_error(
            origin + ": not a valid model file (truncated or corrupt JSON: " + e.what() + ")");
    }
    return model_from_json(j, origin);
}

void save_model(const model& m, const std::string& path)
{
    const std::string text = to_text(m);
    // Written beside the target and renamed, so a reader never sees half a file.
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) {
            throw common::input_error("cannot write model file " + path);
        }
        out << text;
        out.flush();
        if (!out) {
            throw common::input_error("error while writing model file " + path);
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw common::input_error("cannot write model file " + path);
    }
}

model load_model(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw common::input_error("cannot read model file " + path);
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    return parse_model(ss.str(), path);
}

} // namespace harbour::ann
