// harbour-controller among real processes (harbour-plant, harbour-pilot, harbour-logger) on
// loopback, one DDS domain per case (70–77); a test-side participant plays the CLI (DockingGoal,
// RunControl, ModelUpdate) and records what the processes publish.

#include "cli_harness.hpp"
#include "constant_model.hpp"
#include "harbour/ann/features.hpp"
#include "harbour/ann/fit.hpp"
#include "harbour/ann/model.hpp"
#include "harbour/dataset/dataset.hpp"
#include "harbour/dds/dds.hpp"
#include "harbour/dynamics/ship.hpp"
#include "harbour/logstore/models.hpp"
#include "harbour/logstore/reader.hpp"
#include "harbour/logstore/writer.hpp"
#include "test_process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ann = harbour::ann;
namespace dds = harbour::dds;
using harbour::test::deg;
using namespace std::chrono_literals;
using steady = std::chrono::steady_clock;

namespace {

const std::string vessel = "boat1";
const harbour::test::suite_files suite(HARBOUR_TEST_OUT_DIR);

using harbour::test::constant_model;

// The same commands from a network with `layers` hidden ReLU layers of `width` units, all
// weights zero: a model file of some size, to parse while a run goes on.
ann::model big_constant_model(double rudder_rad, double rpm, int layers, int width)
{
    ann::model m = constant_model(rudder_rad, rpm);
    std::vector<int> sizes{3};
    for (int i = 0; i < layers; ++i) {
        sizes.push_back(width);
    }
    sizes.push_back(2);
    m.network = ann::mlp(sizes, ann::activation::relu);
    for (auto& l : m.network.layers()) {
        l.weights.setZero();
        l.bias.setZero();
    }
    return m;
}

std::string write_file(const std::string& path, const std::string& text)
{
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
    return path;
}

// The controller's runs: it is the commander, and a step may wait 5 s for its answer.
struct run_spec : harbour::test::run_spec {
    run_spec()
    {
        step_timeout_s = 5.0;
        commander = "controller";
    }
};

// The CLI's side of the protocol plus ModelUpdate, and recorders of the commands. Each wait for
// samples is cut at 50 ms.
class harness : public harbour::test::cli_harness {
public:
    explicit harness(int domain)
        : cli_harness(domain, 50ms)
        , t_command_(participant())
        , t_update_(participant())
        , w_update_(participant(), t_update_, dds::qos::latched())
        , r_command_(participant(), t_command_, dds::qos::state_stream())
        , c_command_(r_command_)
        , t_presence_(participant())
        , r_presence_(participant(), t_presence_, dds::qos::presence())
        , c_presence_(r_presence_)
    {
        watch(c_command_, 3);
        watch(c_presence_, 4);
    }

    // The model the process named `name` announces in its Presence (empty: none, or no Presence).
    std::pair<std::string, std::uint32_t> announced_model(const std::string& name) const
    {
        const auto it = models_.find(name);
        return it == models_.end() ? std::pair<std::string, std::uint32_t>() : it->second;
    }

    // A ModelUpdate for `for_vessel` ("" the default model).
    void publish_model(const std::string& model_id, std::uint32_t version, const std::string& text,
        const std::string& for_vessel = vessel)
    {
        harbour_msg_ModelUpdate u{};
        dds::set_string(u.vessel_id, for_vessel);
        dds::set_string(u.model_id, model_id);
        u.version = version;
        std::string copy = text; // model_json is a non-const char*
        u.model_json = copy.data();
        w_update_.write(u);
    }

    // Plays the plant for one state measured `age` ago (a real-time plant's stamp).
    void fake_state(std::uint32_t run, long long step, std::chrono::nanoseconds age)
    {
        if (!w_state_) {
            w_state_.emplace(participant(), state_topic(), dds::qos::state_stream());
        }
        harbour_msg_ShipState s{};
        dds::set_string(s.vessel_id, vessel);
        s.run_id = run;
        s.step = step;
        s.t = 0.1 * static_cast<double>(step);
        s.u = 2.0;
        s.valid = harbour_msg_STATE_VALID_POSE | harbour_msg_STATE_VALID_VELOCITY;
        s.measured_ns = dds_time() - age.count();
        w_state_->write(s);
    }
    bool wait_state_reader(std::chrono::nanoseconds timeout)
    {
        if (!w_state_) {
            w_state_.emplace(participant(), state_topic(), dds::qos::state_stream());
        }
        return w_state_->wait_for_readers(1, timeout);
    }

    // Samples of one run by step (a repeated step would show up as a count > 1).
    std::map<long long, std::vector<harbour_msg_ShipState>> states(std::uint32_t run) const
    {
        return by_step(all_states(), run);
    }
    std::map<long long, std::vector<harbour_msg_ShipCommand>> commands(std::uint32_t run) const
    {
        return by_step(commands_, run);
    }
    long long last_state_step(std::uint32_t run) const
    {
        long long k = -1;
        for (const auto& s : all_states()) {
            if (s.run_id == run) {
                k = std::max<long long>(k, s.step);
            }
        }
        return k;
    }
    // The same for run `run` of vessel `v` (several vessels may run the same run id at once).
    std::map<long long, std::vector<harbour_msg_ShipCommand>> commands(
        std::uint32_t run, const std::string& v) const
    {
        return by_step(of_vessel(commands_, v), run);
    }
    long long last_state_step(std::uint32_t run, const std::string& v) const
    {
        const auto steps = by_step(of_vessel(all_states(), v), run);
        return steps.empty() ? -1 : steps.rbegin()->first;
    }

private:
    template <class T>
    static std::vector<T> of_vessel(const std::vector<T>& all, const std::string& v)
    {
        std::vector<T> out;
        std::copy_if(all.begin(), all.end(), std::back_inserter(out),
            [&](const T& s) { return dds::get_string(s.vessel_id) == v; });
        return out;
    }
    template <class T>
    static std::map<long long, std::vector<T>> by_step(const std::vector<T>& all, std::uint32_t run)
    {
        std::map<long long, std::vector<T>> steps;
        for (const auto& s : all) {
            if (s.run_id == run) {
                steps[s.step].push_back(s);
            }
        }
        return steps;
    }

    void drain() override
    {
        cli_harness::drain();
        r_command_.take(commands_);
        r_presence_.take_each([&](const harbour_msg_Presence& p, const dds_sample_info_t&) {
            models_[std::string(dds::get_string(p.name))]
                = {std::string(dds::get_string(p.model_id)), p.model_version};
        });
    }

    dds::topic<harbour_msg_ShipCommand> t_command_;
    dds::topic<harbour_msg_ModelUpdate> t_update_;
    dds::writer<harbour_msg_ModelUpdate> w_update_;
    std::optional<dds::writer<harbour_msg_ShipState>> w_state_;
    dds::reader<harbour_msg_ShipCommand> r_command_;
    dds::read_condition c_command_;
    std::vector<harbour_msg_ShipCommand> commands_;
    dds::topic<harbour_msg_Presence> t_presence_;
    dds::reader<harbour_msg_Presence> r_presence_;
    dds::read_condition c_presence_;
    std::map<std::string, std::pair<std::string, std::uint32_t>> models_; // by Presence name
};

// Waits until the logger has committed run `run_id` with an outcome.
std::optional<harbour::logstore::run_info> wait_logged(
    const std::string& db, std::int64_t run_id, std::chrono::milliseconds timeout)
{
    const auto deadline = steady::now() + timeout;
    for (;;) {
        try {
            if (std::filesystem::exists(db)) {
                harbour::logstore::reader r(db);
                // The terminal event can be committed while the run's last commands are still
                // on their way to the logger; the run is settled once the logger has decided
                // its completeness, which it does only when every stream has caught up or the
                // run is given up on.
                auto info = r.run(run_id);
                if (info && info->outcome && !info->outcome->empty() && info->complete) {
                    return info;
                }
            }
        } catch (const std::exception&) {
            // The logger may be creating the schema; try again.
        }
        if (steady::now() >= deadline) {
            return std::nullopt;
        }
        std::this_thread::sleep_for(50ms);
    }
}

} // namespace

// (a) Behaviour cloning end to end: the pilot flies a small calm campaign (5 headings), the
// logger records it, the test trains a small network on the log, and the controller — another
// process, given the model file — docks from 15°, a heading no training run started from.
TEST(controller, model_trained_on_a_small_campaign_docks_from_an_unseen_heading)
{
    constexpr int domain = 70;
    const std::string db = suite.path("campaign.db");
    std::filesystem::remove(db);
    std::filesystem::remove(db + "-wal");
    std::filesystem::remove(db + "-shm");
    auto logger = suite.start(HARBOUR_LOGGER_EXE, "logger", domain, {"--db", db});
    // Step 0 waits for the commander, the logger and this harness.
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "3"});
    auto pilot = suite.start(HARBOUR_PILOT_EXE, "pilot", domain);
    harness h(domain);

    const std::vector<double> headings{-60, -30, 0, 30, 60};
    const auto t0 = steady::now();
    for (std::size_t i = 0; i < headings.size(); ++i) {
        run_spec r;
        r.run_id = static_cast<std::uint32_t>(i + 1);
        r.heading_deg = headings[i];
        r.commander = "pilot";
        h.start(r);
        const auto e = h.wait_terminal(r.run_id, 60s);
        ASSERT_TRUE(e.has_value()) << "pilot run from " << headings[i] << "°: no end\n"
                                   << plant->output();
        ASSERT_EQ(e->kind, harbour_msg_EVENT_DOCKED) << dds::get_string(e->reason);
        const auto logged = wait_logged(db, r.run_id, 20s);
        ASSERT_TRUE(logged.has_value()) << logger->output();
        EXPECT_EQ(*logged->outcome, "DOCKED");
    }
    const double campaign_s = std::chrono::duration<double>(steady::now() - t0).count();
    pilot->signal(SIGTERM);
    ASSERT_EQ(pilot->wait_exit(5s), 0) << pilot->output();

    // Train on every logged pilot sample (the test is the closed loop, not a held-out MSE).
    harbour::dataset::selection sel;
    sel.condition = harbour::dataset::condition_filter::calm;
    sel.commander = "pilot";
    sel.only_docked = true;
    const auto samples = harbour::dataset::load(db, sel, ann::feature_set::paper);
    ASSERT_EQ(samples.runs.size(), headings.size());
    ASSERT_GT(samples.x.cols(), 5000);
    ann::split_data raw;
    raw.x_train = samples.x;
    raw.y_train = samples.y;
    const auto prepared = ann::prepare(raw);
    ann::train_options o;
    o.epochs = 300;
    o.seed = 1;
    const ann::architecture arch{ann::activation::relu, 2, 12};
    const auto t_train = steady::now();
    const auto ev = ann::train_and_evaluate(prepared, arch, o);
    const double train_s = std::chrono::duration<double>(steady::now() - t_train).count();
    ASSERT_TRUE(ev.error.empty()) << ev.error;
    ann::model m;
    m.network = ev.result.network;
    m.input_scaler = prepared.input_scaler;
    m.output_scaler = prepared.output_scaler;
    m.feature_set = "paper";
    m.features = ann::feature_quantities(ann::feature_set::paper);
    m.targets = ann::target_quantities();
    m.metrics = {{"train_mse", ev.train_mse}};
    m.provenance = {{"data", harbour::dataset::data_json(samples, sel)}, {"epochs", o.epochs}};
    const std::string model_path = suite.path("model.json");
    ann::save_model(m, model_path);

    auto controller
        = suite.start(HARBOUR_CONTROLLER_EXE, "controller", domain, {"--model", model_path});
    std::printf("campaign of %zu runs %.1f s wall, %lld samples; training %s, %d epochs: %.2f s "
                "(mse %.4f)\n",
        headings.size(), campaign_s, static_cast<long long>(samples.x.cols()),
        ann::describe(arch).c_str(), o.epochs, train_s, ev.train_mse);
    // Headings between and beside the training ones; none was flown by the pilot.
    const std::vector<double> unseen{15.0, -45.0};
    for (std::size_t i = 0; i < unseen.size(); ++i) {
        run_spec r;
        r.run_id = static_cast<std::uint32_t>(10 + i);
        r.heading_deg = unseen[i];
        h.start(r);
        const auto e = h.wait_terminal(r.run_id, 90s);
        ASSERT_TRUE(e.has_value()) << controller->output() << plant->output();
        std::printf("ANN from %.0f°: %s at t %.1f s, x %.2f m, y %.2f m, psi %.2f°\n", unseen[i],
            dds::event_kind_name(e->kind), e->t, e->x, e->y, e->psi / deg);
        ASSERT_EQ(e->kind, harbour_msg_EVENT_DOCKED) << dds::get_string(e->reason) << "\n"
                                                     << controller->output();
        EXPECT_EQ(dds::get_string(e->origin), "controller");
        // The berth box at 5 %, checked here from the event's state.
        EXPECT_LE(std::abs(e->x - 75.0), 0.05 * 75.0);
        EXPECT_LE(std::abs(e->y - 35.0), 0.05 * 35.0);
        EXPECT_LE(std::abs(e->psi - 15.0 * deg), 0.05 * 15.0 * deg);
        // Every step answered once, by the network (source ANN), the docked one with rpm 0.
        ASSERT_TRUE(h.pump_until(
            [&] {
                return h.last_state_step(r.run_id) >= e->step + 1
                    && h.commands(r.run_id).size() >= static_cast<std::size_t>(e->step + 1);
            },
            5s));
        const auto cmds = h.commands(r.run_id);
        ASSERT_EQ(cmds.size(), static_cast<std::size_t>(e->step + 1));
        for (const auto& [k, c] : cmds) {
            // More than one only when the plant re-sent an unanswered state (a stall of 0.25 s
            // on a loaded machine): the controller then repeats its answer, the policy is not
            // asked again.
            ASSERT_GE(c.size(), 1u) << "step " << k;
            for (const auto& again : c) {
                EXPECT_EQ(again.source, harbour_msg_COMMANDER_ANN) << "step " << k;
                EXPECT_EQ(again.rpm, c[0].rpm) << "step " << k << " answered differently";
                EXPECT_EQ(again.rudder, c[0].rudder) << "step " << k << " answered differently";
            }
        }
        EXPECT_EQ(cmds.rbegin()->second[0].rpm, 0.0);
        const auto logged = wait_logged(db, r.run_id, 20s);
        ASSERT_TRUE(logged.has_value());
        EXPECT_EQ(*logged->outcome, "DOCKED");
        EXPECT_EQ(logged->commander, "controller");
        EXPECT_EQ(logged->complete, std::optional<bool>(true))
            << logged->complete_detail.value_or("");
        EXPECT_EQ(logged->gaps, 0);
    }

    controller->signal(SIGTERM);
    EXPECT_EQ(controller->wait_exit(5s), 0) << controller->output();
    EXPECT_NE(controller->output().find("controller summary: runs 2 (docked 2"), std::string::npos)
        << controller->output();
    plant->signal(SIGTERM);
    logger->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
    EXPECT_EQ(logger->wait_exit(10s), 0) << logger->output();
}

// (b) A newer ModelUpdate mid-run is taken between two steps: every step answered exactly once,
// the run goes on, and the commands switch from the old model's rpm to the new one's at one
// step. A not-newer and a bad update change nothing.
TEST(controller, hot_swap_mid_run_misses_no_step)
{
    constexpr int domain = 71;
    const std::string a = write_file(suite.path("a.json"), ann::to_text(constant_model(0.0, 400)));
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "2"});
    auto controller = suite.start(HARBOUR_CONTROLLER_EXE, "controller", domain, {"--model", a});
    harness h(domain);
    run_spec r;
    r.time_limit_s = 100000; // ended by STOP
    h.start(r);
    ASSERT_TRUE(h.pump_until([&] { return h.last_state_step(1) >= 100; }, 30s))
        << plant->output() << controller->output();
    const std::string big = ann::to_text(big_constant_model(0.0, 333, 4, 200));
    h.publish_model("swap", 1, big);
    // boat1's own model now (the update names it), in place of the default (a.json).
    const std::string a_id = std::filesystem::path(a).filename().string();
    ASSERT_TRUE(controller->wait_output("replacing '" + a_id + "' v0", 10s))
        << controller->output();
    const auto commands_333 = [&] {
        for (const auto& [k, c] : h.commands(1)) {
            if (c.front().rpm == 333.0) {
                return true;
            }
        }
        return false;
    };
    ASSERT_TRUE(h.pump_until(commands_333, 10s));
    // Same model_id, same version: ignored. Then a newer one the state cannot feed: refused.
    h.publish_model("swap", 1, ann::to_text(constant_model(0.0, 222)));
    ASSERT_TRUE(controller->wait_output("ignored: v1 is already known", 10s))
        << controller->output();
    auto lidar = constant_model(0.0, 111);
    lidar.feature_set = "lidar";
    h.publish_model("swap", 2, ann::to_text(lidar));
    ASSERT_TRUE(controller->wait_output("ModelUpdate 'swap' v2 rejected", 10s))
        << controller->output();
    h.pump_until([] { return false; }, 20ms); // what arrived meanwhile
    const long long after_bad = h.last_state_step(1);
    ASSERT_TRUE(h.pump_until([&] { return h.last_state_step(1) >= after_bad + 50; }, 30s));
    h.stop(1);
    const auto e = h.wait_terminal(1, 10s);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->kind, harbour_msg_EVENT_STOPPED) << dds::get_string(e->reason);
    ASSERT_TRUE(h.pump_until([&] { return h.commands(1).size() >= h.states(1).size() - 1; }, 5s));

    const auto states = h.states(1);
    const auto cmds = h.commands(1);
    const long long last = states.rbegin()->first;
    ASSERT_EQ(states.size(), static_cast<std::size_t>(last + 1)) << "a state step is missing";
    long long switch_step = -1;
    for (long long k = 0; k < last; ++k) {
        const auto it = cmds.find(k);
        ASSERT_NE(it, cmds.end()) << "no command for step " << k;
        const double rpm = it->second[0].rpm;
        // A re-sent state is answered again with the same command, never by another model.
        for (const auto& again : it->second) {
            ASSERT_EQ(again.rpm, rpm) << "step " << k << " answered differently";
        }
        if (switch_step < 0) {
            if (rpm == 333.0) {
                switch_step = k;
            } else {
                ASSERT_EQ(rpm, 400.0) << "step " << k;
            }
        } else {
            ASSERT_EQ(rpm, 333.0) << "step " << k << " (new model from step " << switch_step << ")";
        }
    }
    std::printf("swap: ModelUpdate of %zu bytes published after step 100, new model from step %lld "
                "of %lld, every step answered once\n",
        big.size(), switch_step, last);
    EXPECT_GT(switch_step, 100);
    EXPECT_LT(switch_step, after_bad);
    EXPECT_NE(
        controller->output().find("step " + std::to_string(switch_step) + " "), std::string::npos)
        << controller->output();

    controller->signal(SIGINT);
    EXPECT_EQ(controller->wait_exit(5s), 0);
    const std::string out = controller->output();
    EXPECT_NE(out.find("model swaps 1"), std::string::npos) << out;
    EXPECT_NE(out.find("not newer 1, accepted 1, rejected 1"), std::string::npos) << out;
    plant->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
    // For the record (not asserted: a loaded 2-core machine can stretch any single step).
    for (const auto* needle : {"parsed and checked in", "lockstep wait"}) {
        const std::string o = std::string(needle)[0] == 'p' ? out : plant->output();
        const auto at = o.find(needle);
        if (at != std::string::npos) {
            std::printf("  ...%s\n", o.substr(at, o.find_first_of(";)", at) - at).c_str());
        }
    }
}

// A controller started without --model takes the ModelUpdate published before it started
// (TRANSIENT_LOCAL) and steers with it from the first step.
TEST(controller, late_joiner_takes_the_latched_model_update)
{
    constexpr int domain = 76;
    harness h(domain);
    h.publish_model("latched", 4, ann::to_text(constant_model(-0.05, 350)));
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "2"});
    auto controller = suite.start(HARBOUR_CONTROLLER_EXE, "controller", domain);
    ASSERT_TRUE(controller->wait_output("ModelUpdate 'latched' v4 accepted", 10s))
        << controller->output();
    run_spec r;
    r.time_limit_s = 5;
    h.start(r);
    const auto e = h.wait_terminal(1, 20s);
    ASSERT_TRUE(e.has_value()) << plant->output();
    EXPECT_EQ(e->kind, harbour_msg_EVENT_TIMEOUT) << dds::get_string(e->reason);
    ASSERT_TRUE(h.pump_until([&] { return h.commands(1).size() >= 50; }, 5s));
    for (const auto& [k, c] : h.commands(1)) {
        ASSERT_EQ(c.front().rpm, 350.0) << "step " << k;
        ASSERT_EQ(c.front().rudder, -0.05) << "step " << k;
    }
    controller->signal(SIGTERM);
    EXPECT_EQ(controller->wait_exit(5s), 0);
    EXPECT_NE(controller->output().find("before any model 0"), std::string::npos)
        << controller->output();
    plant->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
}

// (c) Real time: the plant notices a killed controller through liveliness and goes to rpm 0
// within 0.5 s (its step timeout is 30 s, so staleness alone could not be this quick).
TEST(controller, killed_controller_in_real_time_puts_the_plant_at_rpm_0)
{
    constexpr int domain = 72;
    const std::string model
        = write_file(suite.path("m.json"), ann::to_text(constant_model(0, 600)));
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain);
    auto controller = suite.start(HARBOUR_CONTROLLER_EXE, "controller", domain, {"--model", model});
    harness h(domain);
    run_spec r;
    r.mode = harbour_msg_MODE_REALTIME;
    r.u0 = 3.0; // under way, so that losing thrust shows in the speed
    r.step_timeout_s = 30;
    r.time_limit_s = 60;
    h.start(r);
    ASSERT_TRUE(h.pump_until([&] { return h.last_state_step(1) >= 30; }, 20s)) << plant->output();
    ASSERT_TRUE(plant->wait_output("commands from 'controller' in force", 1s)) << plant->output();
    // Timed by the plant's own log stamp (ms), not by when this test saw the line.
    const auto killed = std::chrono::system_clock::now();
    controller->signal(SIGKILL);
    const auto said = plant->logged_at("lost (liveliness): rpm 0", 3s);
    ASSERT_TRUE(said.has_value()) << plant->output();
    const double after_s = std::chrono::duration<double>(*said - killed).count();
    std::printf("plant at rpm 0 %.3f s after the controller was killed\n", after_s);
    EXPECT_LT(after_s, 0.5);
    // And the boat does slow down: the surge speed 5 s later is clearly lower.
    const long long k_kill = h.last_state_step(1);
    ASSERT_TRUE(h.pump_until([&] { return h.last_state_step(1) >= k_kill + 50; }, 10s));
    const auto states = h.states(1);
    const double u_kill = states.at(k_kill).front().u;
    const double u_later = states.at(k_kill + 50).front().u;
    EXPECT_GT(u_kill, 2.0);
    EXPECT_LT(u_later, 0.9 * u_kill) << "u " << u_kill << " → " << u_later;
    h.stop(1);
    plant->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
}

// (c') A ShipState that is already old when it arrives (real time) gets rpm 0, rudder held; a
// fresh one is steered again. The test plays the plant, stamping its states in the past.
TEST(controller, stale_state_in_real_time_gets_rpm_0)
{
    constexpr int domain = 73;
    const std::string model
        = write_file(suite.path("m.json"), ann::to_text(constant_model(0.1, 500)));
    auto controller = suite.start(
        HARBOUR_CONTROLLER_EXE, "controller", domain, {"--model", model, "--stale-after", "0.5"});
    harness h(domain);
    ASSERT_TRUE(h.wait_state_reader(10s));
    run_spec r;
    r.mode = harbour_msg_MODE_REALTIME;
    h.start(r);
    std::this_thread::sleep_for(500ms); // RunControl and goal are latched: let them land first
    h.fake_state(1, 0, 0ms);
    ASSERT_TRUE(h.pump_until([&] { return h.commands(1).count(0) != 0; }, 10s))
        << controller->output();
    h.fake_state(1, 1, 2s);
    ASSERT_TRUE(h.pump_until([&] { return h.commands(1).count(1) != 0; }, 10s));
    h.fake_state(1, 2, 0ms);
    ASSERT_TRUE(h.pump_until([&] { return h.commands(1).count(2) != 0; }, 10s));
    const auto c = h.commands(1);
    EXPECT_EQ(c.at(0).front().rpm, 500.0);
    EXPECT_EQ(c.at(1).front().rpm, 0.0);
    EXPECT_EQ(c.at(1).front().rudder, 0.1); // held
    EXPECT_EQ(c.at(2).front().rpm, 500.0);
    EXPECT_TRUE(controller->wait_output("old (> 0.50 s): rpm 0", 2s)) << controller->output();
    controller->signal(SIGTERM);
    EXPECT_EQ(controller->wait_exit(5s), 0);
    EXPECT_NE(controller->output().find("no state 1 of which stale 1"), std::string::npos)
        << controller->output();
}

// A network whose output overflows: FAULT from the controller, that step answered with rpm 0,
// and the plant ends the run.
TEST(controller, non_finite_output_faults_with_rpm_0)
{
    constexpr int domain = 74;
    auto m = constant_model(0.0, 400);
    m.input_scaler.scale(0) = 1e-300; // x standardised to ~1e300·x, …
    m.network.layers()[0].weights(1, 0) = 1e300; // … times 1e300: inf once x ≠ 0
    const std::string model = write_file(suite.path("m.json"), ann::to_text(m));
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "2"});
    auto controller = suite.start(HARBOUR_CONTROLLER_EXE, "controller", domain, {"--model", model});
    harness h(domain);
    h.start(run_spec{});
    const auto e = h.wait_terminal(1, 20s);
    ASSERT_TRUE(e.has_value()) << controller->output();
    EXPECT_EQ(e->kind, harbour_msg_EVENT_FAULT);
    EXPECT_EQ(dds::get_string(e->origin), "controller");
    EXPECT_NE(std::string(dds::get_string(e->reason)).find("not finite"), std::string::npos)
        << dds::get_string(e->reason);
    EXPECT_GE(e->step, 1);
    ASSERT_TRUE(h.pump_until([&] { return h.commands(1).count(e->step) != 0; }, 5s));
    const auto cmds = h.commands(1);
    EXPECT_EQ(cmds.at(0).front().rpm, 400.0);
    EXPECT_EQ(cmds.at(e->step).front().rpm, 0.0);
    EXPECT_EQ(cmds.rbegin()->first, e->step);
    controller->signal(SIGTERM);
    EXPECT_EQ(controller->wait_exit(5s), 0);
    EXPECT_NE(controller->output().find("non-finite outputs 1"), std::string::npos);
    plant->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
}

// (e) One controller, a model per vessel: boat1 and boat2 have models of their own (--model
// ID=FILE), boat3 takes the default (--model FILE). Three runs at once on one plant are each
// answered by their vessel's model, and a ModelUpdate for boat2 changes boat2's answers alone.
TEST(controller, each_vessel_is_steered_by_its_own_model)
{
    constexpr int domain = 77;
    const std::string d
        = write_file(suite.path("default.json"), ann::to_text(constant_model(0.0, 300)));
    const std::string one
        = write_file(suite.path("boat1.json"), ann::to_text(constant_model(0.1, 400)));
    const std::string two
        = write_file(suite.path("boat2.json"), ann::to_text(constant_model(-0.1, 500)));
    auto plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "2"});
    auto controller = suite.start(HARBOUR_CONTROLLER_EXE, "controller", domain,
        {"--model", d, "--model", "boat1=" + one, "--model", "boat2=" + two});
    harness h(domain);
    const std::vector<std::string> vessels{"boat1", "boat2", "boat3"};
    for (const auto& v : vessels) {
        run_spec r;
        r.vessel = v;
        r.time_limit_s = 100000; // ended by STOP
        h.start(r);
    }
    const auto every_vessel_past = [&](long long k) {
        return [&h, &vessels, k] {
            return std::all_of(vessels.begin(), vessels.end(),
                [&](const std::string& v) { return h.last_state_step(1, v) >= k; });
        };
    };
    ASSERT_TRUE(h.pump_until(every_vessel_past(50), 30s))
        << plant->output() << controller->output();
    const auto id_of = [](const std::string& file) {
        return std::filesystem::path(file).filename().string(); // a file model's id
    };
    // It serves every vessel: its Presence names the default model.
    ASSERT_TRUE(
        h.pump_until([&] { return h.announced_model("controller").first == id_of(d); }, 10s));
    const auto has_rpm = [&](const std::string& v, double rpm) {
        return [&h, v, rpm] {
            const auto cmds = h.commands(1, v);
            return std::any_of(cmds.begin(), cmds.end(),
                [&](const auto& kc) { return kc.second.front().rpm == rpm; });
        };
    };
    // The newest step any vessel reached, by its states or by the answers to them: the harness
    // may have taken a vessel's answers further than its states, and a wait measured from the
    // states alone would already be over.
    const auto latest_step = [&] {
        long long k = 0;
        for (const auto& v : vessels) {
            k = std::max(k, h.last_state_step(1, v));
            if (const auto c = h.commands(1, v); !c.empty()) {
                k = std::max(k, c.rbegin()->first);
            }
        }
        return k;
    };
    // boat2's own model: boat2 alone changes.
    h.publish_model("two-b", 1, ann::to_text(constant_model(-0.2, 550)), "boat2");
    ASSERT_TRUE(controller->wait_output("replacing '" + id_of(two) + "' v0", 10s))
        << controller->output();
    ASSERT_TRUE(h.pump_until(has_rpm("boat2", 550), 10s));
    ASSERT_TRUE(h.pump_until(every_vessel_past(latest_step() + 50), 30s));
    // A new default: boat3 alone changes (the others have their own), and the Presence says so.
    h.publish_model("dflt-b", 2, ann::to_text(constant_model(0.05, 330)), "");
    ASSERT_TRUE(h.pump_until(
        [&] {
            return h.announced_model("controller")
                == std::pair<std::string, std::uint32_t>("dflt-b", 2);
        },
        10s))
        << controller->output();
    ASSERT_TRUE(h.pump_until(has_rpm("boat3", 330), 10s));
    ASSERT_TRUE(h.pump_until(every_vessel_past(latest_step() + 50), 30s));
    for (const auto& v : vessels) {
        h.stop(1, v);
    }
    for (const auto& v : vessels) {
        const auto e = h.wait_terminal(v, 1, 10s);
        ASSERT_TRUE(e.has_value()) << v << "\n" << plant->output();
        EXPECT_EQ(e->kind, harbour_msg_EVENT_STOPPED) << v << ": " << dds::get_string(e->reason);
    }

    // Every step of `v` answered by `first` up to a step, by `then` (if any) from it on. A state
    // the plant sent again (no answer within 0.25 s on a busy machine) is answered again, the
    // same way.
    struct answer {
        double rudder, rpm;
    };
    const auto check
        = [&](const std::string& v, answer first, std::optional<answer> then) -> long long {
        const auto cmds = h.commands(1, v);
        EXPECT_GT(cmds.size(), 150u) << v;
        long long from = -1;
        for (const auto& [k, c] : cmds) {
            if (then && from < 0 && c.front().rpm == then->rpm) {
                from = k;
            }
            const answer& want = from >= 0 ? *then : first;
            for (const auto& one : c) {
                if (one.source != harbour_msg_COMMANDER_ANN || one.rpm != want.rpm
                    || one.rudder != want.rudder) {
                    ADD_FAILURE() << v << " step " << k << ": rudder " << one.rudder << ", rpm "
                                  << one.rpm << " instead of " << want.rudder << ", " << want.rpm;
                    return -2;
                }
            }
        }
        return from;
    };
    EXPECT_EQ(check("boat1", {0.1, 400}, std::nullopt), -1);
    const long long boat2_from = check("boat2", {-0.1, 500}, answer{-0.2, 550});
    const long long boat3_from = check("boat3", {0.0, 300}, answer{0.05, 330});
    EXPECT_GT(boat2_from, 50);
    EXPECT_GT(boat3_from, boat2_from + 50);
    std::printf("one controller, three vessels: boat1 rpm 400 throughout; boat2 500 → 550 (its "
                "own update) from step %lld; boat3 300 → 330 (new default) from step %lld\n",
        boat2_from, boat3_from);

    controller->signal(SIGTERM);
    EXPECT_EQ(controller->wait_exit(5s), 0);
    const std::string out = controller->output();
    EXPECT_NE(out.find("model swaps 2; model 'dflt-b' v2"), std::string::npos) << out;
    EXPECT_NE(out.find("vessel models 2"), std::string::npos) << out;
    EXPECT_NE(out.find("accepted 2, rejected 0"), std::string::npos) << out;
    plant->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
}

// (d) Bad inputs at start: one line naming the problem, exit 2, before touching DDS.
TEST(controller, bad_model_or_flag_exits_2_with_one_clear_line)
{
    constexpr int domain = 75;
    const std::string good = ann::to_text(constant_model(0, 400));
    auto lidar = constant_model(0, 400);
    lidar.feature_set = "lidar";
    auto renamed = constant_model(0, 400);
    renamed.features[2] = {"heading", "deg"};
    struct bad_case {
        std::vector<std::string> args;
        std::string expect;
    };
    const std::vector<bad_case> cases{
        {{"--model", suite.path("missing.json")}, "cannot read model file"},
        {{"--model", write_file(suite.path("truncated.json"), good.substr(0, good.size() / 2))},
            "truncated or corrupt JSON"},
        {{"--model", write_file(suite.path("garbage.json"), "\x01\x02 not json")}, "corrupt"},
        {{"--model", write_file(suite.path("lidar.json"), ann::to_text(lidar))},
            "the state cannot supply this model's inputs: unknown feature set 'lidar'"},
        {{"--model", write_file(suite.path("renamed.json"), ann::to_text(renamed))},
            "heading [deg]"},
        {{"--model", "boat2=" + suite.path("missing.json")}, "cannot read model file"},
        {{"--vessel", "boat1", "--model", "boat2=" + write_file(suite.path("good.json"), good)},
            "serves only vessel 'boat1'"},
        {{"--stale-after", "-1"}, "--stale-after"},
        {{"--name", ""}, "--name"},
        {{"--frobnicate"}, "frobnicate"},
        {{"--config", suite.path("no-ship.toml")}, "no-ship.toml"},
    };
    for (const auto& c : cases) {
        auto p = suite.start(HARBOUR_CONTROLLER_EXE, "bad", domain, c.args);
        const auto status = p->wait_exit(10s);
        const std::string out = p->output();
        ASSERT_TRUE(status.has_value()) << c.args.back();
        EXPECT_EQ(*status, 2) << c.args.back() << ": " << out;
        EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
        EXPECT_EQ(out.rfind("harbour-controller: ", 0), 0u) << out;
        EXPECT_NE(out.find(c.expect), std::string::npos) << out;
        if (c.args.front() == "--model") {
            const std::string& spec = c.args[1];
            const std::string file = spec.substr(spec.find('=') + 1); // the file of ID=FILE
            EXPECT_NE(out.find(file), std::string::npos) << "the file is not named: " << out;
        }
    }
}

namespace {

// A log of `runs` pilot runs in calm water whose commands are a smooth function of the pose
// (rudder = 0.02·y − 0.1·ψ, rpm = 600 − 4·x), for harbour-trainer to learn from.
void write_demonstrations(const std::string& db, int runs)
{
    namespace ls = harbour::logstore;
    for (const char* suffix : {"", "-wal", "-shm"}) {
        std::filesystem::remove(db + suffix);
    }
    ls::writer w(db);
    for (int id = 1; id <= runs; ++id) {
        const double psi0 = -1.0 + 2.0 * id / (runs + 1);
        ls::run_info r;
        r.run_id = id;
        r.vessel_id = vessel;
        r.condition = "calm";
        r.psi0 = psi0;
        r.commander = "pilot";
        r.mode = "lockstep";
        w.begin_run(r);
        w.set_goal(id, vessel, 75.0, 35.0, 15.0 * deg, 0.05);
        const int steps = 100;
        for (int k = 0; k <= steps; ++k) {
            ls::state_row st;
            st.run_id = id;
            st.step = k;
            st.t = 0.1 * k;
            st.x = 0.5 * k * std::cos(psi0);
            st.y = 0.5 * k * std::sin(psi0);
            st.psi = psi0;
            st.u = 2.0;
            w.add_state(st, vessel);
            if (k < steps) {
                ls::command_row c;
                c.run_id = id;
                c.step = k;
                c.t = st.t;
                c.rudder = 0.02 * st.y - 0.1 * st.psi;
                c.rpm = 600.0 - 4.0 * st.x;
                c.source = "PILOT";
                w.add_command(c, vessel);
            }
        }
        ls::event_row e;
        e.run_id = id;
        e.kind = "DOCKED";
        e.step = steps;
        e.t = 0.1 * steps;
        e.origin = "pilot";
        w.add_event(e, vessel);
    }
    w.flush();
}

// What harbour-controller commands for state `s` with model `m` (paper features, the default
// ship's limits).
std::pair<double, double> expected_answer(const ann::model& m, const harbour_msg_ShipState& s)
{
    ann::motion_state ms;
    ms.x_m = s.x;
    ms.y_m = s.y;
    ms.psi_rad = s.psi;
    const Eigen::VectorXd y
        = m.predict(ann::compute_features(ann::feature_set::paper, ms, ann::berth_pose{}));
    const harbour::dynamics::limits lim;
    return {std::clamp(y(0), -lim.rudder_max_rad, lim.rudder_max_rad),
        std::clamp(y(1), lim.rpm_min, lim.rpm_max)};
}

// Every step of run 1 up to `last` answered once (re-sent states the same way): by the constant
// model (rpm `rpm0`) before a step k, by `m` from k on. Returns k (−1: `m` never answered).
long long switch_step(const harness& h, const ann::model& m, double rpm0, long long last)
{
    const auto cmds = h.commands(1, vessel);
    const auto states = h.states(1);
    long long from = -1;
    for (long long k = 0; k <= last; ++k) {
        const auto c = cmds.find(k);
        const auto st = states.find(k);
        if (c == cmds.end() || st == states.end()) {
            ADD_FAILURE() << "step " << k << " has no " << (c == cmds.end() ? "command" : "state");
            return -2;
        }
        const auto want = expected_answer(m, st->second.front());
        for (const auto& one : c->second) {
            const bool old_model = one.rpm == rpm0 && one.rudder == 0.0;
            const bool new_model = std::abs(one.rudder - want.first) < 1e-9
                && std::abs(one.rpm - want.second) < 1e-6;
            if (from < 0 && new_model && !old_model) {
                from = k;
            }
            if (from >= 0 ? !new_model : !old_model) {
                ADD_FAILURE() << "step " << k << ": rudder " << one.rudder << ", rpm " << one.rpm
                              << (from >= 0 ? " is not the trainer's model's answer "
                                            : " is not the first model's answer ")
                              << want.first << ", " << want.second;
                return -2;
            }
        }
    }
    return from;
}

// The step from which the controller's log says model `id` v`version` answered run 1 of the
// test vessel (its first "model 'id' vN (…) in force from boat1 run 1 step K" line); −1: none.
long long logged_switch_step(const std::string& log, const std::string& id, int version)
{
    const std::string model = "model '" + id + "' v" + std::to_string(version) + " (";
    const std::string from = " in force from " + vessel + " run 1 step ";
    for (auto at = log.find(model); at != std::string::npos; at = log.find(model, at + 1)) {
        const auto f = log.find(from, at);
        if (f != std::string::npos && f < log.find('\n', at)) {
            return std::stoll(log.substr(f + from.size()));
        }
    }
    return -1;
}

} // namespace

// The scene of the harbour-trainer cases: a log of six demonstrations, a plant and a controller
// flying run 1 (ended by STOP) with a constant model (rudder 0, rpm 300), and the harness.
struct trainer_scene {
    std::string db = suite.path("demo.db");
    std::string m0;
    std::string out = suite.path("models");
    std::unique_ptr<harbour::test::child_process> plant, controller;
    std::unique_ptr<harness> h;

    explicit trainer_scene(int domain)
    {
        write_demonstrations(db, 6);
        m0 = write_file(suite.path("m0.json"), ann::to_text(constant_model(0.0, 300)));
        std::filesystem::remove_all(out);
        plant = suite.start(HARBOUR_PLANT_EXE, "plant", domain, {"--min-state-readers", "2"});
        controller = suite.start(HARBOUR_CONTROLLER_EXE, "controller", domain, {"--model", m0});
        h = std::make_unique<harness>(domain);
        run_spec r;
        r.commander = "controller";
        r.time_limit_s = 100000;
        h->start(r);
    }
};

// (g) harbour-trainer as a process: it trains on the log it is given, records the model in the
// log's models table, and publishes it; the controller flying a run takes it between two steps
// (every step answered once, by one model or the other), and announces it.
TEST(controller, a_model_from_harbour_trainer_is_taken_between_two_steps)
{
    constexpr int domain = 78;
    trainer_scene scene(domain);
    const std::string& db = scene.db;
    const std::string& out = scene.out;
    auto& plant = scene.plant;
    auto& controller = scene.controller;
    harness& h = *scene.h;
    ASSERT_TRUE(h.pump_until([&] { return h.last_state_step(1) >= 50; }, 30s))
        << plant->output() << controller->output();

    auto trainer = suite.start(HARBOUR_TRAINER_EXE, "trainer", domain,
        {"--db", db, "--out", out, "--train-now", "--features", "paper", "--epochs", "200",
            "--model-id", "tr", "--log-level", "info"});
    ASSERT_TRUE(h.pump_until(
        [&] {
            return h.announced_model("controller")
                == std::pair<std::string, std::uint32_t>("tr", 1);
        },
        60s))
        << trainer->output() << controller->output();
    const long long taken_at = h.last_state_step(1);
    ASSERT_TRUE(h.pump_until([&] { return h.last_state_step(1) >= taken_at + 50; }, 30s));
    h.stop(1);
    const auto e = h.wait_terminal(1, 10s);
    ASSERT_TRUE(e.has_value()) << plant->output();
    EXPECT_EQ(e->kind, harbour_msg_EVENT_STOPPED);

    // The file it wrote is the model the controller answered with from one step on.
    const std::string file = out + "/tr.v1.json";
    ASSERT_TRUE(std::filesystem::exists(file)) << trainer->output();
    const ann::model m = ann::load_model(file);
    // Up to the run's end: the harness may read its states behind the controller, so the step
    // it had seen when the model was announced is no bound on the switch. The controller's log
    // names the step it switched at.
    const long long from = switch_step(h, m, 300, h.last_state_step(1) - 20);
    EXPECT_GT(from, 50);
    EXPECT_EQ(from, logged_switch_step(controller->output(), "tr", 1)) << controller->output();
    std::printf("harbour-trainer's v1 answers from step %lld on (announced at step %lld)\n", from,
        taken_at);

    // A run flown from its start with v1 in force is v1's closed-loop score.
    run_spec second;
    second.run_id = 2;
    second.commander = "controller";
    second.time_limit_s = 5.0;
    h.start(second);
    const auto e2 = h.wait_terminal(2, 30s);
    ASSERT_TRUE(e2.has_value()) << plant->output();
    EXPECT_EQ(e2->kind, harbour_msg_EVENT_TIMEOUT);
    ASSERT_TRUE(trainer->wait_output("'tr' v1 flew boat1 run 2: TIMEOUT", 10s))
        << trainer->output();

    trainer->signal(SIGTERM);
    EXPECT_EQ(trainer->wait_exit(10s), 0) << trainer->output();
    const std::string said = trainer->output();
    EXPECT_NE(said.find("'tr' v1: 6 runs, 600 samples"), std::string::npos) << said;
    EXPECT_NE(said.find("published for every vessel"), std::string::npos) << said;
    // Recorded beside the runs: the row, its file, published.
    const auto rows = harbour::logstore::model_registry(db).all();
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].model_id, "tr");
    EXPECT_EQ(rows[0].version, 1);
    EXPECT_TRUE(rows[0].published);
    EXPECT_EQ(rows[0].file, std::filesystem::absolute(file).string());
    EXPECT_EQ(rows[0].runs, 6);
    EXPECT_EQ(rows[0].samples, 600);
    EXPECT_GT(rows[0].score, 0.0);
    EXPECT_LT(rows[0].score, 1.0);
    EXPECT_EQ(rows[0].flown, 1); // run 2; run 1 started before v1 existed
    EXPECT_EQ(rows[0].docked, 0);
    controller->signal(SIGTERM);
    EXPECT_EQ(controller->wait_exit(5s), 0);
    plant->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
}

// (h) A trainer SIGKILLed in the middle of a training leaves the last good model in place: the
// controller keeps answering with it, no file or row of the unfinished model exists, and a
// restarted trainer offers the last model again and numbers on from the table.
TEST(controller, a_trainer_killed_mid_training_leaves_the_last_good_model_in_place)
{
    constexpr int domain = 79;
    trainer_scene scene(domain);
    const std::string& db = scene.db;
    const std::string& out = scene.out;
    auto& plant = scene.plant;
    auto& controller = scene.controller;
    harness& h = *scene.h;
    const std::vector<std::string> common{
        "--db", db, "--out", out, "--train-now", "--features", "paper", "--model-id", "tr"};
    const auto with = [&](std::vector<std::string> extra) {
        extra.insert(extra.begin(), common.begin(), common.end());
        return extra;
    };
    const auto has = [&](std::uint32_t v) {
        return [&h, v] {
            return h.announced_model("controller")
                == std::pair<std::string, std::uint32_t>("tr", v);
        };
    };
    {
        auto first
            = suite.start(HARBOUR_TRAINER_EXE, "trainer1", domain, with({"--epochs", "200"}));
        ASSERT_TRUE(h.pump_until(has(1), 60s)) << first->output() << controller->output();
        first->signal(SIGTERM);
        ASSERT_EQ(first->wait_exit(10s), 0) << first->output();
    }
    // The second offers v1 again (the controller has it: nothing changes), then trains v2 for
    // far longer than the test lasts, and is killed while at it.
    auto second
        = suite.start(HARBOUR_TRAINER_EXE, "trainer2", domain, with({"--epochs", "10000000"}));
    ASSERT_TRUE(second->wait_output("training 'tr' v2", 30s)) << second->output();
    EXPECT_NE(second->output().find("offering 'tr' v1 again"), std::string::npos);
    const long long killed_at = h.last_state_step(1);
    second->signal(SIGKILL);
    ASSERT_TRUE(second->wait_exit(5s).has_value());
    ASSERT_TRUE(h.pump_until([&] { return h.last_state_step(1) >= killed_at + 200; }, 30s))
        << controller->output();
    EXPECT_TRUE(has(1)());
    h.stop(1);
    ASSERT_TRUE(h.wait_terminal(1, 10s).has_value());

    // Every step up to the end answered by v1 from its switch on, through the kill.
    const ann::model v1 = ann::load_model(out + "/tr.v1.json");
    const long long from = switch_step(h, v1, 300, h.last_state_step(1) - 20);
    EXPECT_GE(from, 0);
    EXPECT_EQ(from, logged_switch_step(controller->output(), "tr", 1)) << controller->output();
    std::vector<std::string> files;
    for (const auto& f : std::filesystem::directory_iterator(out)) {
        files.push_back(f.path().filename().string());
    }
    EXPECT_EQ(files, std::vector<std::string>{"tr.v1.json"}) << "v2 left something behind";
    EXPECT_EQ(harbour::logstore::model_registry(db).all().size(), 1u);
    EXPECT_EQ(controller->output().find("rejected 1"), std::string::npos);

    // A third trainer: v1 offered again, the next one is v2.
    auto third = suite.start(HARBOUR_TRAINER_EXE, "trainer3", domain, with({"--epochs", "50"}));
    ASSERT_TRUE(third->wait_output("'tr' v2: 6 runs", 60s)) << third->output();
    third->signal(SIGTERM);
    EXPECT_EQ(third->wait_exit(10s), 0);
    const auto rows = harbour::logstore::model_registry(db).all();
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[1].version, 2);
    controller->signal(SIGTERM);
    EXPECT_EQ(controller->wait_exit(5s), 0);
    plant->signal(SIGTERM);
    EXPECT_EQ(plant->wait_exit(5s), 0);
}
