// Driving processes someone else started: `harbour up` runs plant, pilot and logger on domain 96;
// `harbour status` lists them and checks them, `harbour campaign --attach` flies runs through
// them and starts nothing, and a second attached campaign numbers its runs after the first's.
// Without the processes, --attach says what is missing and exits 1. Every child is reaped.

#include "cli_run.hpp"
#include "harbour/launch/process.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
namespace hl = harbour::launch;
using namespace std::chrono_literals;

namespace {

const std::string bin = HARBOUR_BIN_DIR;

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
    std::mutex m;
    std::string up_out;
    hl::process up(hl::process_spec{"up", bin + "/harbour", {"up", launch}, {}},
        [&](const std::string&, bool, const std::string& line) {
            std::lock_guard lock(m);
            up_out += line + "\n";
        });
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

} // namespace
