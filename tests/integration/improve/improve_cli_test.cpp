// `harbour improve` end to end: the real CLI on a network trained by `harbour train` (berth
// features, 2×12, 1000 epochs) from a calm `harbour campaign` of the demonstrator at its one berth
// (headings −60..60° every 30°). Checked on their numbers: two rounds of 8 runs to random berths
// raise the success `harbour evaluate` measures on 16 held-out starts and berths (fixed seeds);
// after a round the log holds the shadow pilot's label for every state the network answered, at
// the same steps, told apart from the network's own commands; the model trained after it was
// trained on exactly the demonstrations plus those labels; bad flags are exit 2 with one line.
// Every command runs under `timeout`, so a hang fails instead of stalling.

#include "cli_run.hpp"
#include "harbour/logstore/sqlite.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace ls = harbour::logstore;
using harbour::test::cli_result;
using harbour::test::describe;
using harbour::test::lines;
using harbour::test::slurp;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;
using json = nlohmann::json;

const fs::path out_dir = HARBOUR_TEST_OUT_DIR;

cli_result harbour(const std::vector<std::string>& args, int wall_s = 60)
{
    static int serial = 0;
    const fs::path base
        = out_dir / ("cmd-" + std::to_string(::getpid()) + "-" + std::to_string(++serial));
    return harbour::test::run_with_timeout(HARBOUR_BIN, args, wall_s, base);
}

std::int64_t count(const fs::path& db, const std::string& sql)
{
    const ls::database d(db.string(), ls::open_mode::read_only);
    ls::statement q(d, sql);
    return q.step() ? q.column_int(0) : -1;
}

class improve_cli : public ::testing::Test {
protected:
    static inline fs::path dir, db, model;

    static void SetUpTestSuite()
    {
        dir = out_dir / "fixture";
        db = dir / "calm.db";
        model = dir / "berth.json";
        harbour::test::built_once once(dir, fs::path(HARBOUR_BIN).parent_path(),
            {"harbour", "harbour-plant", "harbour-pilot", "harbour-logger"}, {db, model});
        if (once.stale()) {
            once.clear();
            const auto c = harbour({"campaign", "--conditions", "calm", "--headings", "-60:60:30",
                "--db", db.string(), "--quiet", "--domain", "159"});
            ASSERT_EQ(c.status, 0) << describe(c);
            const auto t = harbour({"train", "--db", db.string(), "--condition", "calm",
                "--features", "berth", "--epochs", "1000", "--layers", "2", "--width", "12",
                "--seed", "1", "--test-fraction", "0.01", "--validation-fraction", "0", "--out",
                model.string(), "--quiet"});
            ASSERT_EQ(t.status, 0) << describe(t);
            ASSERT_THAT(t.out, HasSubstr(", 5 runs,")) << describe(t);
            once.done();
        }
    }

    void SetUp() override
    {
        ASSERT_TRUE(fs::exists(model)) << "the fixture failed to build " << model;
    }

    // A private copy of the fixture's log, for a test to add its rounds to.
    static fs::path copy_log(const std::string& name)
    {
        const fs::path p = out_dir / (name + "-" + std::to_string(::getpid()) + ".db");
        std::error_code ec;
        for (const char* ext : {"", "-wal", "-shm"}) {
            fs::remove(p.string() + ext, ec);
        }
        fs::copy_file(db, p);
        return p;
    }

    static json evaluate(const fs::path& m, const std::string& domain)
    {
        const auto r = harbour(
            {"evaluate", "--model", m.string(), "--condition", "calm", "--starts", "random:16",
                "--berths", "random", "--vessels", "4", "--json", "--quiet", "--domain", domain});
        EXPECT_EQ(r.status, 0) << describe(r);
        const auto out = lines(r.out);
        const auto j = out.empty() ? json() : json::parse(out.back(), nullptr, false);
        EXPECT_TRUE(j.is_object()) << describe(r);
        return j.is_object() ? j : json::object();
    }
};

// Two rounds of 8 runs to random berths, each labelled by the shadow pilot and retrained on:
// the network trained at one berth docks more of 16 held-out starts and berths (evaluate's
// default held-out seed, which no round draws with). Measured when written: 9/16 before, 16/16
// after.
TEST_F(improve_cli, two_rounds_raise_held_out_success)
{
    const auto log = copy_log("rounds");
    const fs::path out = out_dir / ("improved-" + std::to_string(::getpid()) + ".json");
    const auto r = harbour({"improve", "--model", model.string(), "--condition", "calm", "--starts",
        "random:8", "--berths", "random", "--rounds", "2", "--db", log.string(), "--out",
        out.string(), "--domain", "150"});
    ASSERT_EQ(r.status, 0) << describe(r);
    std::vector<std::string> rounds;
    for (const auto& l : lines(r.out)) {
        if (l.rfind("round ", 0) == 0) {
            rounds.push_back(l);
        }
    }
    ASSERT_EQ(rounds.size(), 2u) << describe(r);
    EXPECT_THAT(
        rounds[0], MatchesRegex("round 1: docked [0-8]/8, mean time [-0-9.]+ s, model v0;.*"));
    EXPECT_THAT(
        rounds[1], MatchesRegex("round 2: docked [0-8]/8, mean time [-0-9.]+ s, model v1;.*"));
    ASSERT_TRUE(fs::exists(out));
    // 5 demonstrations + 2 × 8 network runs, each network run with the pilot's labels.
    EXPECT_EQ(count(log, "SELECT COUNT(*) FROM runs WHERE commander = 'controller'"), 16);

    const auto before = evaluate(model, "154");
    const auto after = evaluate(out, "152");
    ASSERT_EQ(before.value("total", 0), 16);
    ASSERT_EQ(after.value("total", 0), 16);
    EXPECT_TRUE(before.at("error").is_null()) << before.dump();
    EXPECT_TRUE(after.at("error").is_null()) << after.dump();
    EXPECT_EQ(before.at("starts").at("seed"), after.at("starts").at("seed"));
    const int n0 = before.value("docked", -1);
    const int n2 = after.value("docked", -1);
    EXPECT_GT(n2, n0) << "docked before " << n0 << "/16, after " << n2 << "/16";
}

// One round: every state the network answered has the shadow pilot's label at the same step
// (but possibly a run's last, see below), stored apart from the network's own commands (source ANN
// in commands, PILOT in shadow_commands); the round line's count is the log's; the new model was
// trained on exactly the demonstrations' states plus the labelled ones of complete runs.
TEST_F(improve_cli, a_round_labels_every_state_the_network_answered)
{
    const auto log = copy_log("labels");
    const fs::path out = out_dir / ("labelled-" + std::to_string(::getpid()) + ".json");
    const auto r
        = harbour({"improve", "--model", model.string(), "--starts", "random:4:77", "--rounds", "1",
            "--db", log.string(), "--out", out.string(), "--vessels", "2", "--domain", "153"});
    ASSERT_EQ(r.status, 0) << describe(r);

    const std::string net = "(SELECT vessel_id, run_id FROM runs WHERE commander = 'controller')";
    const auto answered = count(log,
        "SELECT COUNT(*) FROM commands c JOIN " + net
            + " n USING (vessel_id, run_id) WHERE c.source = 'ANN'");
    const auto labels = count(log,
        "SELECT COUNT(*) FROM shadow_commands h JOIN " + net
            + " n USING (vessel_id, run_id) WHERE h.source = 'PILOT'");
    const auto matched = count(log,
        "SELECT COUNT(*) FROM commands c JOIN shadow_commands h USING (vessel_id, run_id, step) "
        "JOIN "
            + net + " n USING (vessel_id, run_id) WHERE c.source = 'ANN' AND h.source = 'PILOT'");
    EXPECT_EQ(count(log, "SELECT COUNT(*) FROM runs WHERE commander = 'controller'"), 4);
    EXPECT_GT(answered, 1000); // a run takes at least ~100 s at 0.1 s steps
    // Every answered state has its label, the one a run docked at too (the next run's goal may
    // reach the shadow before it), and every label is at a state the network answered.
    EXPECT_EQ(labels, answered);
    EXPECT_EQ(matched, labels);
    // The demonstrations have no shadow, and their commands stay the pilot's.
    EXPECT_EQ(count(log,
                  "SELECT COUNT(*) FROM shadow_commands h JOIN runs r USING (vessel_id, "
                  "run_id) WHERE r.commander = 'pilot'"),
        0);
    // Runs answered by the network: docked ones counted in the round line.
    const auto docked = count(
        log, "SELECT COUNT(*) FROM runs WHERE commander = 'controller' AND outcome = 'DOCKED'");
    EXPECT_THAT(r.out, HasSubstr("round 1: docked " + std::to_string(docked) + "/4, "))
        << describe(r);
    EXPECT_THAT(r.out,
        HasSubstr("labels +" + std::to_string(labels) + " of " + std::to_string(answered)
            + " states answered"))
        << describe(r);

    // What the new model learned from: each state of a complete calm run with the pilot's
    // command or its shadow label.
    const auto samples = count(log,
        "SELECT COUNT(*) FROM states s JOIN runs r USING (vessel_id, run_id) "
        "WHERE r.condition = 'calm' AND (r.complete IS NULL OR r.complete <> 0) AND ("
        "EXISTS (SELECT 1 FROM commands c WHERE c.vessel_id = s.vessel_id AND c.run_id = "
        "s.run_id AND c.step = s.step AND c.source = 'PILOT') OR EXISTS (SELECT 1 FROM "
        "shadow_commands h WHERE h.vessel_id = s.vessel_id AND h.run_id = s.run_id AND h.step "
        "= s.step AND h.source = 'PILOT'))");
    const json m = json::parse(slurp(out), nullptr, false);
    ASSERT_TRUE(m.is_object());
    const auto& data = m.at("provenance").at("data");
    EXPECT_EQ(data.at("samples").get<std::int64_t>(), samples);
    EXPECT_EQ(data.at("label_source"), "PILOT");
    EXPECT_EQ(m.at("feature_set"), "berth"); // the input model's recipe by default
    EXPECT_EQ(m.at("provenance").at("improve").at("round"), 1);
    EXPECT_EQ(m.at("provenance").at("improve").at("start_seed"), 78); // SEED + round
    EXPECT_EQ(m.at("training").at("epochs"), 1000); // the input model's
}

TEST_F(improve_cli, bad_flags_are_one_line_exit_2)
{
    const auto log = copy_log("flags");
    const std::vector<std::vector<std::string>> bad = {
        {"--starts", "random:4", "--db", log.string(), "--out", "x.json"},
        {"--model", model.string(), "--starts", "random:4", "--out", "x.json"},
        {"--model", model.string(), "--starts", "random:4", "--db", log.string(), "--out", "x.json",
            "--rounds", "0"},
        {"--model", model.string(), "--starts", "sometimes", "--db", log.string(), "--out",
            "x.json"},
        {"--model", model.string(), "--starts", "random:4", "--db", log.string(), "--out", "x.json",
            "--features", "colour"},
        {"--model", model.string(), "--starts", "random:4", "--db", log.string(), "--out", "x.json",
            "--condition", "fog"},
        {"--model", (dir / "missing.json").string(), "--starts", "random:4", "--db", log.string(),
            "--out", "x.json"},
        {"--model", model.string(), "--starts", "random:4", "--db", (dir / "none.db").string(),
            "--out", "x.json"},
        {"--model", model.string(), "--starts", "random:4", "--db", log.string(), "--out", "x.json",
            "--epochs", "many"},
    };
    for (const auto& args : bad) {
        std::vector<std::string> all = {"improve"};
        all.insert(all.end(), args.begin(), args.end());
        const auto r = harbour(all, 20);
        EXPECT_EQ(r.status, 2) << describe(r);
        EXPECT_EQ(lines(r.err).size(), 1u) << describe(r);
        EXPECT_THAT(r.err, HasSubstr("harbour improve: ")) << describe(r);
    }
    EXPECT_FALSE(fs::exists("x.json"));

    // A model whose training record names an activation no trainer knows: refused, naming it,
    // unless --activation replaces it.
    nlohmann::json j;
    std::ifstream(model) >> j;
    j["training"]["activation"] = "swish";
    const fs::path odd = dir / "odd-activation.json";
    std::ofstream(odd) << j.dump();
    const std::vector<std::string> with_odd
        = {"improve", "--model", odd.string(), "--starts", "random:4", "--db", log.string(),
            "--out", "x.json", "--rounds", "1", "--domain", "159", "--epochs", "many"};
    const auto r = harbour(with_odd, 20);
    EXPECT_EQ(r.status, 2) << describe(r);
    EXPECT_THAT(r.err, HasSubstr("swish")) << describe(r);
    auto replaced = with_odd;
    replaced.insert(replaced.end(), {"--activation", "relu"});
    const auto r2 = harbour(replaced, 20);
    EXPECT_EQ(r2.status, 2) << describe(r2);
    EXPECT_THAT(r2.err, HasSubstr("--epochs")) << describe(r2); // got past the activation
    EXPECT_THAT(r2.err, Not(HasSubstr("swish"))) << describe(r2);
}

} // namespace
