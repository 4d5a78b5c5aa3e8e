// harbour::controller without DDS: what the controller accepts as a model, and what it commands.

#include "harbour/ann/features.hpp"
#include "harbour/common/error.hpp"
#include "harbour/controller/ann_policy.hpp"
#include "harbour/controller/controller_model.hpp"
#include "harbour/controller/model_updates.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

namespace ann = harbour::ann;
namespace ctl = harbour::controller;
using harbour::common::domain_error;
using harbour::common::input_error;
using namespace std::chrono_literals;

namespace {

constexpr double deg = std::numbers::pi / 180.0;

// A linear model y = W·standardised(x) + b, written in physical units through the scalers:
// with W = 0 it commands (rudder, rpm) = output mean whatever the state.
ann::model constant_model(double rudder, double rpm, ann::feature_set set = ann::feature_set::paper)
{
    ann::model m;
    m.feature_set = std::string(ann::to_string(set));
    m.features = ann::feature_quantities(set);
    m.targets = ann::target_quantities();
    const int n = static_cast<int>(m.features.size());
    m.network = ann::mlp({n, 2}, ann::activation::identity);
    m.network.layers()[0].weights.setZero();
    m.network.layers()[0].bias.setZero();
    m.input_scaler.mean = Eigen::VectorXd::Zero(n);
    m.input_scaler.scale = Eigen::VectorXd::Ones(n);
    m.output_scaler.mean = Eigen::Vector2d(rudder, rpm);
    m.output_scaler.scale = Eigen::Vector2d(1.0, 1.0);
    return m;
}

std::string refusal(const ann::model& m)
{
    try {
        ctl::prepare(m, "m", 1, "m.json");
    } catch (const input_error& e) {
        return e.what();
    }
    return "";
}

const harbour::guidance::docking_goal berth{};
const harbour::dynamics::state somewhere{10.0, 5.0, 0.3, 2.0, 0.1, 0.01};

ctl::step_context step(std::int64_t k, bool realtime = false, double age_s = 0.0)
{
    return ctl::step_context{"boat1", 7, k, 0.1 * static_cast<double>(k), realtime, age_s};
}

// Step k of run 1 of `vessel`.
ctl::step_context step_of(std::string_view vessel, std::int64_t k)
{
    return ctl::step_context{vessel, 1, k, 0.1 * static_cast<double>(k)};
}

std::shared_ptr<const ctl::controller_model> constant(double rpm, const std::string& id)
{
    return ctl::prepare(constant_model(0, rpm), id, 1, id);
}

} // namespace

TEST(controller_model, accepts_every_feature_recipe_and_reads_its_outputs)
{
    for (auto set :
        {ann::feature_set::paper, ann::feature_set::kinematic, ann::feature_set::berth}) {
        const auto m = ctl::prepare(constant_model(0.1, 450.0, set), "m", 1, "m.json");
        const auto c = ctl::predict_command(*m, somewhere, berth);
        EXPECT_DOUBLE_EQ(c.rudder_rad, 0.1);
        EXPECT_DOUBLE_EQ(c.rpm, 450.0);
    }
}

TEST(controller_model, converts_target_units_and_finds_targets_by_name)
{
    auto m = constant_model(10.0, 7.5); // rudder 10 deg, 7.5 rev/s
    m.targets = {{"rudder", "deg"}, {"rpm", "rev/s"}};
    auto c = ctl::predict_command(*ctl::prepare(m, "m", 1, "m.json"), somewhere, berth);
    EXPECT_NEAR(c.rudder_rad, 10.0 * deg, 1e-15);
    EXPECT_DOUBLE_EQ(c.rpm, 450.0);

    auto swapped = constant_model(300.0, -0.2); // outputs in the other order
    swapped.targets = {{"rpm", "rpm"}, {"rudder", "rad"}};
    c = ctl::predict_command(*ctl::prepare(swapped, "m", 1, "m.json"), somewhere, berth);
    EXPECT_DOUBLE_EQ(c.rudder_rad, -0.2);
    EXPECT_DOUBLE_EQ(c.rpm, 300.0);
}

TEST(controller_model, refuses_inputs_the_state_cannot_supply)
{
    auto m = constant_model(0, 0);
    m.feature_set = "sonar";
    EXPECT_NE(refusal(m).find("the state cannot supply"), std::string::npos) << refusal(m);
    EXPECT_NE(refusal(m).find("sonar"), std::string::npos);

    m = constant_model(0, 0);
    m.features[2] = {"depth", "m"}; // recipe name right, quantities wrong
    EXPECT_NE(refusal(m).find("depth [m]"), std::string::npos) << refusal(m);

    m = constant_model(0, 0);
    m.features[2].unit = "deg"; // the recipe feeds rad
    EXPECT_NE(refusal(m).find("psi [deg]"), std::string::npos) << refusal(m);
}

TEST(controller_model, refuses_unknown_targets_and_units)
{
    auto m = constant_model(0, 0);
    m.targets[1] = {"throttle", "%"};
    EXPECT_NE(refusal(m).find("throttle"), std::string::npos) << refusal(m);
    m = constant_model(0, 0);
    m.targets[0].unit = "grad";
    EXPECT_NE(refusal(m).find("'grad'"), std::string::npos) << refusal(m);
    EXPECT_EQ(refusal(constant_model(0, 0)), "");
}

TEST(controller_model, file_errors_name_the_file)
{
    try {
        ctl::load_file("/nonexistent/model.json");
        FAIL();
    } catch (const input_error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/model.json"), std::string::npos);
    }
    const std::string text = ann::to_text(constant_model(0, 400));
    EXPECT_THROW(ctl::parse_update(text.substr(0, text.size() / 2), "m", 2), input_error);
    EXPECT_EQ(ctl::parse_update(text, "m", 2)->version, 2u);
}

TEST(ann_policy, clamps_to_the_ship_limits_and_counts)
{
    ctl::policy_options o; // default limits: ±35°, rpm [0, 1200]
    ctl::ann_policy p(o, ctl::prepare(constant_model(50 * deg, 2000), "big", 1, "big"));
    auto c = p.decide(step(0), somewhere, berth);
    EXPECT_DOUBLE_EQ(c.rudder_rad, o.lim.rudder_max_rad);
    EXPECT_DOUBLE_EQ(c.rpm, o.lim.rpm_max);
    ctl::ann_policy q(o, ctl::prepare(constant_model(-50 * deg, -30), "neg", 1, "neg"));
    c = q.decide(step(0), somewhere, berth);
    EXPECT_DOUBLE_EQ(c.rudder_rad, -o.lim.rudder_max_rad);
    EXPECT_DOUBLE_EQ(c.rpm, 0.0);
    q.decide(step(1), somewhere, berth);
    EXPECT_EQ(q.counters().rudder_clamped.load(), 2u);
    EXPECT_EQ(q.counters().rpm_clamped.load(), 2u);
    EXPECT_NE(q.summary().find("rudder clamped 2, rpm clamped 2"), std::string::npos);
}

TEST(ann_policy, the_paper_features_need_the_pose_the_others_velocity_too)
{
    ctl::ann_policy paper({}, ctl::prepare(constant_model(0.2, 500), "p", 1, "p"));
    ctl::ann_policy kin(
        {}, ctl::prepare(constant_model(0.2, 500, ann::feature_set::kinematic), "k", 1, "k"));
    ctl::ann_policy none({}, nullptr);
    EXPECT_TRUE(paper.needs("boat1").pose);
    EXPECT_FALSE(paper.needs("boat1").velocity);
    EXPECT_TRUE(kin.needs("boat1").pose);
    EXPECT_TRUE(kin.needs("boat1").velocity);
    EXPECT_TRUE(none.needs("boat1").velocity); // no model: answered rpm 0 anyway
}

TEST(ann_policy, non_finite_output_is_a_domain_error)
{
    auto m = constant_model(0, 400);
    m.network.layers()[0].weights(1, 0) = 1e308; // rpm ∝ x: overflows for any x ≥ 2
    ctl::ann_policy p({}, ctl::prepare(m, "m", 1, "m"));
    EXPECT_THROW(p.decide(step(0), somewhere, berth), domain_error);
    EXPECT_EQ(p.counters().non_finite.load(), 1u);
}

TEST(ann_policy, no_model_gives_rpm_0)
{
    ctl::ann_policy p({}, nullptr);
    EXPECT_DOUBLE_EQ(p.decide(step(0), somewhere, berth).rpm, 0.0);
    EXPECT_EQ(p.counters().no_model.load(), 1u);
}

TEST(ann_policy, an_offered_model_answers_from_the_next_step_on)
{
    ctl::ann_policy p({}, ctl::prepare(constant_model(0, 400), "a", 1, "a"));
    EXPECT_DOUBLE_EQ(p.decide(step(0), somewhere, berth).rpm, 400.0);
    p.offer(ctl::prepare(constant_model(0, 333), "b", 2, "b"));
    EXPECT_EQ(p.newest()->id, "b");
    EXPECT_DOUBLE_EQ(p.decide(step(1), somewhere, berth).rpm, 333.0);
    // Two offers between steps: the later one wins.
    p.offer(ctl::prepare(constant_model(0, 111), "c", 3, "c"));
    p.offer(ctl::prepare(constant_model(0, 222), "d", 4, "d"));
    EXPECT_DOUBLE_EQ(p.decide(step(2), somewhere, berth).rpm, 222.0);
    EXPECT_EQ(p.counters().swaps.load(), 2u);
}

TEST(model_loader, good_update_taken_bad_one_refused_old_model_kept)
{
    ctl::ann_policy p({}, ctl::prepare(constant_model(0, 400), "a", 1, "a"));
    ctl::model_loader loader(p);
    auto unknown = constant_model(0, 999);
    unknown.feature_set = "lidar";
    loader.submit(ann::to_text(unknown), "x", 2);
    loader.submit("{\"format\": \"harbour-ann-model\", \"version\"", "y", 3); // truncated
    ASSERT_TRUE(loader.wait_idle(5s));
    EXPECT_EQ(loader.counters().rejected.load(), 2u);
    EXPECT_DOUBLE_EQ(p.decide(step(0), somewhere, berth).rpm, 400.0);
    loader.submit(ann::to_text(constant_model(0, 333)), "z", 4);
    ASSERT_TRUE(loader.wait_idle(5s));
    EXPECT_EQ(loader.counters().accepted.load(), 1u);
    EXPECT_DOUBLE_EQ(p.decide(step(1), somewhere, berth).rpm, 333.0);
}

TEST(ann_policy, each_vessel_is_answered_by_its_own_model_and_the_rest_by_the_default)
{
    ctl::ann_policy p({}, constant(400, "default"),
        ctl::vessel_models{{"boat1", constant(100, "one")}, {"boat2", constant(200, "two")}});
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat1", 0), somewhere, berth).rpm, 100.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat2", 0), somewhere, berth).rpm, 200.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat3", 0), somewhere, berth).rpm, 400.0);
    EXPECT_EQ(p.model_for("boat1")->id, "one");
    EXPECT_EQ(p.model_for("boat3")->id, "default");
    EXPECT_EQ(p.model_for("")->id, "default");
    EXPECT_EQ(p.newest("boat3"), nullptr); // no model of its own
    EXPECT_EQ(p.vessels_with_models(), (std::vector<std::string>{"boat1", "boat2"}));
    EXPECT_EQ(p.counters().vessel_models.load(), 2u);
    EXPECT_EQ(p.counters().swaps.load(), 0u); // a vessel's first model is no swap
    const std::string summary = p.summary();
    EXPECT_NE(summary.find("model 'default' v1"), std::string::npos) << summary;
    EXPECT_NE(summary.find("vessel models 2"), std::string::npos) << summary;
    EXPECT_NE(p.summary("boat2").find("model 'two' v1"), std::string::npos);
}

TEST(ann_policy, a_swap_for_one_vessel_leaves_the_others_answers_alone)
{
    ctl::ann_policy p({}, constant(400, "default"),
        ctl::vessel_models{{"boat1", constant(100, "one")}, {"boat2", constant(200, "two")}});
    int offers = 0;
    p.on_offer([&] { ++offers; });
    for (std::int64_t k = 0; k < 3; ++k) {
        p.decide(step_of("boat1", k), somewhere, berth);
        p.decide(step_of("boat2", k), somewhere, berth);
        p.decide(step_of("boat3", k), somewhere, berth);
    }
    p.offer("boat1", constant(111, "one-b"));
    EXPECT_EQ(offers, 1);
    // Parked until boat1's next step; the other vessels go on as before.
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat2", 3), somewhere, berth).rpm, 200.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat3", 3), somewhere, berth).rpm, 400.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat1", 3), somewhere, berth).rpm, 111.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat2", 4), somewhere, berth).rpm, 200.0);
    EXPECT_EQ(p.counters().swaps.load(), 1u);
    // A new default reaches only the vessels without a model of their own.
    p.offer(constant(333, "default-b"));
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat1", 4), somewhere, berth).rpm, 111.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat2", 5), somewhere, berth).rpm, 200.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat3", 4), somewhere, berth).rpm, 333.0);
    EXPECT_EQ(p.counters().swaps.load(), 2u);
    // A vessel that gets a model of its own leaves the default.
    p.offer("boat3", constant(303, "three"));
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat3", 5), somewhere, berth).rpm, 303.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat4", 0), somewhere, berth).rpm, 333.0);
    EXPECT_EQ(p.counters().vessel_models.load(), 3u);
    EXPECT_EQ(offers, 3);
}

TEST(ann_policy, a_vessel_model_without_a_default_leaves_the_others_at_rpm_0)
{
    ctl::ann_policy p({}, nullptr);
    p.offer("boat2", constant(200, "two"));
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat2", 0), somewhere, berth).rpm, 200.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat1", 0), somewhere, berth).rpm, 0.0);
    EXPECT_EQ(p.counters().no_model.load(), 1u);
    EXPECT_EQ(p.model_for("boat1"), nullptr);
    EXPECT_NE(p.summary().find("model none; vessel models 1"), std::string::npos) << p.summary();
}

TEST(model_loader, an_update_for_one_vessel_is_offered_for_that_vessel)
{
    ctl::ann_policy p({}, constant(400, "default"));
    ctl::model_loader loader(p);
    loader.submit(ann::to_text(constant_model(0, 222)), "two", 5, "boat2");
    ASSERT_TRUE(loader.wait_idle(5s));
    EXPECT_EQ(p.newest("boat2")->version, 5u);
    EXPECT_EQ(p.newest()->id, "default");
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat2", 0), somewhere, berth).rpm, 222.0);
    EXPECT_DOUBLE_EQ(p.decide(step_of("boat1", 0), somewhere, berth).rpm, 400.0);
}
