// The model file: what a controller loads must predict exactly what the trainer evaluated, and
// anything that is not a complete, current model file must be refused with a clear message.

#include "harbour/ann/fit.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/ann/random.hpp"
#include "harbour/common/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unistd.h>

namespace ann = harbour::ann;
using harbour::common::input_error;
using ::testing::HasSubstr;

namespace {

ann::model trained_model()
{
    ann::rng r(3);
    ann::split_data d;
    d.x_train.resize(3, 300);
    d.y_train.resize(2, 300);
    for (int j = 0; j < 300; ++j) {
        for (int i = 0; i < 3; ++i) {
            d.x_train(i, j) = r.uniform(-50.0, 80.0);
        }
        d.y_train(0, j) = 0.01 * d.x_train(0, j) - 0.02 * d.x_train(2, j);
        d.y_train(1, j) = 400.0 + 2.0 * d.x_train(1, j);
    }
    const auto p = ann::prepare(d);
    ann::train_options o;
    o.epochs = 5;
    const auto e = ann::train_and_evaluate(p, {ann::activation::tanh, 2, 4}, o);
    ann::model m;
    m.network = e.result.network;
    m.input_scaler = p.input_scaler;
    m.output_scaler = p.output_scaler;
    m.features = {{"x", "m"}, {"y", "m"}, {"psi", "rad"}};
    m.targets = {{"rudder", "rad"}, {"rpm", "rpm"}};
    m.feature_set = "paper";
    m.metrics = {{"train_mse", e.train_mse}};
    return m;
}

Eigen::MatrixXd probe_inputs()
{
    ann::rng r(99);
    Eigen::MatrixXd x(3, 500);
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
        for (Eigen::Index i = 0; i < 3; ++i) {
            x(i, j) = r.uniform(-200.0, 200.0);
        }
    }
    return x;
}

std::string error_of(const std::string& text)
{
    try {
        ann::parse_model(text, "m.json");
    } catch (const input_error& e) {
        return e.what();
    }
    return "(accepted)";
}

} // namespace

TEST(ann_model_file, doubles_round_trip_exactly)
{
    // The property the bit-for-bit guarantee rests on: nlohmann's number formatting.
    ann::rng r(1);
    nlohmann::json a = nlohmann::json::array();
    std::vector<double> values{0.1, -0.0, 1e-310, std::numeric_limits<double>::min(),
        std::numeric_limits<double>::max(), std::numeric_limits<double>::denorm_min(), 1.0 / 3.0};
    for (int i = 0; i < 20000; ++i) {
        // Random bit patterns cover every exponent; non-finite ones are skipped.
        const std::uint64_t bits = r.next();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        if (std::isfinite(d)) {
            values.push_back(d);
        }
    }
    for (double v : values) {
        a.push_back(v);
    }
    const auto back = nlohmann::json::parse(a.dump());
    for (std::size_t i = 0; i < values.size(); ++i) {
        const double got = back[i].get<double>();
        ASSERT_EQ(std::memcmp(&got, &values[i], sizeof got), 0) << a[i].dump();
    }
}

TEST(ann_model_file, save_load_gives_bit_identical_predictions)
{
    const ann::model m = trained_model();
    const auto path = std::filesystem::temp_directory_path()
        / ("harbour_ann_model_" + std::to_string(::getpid()) + ".json");
    ann::save_model(m, path.string());
    const ann::model loaded = ann::load_model(path.string());
    std::filesystem::remove(path);

    const Eigen::MatrixXd x = probe_inputs();
    const Eigen::MatrixXd before = m.predict_batch(x);
    const Eigen::MatrixXd after = loaded.predict_batch(x);
    ASSERT_EQ(before.rows(), 2);
    ASSERT_EQ(after.cols(), x.cols());
    EXPECT_EQ(std::memcmp(before.data(), after.data(), sizeof(double) * before.size()), 0);
    // Single-sample prediction is the same computation.
    const Eigen::VectorXd one = loaded.predict(x.col(17));
    EXPECT_EQ(one(0), before(0, 17));
    EXPECT_EQ(one(1), before(1, 17));
    EXPECT_EQ(loaded.features[2].unit, "rad");
    EXPECT_EQ(loaded.targets[1].name, "rpm");
    EXPECT_EQ(loaded.metrics, m.metrics);
    // And a second save is byte-identical to the first.
    EXPECT_EQ(ann::to_text(loaded), ann::to_text(m));
}

TEST(ann_model_file, every_truncation_is_refused)
{
    const std::string text = ann::to_text(trained_model());
    const auto end = text.rfind('}');
    ASSERT_NE(end, std::string::npos);
    for (std::size_t n = 0; n < end; n += 7) {
        const std::string msg = error_of(text.substr(0, n));
        ASSERT_THAT(msg, HasSubstr("m.json")) << "prefix " << n;
        ASSERT_THAT(msg, HasSubstr("truncated or corrupt")) << "prefix " << n;
    }
}

TEST(ann_model_file, corrupt_files_are_refused_with_the_reason)
{
    const nlohmann::json good = ann::to_json(trained_model());
    EXPECT_EQ(error_of(good.dump()), "(accepted)");

    auto with = [&](auto edit) {
        nlohmann::json j = good;
        edit(j);
        return error_of(j.dump());
    };
    EXPECT_THAT(
        with([](auto& j) { j["version"] = 2; }), HasSubstr("unsupported model file version 2"));
    EXPECT_THAT(with([](auto& j) { j["format"] = "keras"; }), HasSubstr("not a harbour model"));
    EXPECT_THAT(
        with([](auto& j) { j.erase("input_scaler"); }), HasSubstr("missing \"input_scaler\""));
    EXPECT_THAT(with([](auto& j) { j["network"]["layers"][1]["weights"][0][2] = nullptr; }),
        HasSubstr("/network/layers/1/weights/0/2"));
    EXPECT_THAT(with([](auto& j) { j["network"]["layers"][0]["bias"].erase(0); }),
        HasSubstr("expected 4 values"));
    EXPECT_THAT(with([](auto& j) { j["network"]["hidden_activation"] = "swish"; }),
        HasSubstr("unknown activation 'swish'"));
    EXPECT_THAT(with([](auto& j) { j["output_scaler"]["scale"][1] = 0.0; }),
        HasSubstr("scale must be > 0"));
    EXPECT_THAT(
        with([](auto& j) { j["features"].erase(2); }), HasSubstr("3 inputs but 2 features"));
    EXPECT_THAT(error_of("{\"format\": \"harbour-ann-model\", \"version\": 1, garbage"),
        HasSubstr("truncated or corrupt"));
    EXPECT_THAT(error_of("[1, 2, 3]"), HasSubstr("not a JSON object"));
    EXPECT_THROW(ann::load_model("/nonexistent/dir/model.json"), input_error);
    // Found by files_fuzz: a number JSON cannot hold threw nlohmann's out_of_range, not an
    // input_error (a programs' exit 1 instead of the one-line exit 2).
    std::string huge = good.dump();
    const auto at = huge.find("\"version\":1");
    ASSERT_NE(at, std::string::npos);
    huge.replace(at, 11, "\"version\":0.476e1420180946369");
    EXPECT_THAT(error_of(huge), HasSubstr("truncated or corrupt"));
}

TEST(ann_model_file, non_finite_input_is_a_domain_error_naming_the_feature)
{
    const ann::model m = trained_model();
    Eigen::VectorXd x(3);
    x << 1.0, std::numeric_limits<double>::quiet_NaN(), 0.0;
    try {
        m.predict(x);
        FAIL() << "NaN accepted";
    } catch (const harbour::common::domain_error& e) {
        EXPECT_THAT(e.what(), HasSubstr("'y'"));
    }
    EXPECT_THROW(m.predict(Eigen::VectorXd::Zero(2)), input_error);
}
