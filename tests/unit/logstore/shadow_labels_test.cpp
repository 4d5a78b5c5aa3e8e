// Shadow labels in the log: what a commander in shadow would have commanded is kept in
// shadow_commands beside the run's own commands, and reader::dataset with a label source takes
// that source's command where it answered a state, else its shadow label.

#include "harbour/logstore/reader.hpp"
#include "harbour/logstore/schema.hpp"
#include "harbour/logstore/sqlite.hpp"
#include "harbour/logstore/writer.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
namespace ls = harbour::logstore;

class shadow_labels : public ::testing::Test {
protected:
    fs::path dir;
    std::string db;

    void SetUp() override
    {
        dir = fs::temp_directory_path()
            / ("harbour-shadow-" + std::to_string(::getpid()) + "-"
                + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
        db = (dir / "log.db").string();
    }
    void TearDown() override { fs::remove_all(dir); }

    // Run (vessel, id) with states 0..3, steps 0..2 answered by `commander_source`.
    static void add_run(ls::writer& w, const std::string& vessel, std::int64_t id,
        const std::string& commander_source)
    {
        ls::run_info r;
        r.run_id = id;
        r.vessel_id = vessel;
        r.condition = "calm";
        r.commander = commander_source == "PILOT" ? "pilot" : "controller";
        r.mode = "lockstep";
        w.begin_run(r);
        for (std::int64_t k = 0; k <= 3; ++k) {
            w.add_state({id, k, 0.1 * static_cast<double>(k), 1.0 * static_cast<double>(k), 2.0,
                            0.3, 0.0, 0.0, 0.0},
                vessel);
            if (k < 3) {
                w.add_command(
                    {id, k, 0.1 * static_cast<double>(k), 0.01, 100.0 + k, commander_source},
                    vessel);
            }
        }
    }
};

TEST_F(shadow_labels, pilot_commands_else_its_shadow_labels)
{
    {
        ls::writer w(db);
        add_run(w, "boat1", 1, "PILOT"); // a demonstration
        add_run(w, "boat2", 2, "ANN"); // the network, labelled in shadow at steps 0 and 1
        w.add_shadow_command({2, 0, 0.0, -0.02, 500.0, "PILOT"}, "boat2");
        w.add_shadow_command({2, 1, 0.1, -0.03, 501.0, "PILOT"}, "boat2");
        w.add_shadow_command({2, 1, 0.1, -0.04, 999.0, "PILOT"}, "boat2"); // duplicate: ignored
        w.add_shadow_command({2, 2, 0.2, 0.5, 7.0, "ANN"}, "boat2"); // another source's label
        EXPECT_EQ(w.counters().shadow_commands, 3);
    }
    const ls::reader r(db);
    // Without a label source: every state with any command, the run's own.
    const auto own = r.dataset();
    ASSERT_EQ(own.size(), 6u);
    EXPECT_DOUBLE_EQ(own[3].rpm, 100.0); // boat2's own ANN command at step 0

    const auto pilot = r.dataset({}, {}, false, false, "PILOT");
    ASSERT_EQ(pilot.size(), 5u); // boat1 0..2, boat2 0..1 (step 2 has no PILOT label)
    EXPECT_EQ(pilot[0].vessel_id, "boat1");
    EXPECT_DOUBLE_EQ(pilot[2].rpm, 102.0);
    EXPECT_EQ(pilot[3].vessel_id, "boat2");
    EXPECT_EQ(pilot[3].step, 0);
    EXPECT_DOUBLE_EQ(pilot[3].rpm, 500.0);
    EXPECT_DOUBLE_EQ(pilot[3].rudder, -0.02);
    EXPECT_EQ(pilot[4].step, 1);
    EXPECT_DOUBLE_EQ(pilot[4].rpm, 501.0); // the first label of the step, not the duplicate
    EXPECT_DOUBLE_EQ(pilot[4].x, 1.0);

    const auto ann = r.dataset({}, {}, false, false, "ANN");
    ASSERT_EQ(ann.size(), 3u); // boat2's own commands; its ANN shadow label loses to them
    EXPECT_DOUBLE_EQ(ann[2].rpm, 102.0);
}

TEST_F(shadow_labels, a_file_without_the_table_reads_and_gains_it_on_writing)
{
    {
        ls::writer w(db);
        add_run(w, "boat1", 1, "PILOT");
    }
    {
        // A log written before the table existed: the same file without it.
        ls::database d(db, ls::open_mode::read_write_create);
        d.exec("DROP TABLE shadow_commands");
        EXPECT_FALSE(ls::has_shadow_commands(d));
    }
    {
        const ls::reader r(db);
        EXPECT_EQ(r.dataset({}, {}, false, false, "PILOT").size(), 3u);
        EXPECT_EQ(r.dataset({}, {}, false, false, "ANN").size(), 0u);
        EXPECT_EQ(r.schema_version(), ls::schema_version); // the version is untouched
    }
    {
        ls::writer w(db);
        w.add_shadow_command({1, 3, 0.3, 0.0, 0.0, "PILOT"}, "boat1");
    }
    const ls::database d(db, ls::open_mode::read_only);
    EXPECT_TRUE(ls::has_shadow_commands(d));
    const ls::reader r(db);
    EXPECT_EQ(r.dataset({}, {}, false, false, "PILOT").size(), 4u); // step 3 by its label
}

} // namespace
