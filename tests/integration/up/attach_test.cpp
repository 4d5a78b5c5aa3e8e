// Driving processes someone else started: `harbour up` runs plant, pilot and logger on domain 96;
// `harbour status` lists them and checks them, `harbour campaign --attach` flies runs through
// them and starts nothing, and a second attached campaign numbers its runs after the first's.
// Without the processes, --attach says what is missing and exits 1. The shipped learn.toml
// (domain 98) improves a controller while it flies: harbour-trainer retrains on the shadow pilot's
// labels after the runs of one attached campaign, the controller takes the model, the next
// campaign is flown with it and counted for it. Every child is reaped.

#include "cli_run.hpp"
#include "collected_process.hpp"
#include "harbour/launch/process.hpp"
#include "harbour/logstore/models.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
namespace hl = harbour::launch;
using namespace std::chrono_literals;

namespace {

const std::string bin = HARBOUR_BIN_DIR;

// `harbour up FILE` as a child, its (already prefixed) output collected.
class up_run : public harbour::test::collected_process {
public:
    explicit up_run(const std::string& launch)
        : collected_process(hl::process_spec{"up", bin + "/harbour", {"up", launch}, {}})
    {
    }
};

TEST(attach, campaign_and_status_drive_and_see_processes_harbour_up_started)
{
    const fs::path dir
        = fs::temp_directory_path() / ("harbour-attach-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string db = (dir / "deployed.db").string();
    const std::string launch = (dir / "deployed.toml").string();
    std::ofstream(launch)
        << "[env]\nCYCLONEDDS_URI = \"file://${share:dds/cyclonedds-loopback.xml}\"\n\n"
           "[[process]]\nname = \"logger\"\nexecutable = \"harbour-logger\"\n"
           "args = [\"--domain\", \"96\", \"--db\", \""
        << db
        << "\"]\n\n[[process]]\nname = \"plant\"\nexecutable = \"harbour-plant\"\n"
           "args = [\"--domain\", \"96\", \"--wait-for\", \"logger\"]\n\n"
           "[[process]]\nname = \"pilot\"\nexecutable = \"harbour-pilot\"\n"
           "args = [\"--domain\", \"96\"]\n";
    up_run running(launch);
    hl::process& up = running.process();
    const fs::path base = dir / "cli";

    // status as a health check: it returns as soon as all three are there and alive.
    auto st = harbour::test::run_with_timeout(bin + "/harbour",
        {"status", "--domain", "96", "--expect", "plant,pilot,logger", "--timeout", "20"}, 40,
        base);
    EXPECT_EQ(st.status, 0) << st.out << st.err;
    for (const char* line : {"plant", "pilot", "logger"}) {
        EXPECT_NE(st.out.find(line), std::string::npos) << st.out;
    }
    EXPECT_NE(st.out.find("alive"), std::string::npos) << st.out;
    // By role too, and a missing one is named, exit 1.
    st = harbour::test::run_with_timeout(bin + "/harbour",
        {"status", "--domain", "96", "--expect", "commander,nav", "--timeout", "1"}, 20, base);
    EXPECT_EQ(st.status, 1) << st.out << st.err;
    EXPECT_NE(st.err.find("not there or not alive within 1 s: nav"), std::string::npos) << st.err;

    auto c = harbour::test::run_with_timeout(bin + "/harbour",
        {"campaign", "--attach", "--domain", "96", "--db", db, "--conditions", "calm", "--headings",
            "-30,30", "--quiet"},
        60, base);
    EXPECT_EQ(c.status, 0) << c.out << c.err;
    EXPECT_NE(c.out.find("2 of 2 docked"), std::string::npos) << c.out;
    EXPECT_NE(c.out.find("attached to the processes on the domain (commander 'pilot')"),
        std::string::npos)
        << c.out;
    EXPECT_NE(c.out.find("(from run 1)"), std::string::npos) << c.out;
    // A second campaign against the same processes goes on after the runs in their log.
    c = harbour::test::run_with_timeout(bin + "/harbour",
        {"campaign", "--attach", "--domain", "96", "--db", db, "--conditions", "calm", "--headings",
            "0", "--quiet"},
        60, base);
    EXPECT_EQ(c.status, 0) << c.out << c.err;
    EXPECT_NE(c.out.find("(from run 3)"), std::string::npos) << c.out;
    EXPECT_NE(c.out.find("1 of 1 docked"), std::string::npos) << c.out;
    EXPECT_TRUE(up.running()) << "harbour up's processes must outlive the attached campaigns";

    up.signal(SIGINT);
    const auto how = up.wait_for(15s);
    ASSERT_TRUE(how.has_value());
    EXPECT_TRUE(how->success()) << how->describe();
    fs::remove_all(dir);
}

TEST(attach, without_the_processes_it_says_what_is_missing)
{
    const fs::path dir
        = fs::temp_directory_path() / ("harbour-attach-none-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const auto c = harbour::test::run_with_timeout(bin + "/harbour",
        {"campaign", "--attach", "--domain", "95", "--db", (dir / "x.db").string(), "--conditions",
            "calm", "--headings", "0", "--attach-timeout", "1", "--quiet"},
        30, dir / "cli");
    EXPECT_EQ(c.status, 1) << c.out << c.err;
    EXPECT_NE(c.err.find("not announced on domain 95 within 1 s: a plant, a commander, a logger"),
        std::string::npos)
        << c.err;
    // --attach needs the domain the processes are on.
    const auto d = harbour::test::run_with_timeout(bin + "/harbour",
        {"campaign", "--attach", "--db", (dir / "x.db").string()}, 30, dir / "cli");
    EXPECT_EQ(d.status, 2) << d.err;
    EXPECT_NE(d.err.find("--attach: give the --domain"), std::string::npos) << d.err;
    fs::remove_all(dir);
}

// `text` with every `from` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to)
{
    for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
        text.replace(at, from.size(), to);
    }
    return text;
}

TEST(attach, the_shipped_learn_launch_file_improves_the_controller_while_it_flies)
{
    const fs::path dir
        = fs::temp_directory_path() / ("harbour-learn-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path base = dir / "cli";
    const std::string db = (dir / "live.db").string();
    const std::string m0 = (dir / "m0.json").string();
    const auto cli = [&](std::vector<std::string> args, int wall_s) {
        return harbour::test::run_with_timeout(bin + "/harbour", args, wall_s, base);
    };
    // The demonstrations and a first, small network trained on them.
    auto r = cli({"campaign", "--conditions", "calm", "--headings", "-60:60:30", "--db", db,
                     "--quiet", "--domain", "98"},
        60);
    ASSERT_EQ(r.status, 0) << harbour::test::describe(r);
    r = cli({"train", "--db", db, "--condition", "calm", "--epochs", "200", "--layers", "2",
                "--width", "12", "--seed", "1", "--out", m0, "--quiet"},
        60);
    ASSERT_EQ(r.status, 0) << harbour::test::describe(r);

    // The shipped file on this test's domain and files, retraining after every 4 runs.
    std::string text
        = harbour::test::slurp(fs::path(HARBOUR_SOURCE_DIR) / "deploy/launch/learn.toml");
    ASSERT_NE(text.find("${env:HARBOUR_MODEL}"), std::string::npos);
    text = replaced(text, "\"42\"", "\"98\"");
    text = replaced(text, "${env:HARBOUR_MODEL}", m0);
    text = replaced(text, "${env:HARBOUR_LOG}", db);
    text = replaced(text, "\"--every\", \"16\"", "\"--every\", \"4\"");
    text = replaced(text, "\"learned\"", "\"" + (dir / "learned").string() + "\"");
    const std::string launch = (dir / "learn.toml").string();
    std::ofstream(launch) << text;
    up_run running(launch);
    hl::process& up = running.process();
    // The trainer is seen alive although none of a status client's endpoints meets its own.
    r = cli({"status", "--domain", "98", "--expect", "plant,controller,pilot,logger,trainer",
                "--timeout", "20"},
        40);
    ASSERT_EQ(r.status, 0) << harbour::test::describe(r) << running.output();

    // Round 1 with the first network; its four runs make the trainer retrain and publish v1.
    r = cli({"campaign", "--attach", "--domain", "98", "--db", db, "--conditions", "calm",
                "--starts", "random:4:1", "--quiet"},
        120);
    EXPECT_NE(r.out.find("of 4 docked"), std::string::npos) << harbour::test::describe(r);
    // The controller announces the model it took (harbour status prints the model in force).
    bool taken = false;
    for (int i = 0; i < 30 && !taken; ++i) {
        r = cli({"status", "--domain", "98", "--expect", "controller", "--timeout", "2"}, 20);
        taken = r.out.find("model live v1") != std::string::npos;
        if (!taken) {
            std::this_thread::sleep_for(1s); // the training runs for a few seconds
        }
    }
    ASSERT_TRUE(taken) << r.out << running.output();
    EXPECT_EQ(running.count("'live' v1: 9 runs"), 1u) << running.output();

    // Round 2 is flown with v1 and counted for it.
    r = cli({"campaign", "--attach", "--domain", "98", "--db", db, "--conditions", "calm",
                "--starts", "random:4:2", "--quiet"},
        120);
    EXPECT_NE(r.out.find("of 4 docked"), std::string::npos) << harbour::test::describe(r);
    for (int i = 0; i < 100 && running.count("'live' v1 flew ") < 4; ++i) {
        std::this_thread::sleep_for(100ms); // the verdicts reach the trainer as RunEvents
    }
    EXPECT_EQ(running.count("'live' v1 flew "), 4u) << running.output();
    EXPECT_TRUE(up.running()) << running.output();

    up.signal(SIGINT);
    const auto how = up.wait_for(15s);
    ASSERT_TRUE(how.has_value());
    EXPECT_TRUE(how->success()) << how->describe() << running.output();
    const auto rows = harbour::logstore::model_registry(db).all();
    ASSERT_GE(rows.size(), 1u) << running.output();
    EXPECT_EQ(rows[0].model_id, "live");
    EXPECT_EQ(rows[0].version, 1);
    EXPECT_TRUE(rows[0].published);
    EXPECT_EQ(rows[0].runs, 9);
    EXPECT_EQ(rows[0].flown, 4);
    EXPECT_TRUE(fs::exists(rows[0].file)) << rows[0].file;
    fs::remove_all(dir);
}

} // namespace
