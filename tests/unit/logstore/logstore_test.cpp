// logstore: what the logger writes is what the CLI and the trainer read back, gaps are found,
// committed runs survive a reopen, and a damaged file is a clear error rather than a crash.

#include "harbour/logstore/reader.hpp"
#include "harbour/logstore/writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
namespace ls = harbour::logstore;

namespace {

// A fresh directory per test, removed afterwards.
class logstore_test : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir_ = fs::temp_directory_path()
            / ("harbour-logstore-" + std::to_string(::getpid()) + "-"
                + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string db(const std::string& name = "log.db") const { return (dir_ / name).string(); }

    fs::path dir_;
};

ls::run_info make_run(std::int64_t id, double psi0)
{
    ls::run_info r;
    r.run_id = id;
    r.vessel_id = "boat1";
    r.condition = "calm";
    r.psi0 = psi0;
    r.commander = "pilot";
    r.mode = "lockstep";
    r.seed = 42;
    r.dt = 0.1;
    r.substeps = 10;
    r.time_limit_s = 400;
    return r;
}

ls::state_row make_state(std::int64_t run, std::int64_t k)
{
    const double t = 0.1 * static_cast<double>(k);
    return ls::state_row{run, k, t, 2.0 * t, std::sin(t), 0.01 * k, 3.0, 0.1, 0.02};
}

ls::command_row make_command(std::int64_t run, std::int64_t k)
{
    return ls::command_row{run, k, 0.1 * static_cast<double>(k), -0.001 * k, 600.0 - k, "PILOT"};
}

// Writes a docked run with states 0..n and commands 0..n−1, as the run protocol logs it.
void write_docked_run(ls::writer& w, std::int64_t id, std::int64_t n, double psi0 = 0.5)
{
    auto run = make_run(id, psi0);
    w.begin_run(run);
    w.set_goal(id, "boat1", 75.0, 35.0, 0.2618, 0.05);
    w.add_event({id, ls::event_started, 0, 0.0, 0, 0, psi0, 0, 0, 0, "plant", ""});
    for (std::int64_t k = 0; k <= n; ++k) {
        w.add_state(make_state(id, k));
        if (k < n) {
            w.add_command(make_command(id, k));
        }
    }
    const auto last = make_state(id, n - 1);
    w.add_event({id, ls::outcome_docked, n - 1, last.t, last.x, last.y, last.psi, last.u, last.v,
        last.r, "pilot", "docked"});
}

TEST_F(logstore_test, what_is_written_is_read_back)
{
    {
        ls::writer w(db());
        write_docked_run(w, 1, 50);
        write_docked_run(w, 2, 30, -0.25);
    }
    ls::reader r(db());
    const auto runs = r.runs();
    ASSERT_EQ(runs.size(), 2u);
    EXPECT_EQ(runs[0].run_id, 1);
    EXPECT_EQ(runs[0].condition, "calm");
    EXPECT_EQ(runs[0].commander, "pilot");
    EXPECT_EQ(runs[0].outcome.value_or(""), "DOCKED");
    EXPECT_EQ(runs[0].origin.value_or(""), "pilot");
    EXPECT_NEAR(runs[0].time_s.value_or(-1), 4.9, 1e-12);
    EXPECT_EQ(runs[0].steps.value_or(-1), 50);
    EXPECT_EQ(runs[0].gaps, 0);
    EXPECT_DOUBLE_EQ(runs[0].goal_x.value_or(0), 75.0);
    EXPECT_DOUBLE_EQ(runs[1].psi0, -0.25);
    EXPECT_EQ(r.max_run_id(), 2);

    const auto steps = r.steps(1);
    ASSERT_EQ(steps.size(), 51u);
    for (std::int64_t k = 0; k <= 50; ++k) {
        const auto& row = steps[static_cast<std::size_t>(k)];
        EXPECT_EQ(row.state.step, k);
        const auto expect = make_state(1, k);
        // SQLite REAL is an IEEE double: values come back bit for bit.
        EXPECT_EQ(row.state.y, expect.y);
        EXPECT_EQ(row.state.psi, expect.psi);
        if (k < 50) {
            ASSERT_TRUE(row.command.has_value());
            EXPECT_EQ(row.command->rpm, 600.0 - static_cast<double>(k));
            EXPECT_EQ(row.command->source, "PILOT");
        } else {
            EXPECT_FALSE(row.command.has_value()); // the state after the last command
        }
        EXPECT_FALSE(row.wave.has_value());
    }
    EXPECT_FALSE(r.has_waves(1));

    const auto data = r.dataset();
    EXPECT_EQ(data.size(), 50u + 30u); // states ⋈ commands: the last state of each run drops out
    EXPECT_EQ(data.front().run_id, 1);
    EXPECT_EQ(data.back().run_id, 2);
    EXPECT_EQ(data.back().step, 29);
    EXPECT_EQ(r.dataset({2}).size(), 30u);
    EXPECT_EQ(r.dataset({}, "waves").size(), 0u);

    const auto events = r.events(1);
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[0].kind, "STARTED");
    EXPECT_EQ(events[1].kind, "DOCKED");
    EXPECT_EQ(events[1].step, 49);
    EXPECT_EQ(r.integrity_check(), "ok");
}

TEST_F(logstore_test, wave_forces_join_their_step)
{
    {
        ls::writer w(db());
        auto run = make_run(7, 0);
        run.condition = "waves";
        run.wave_json = R"({"model":"regular"})";
        w.begin_run(run);
        for (std::int64_t k = 0; k < 5; ++k) {
            w.add_state(make_state(7, k));
            w.add_command(make_command(7, k));
            w.add_wave({7, k, 0.1 * static_cast<double>(k), 10.0 * k, -5.0, 1.5, 0.1, 0.2, 0.01});
        }
    }
    ls::reader r(db());
    EXPECT_TRUE(r.has_waves(7));
    const auto steps = r.steps(7);
    ASSERT_EQ(steps.size(), 5u);
    ASSERT_TRUE(steps[3].wave.has_value());
    EXPECT_EQ(steps[3].wave->x_n, 30.0);
    EXPECT_EQ(r.run(7)->wave_json, R"({"model":"regular"})");
    EXPECT_EQ(r.dataset({}, "waves").size(), 5u);
}

TEST_F(logstore_test, gaps_are_detected_live_and_counted_in_the_run)
{
    {
        ls::writer w(db());
        w.begin_run(make_run(3, 0));
        for (std::int64_t k : {0, 1, 2, 5, 6, 9}) { // 3,4 and 7,8 never arrive
            w.add_state(make_state(3, k));
            w.add_command(make_command(3, k));
        }
        const auto live = w.take_gaps();
        ASSERT_EQ(live.size(), 4u); // two holes in each of two streams
        EXPECT_EQ(live[0].stream, "states");
        EXPECT_EQ(live[0].first_missing, 3);
        EXPECT_EQ(live[0].count, 2);
        EXPECT_EQ(w.counters().missing_steps, 8);
        EXPECT_TRUE(w.take_gaps().empty()); // reported once
    }
    ls::reader r(db());
    EXPECT_EQ(r.run(3)->gaps, 8);
    EXPECT_EQ(r.run(3)->steps.value_or(-1), 9);
    const auto gaps = r.gaps(3);
    ASSERT_EQ(gaps.size(), 4u);
    EXPECT_EQ(gaps[1].stream, "states");
    EXPECT_EQ(gaps[1].first_missing, 7);
    EXPECT_EQ(gaps[1].count, 2);
}

TEST_F(logstore_test, a_stream_that_starts_late_is_a_gap)
{
    {
        ls::writer w(db());
        w.begin_run(make_run(4, 0));
        for (std::int64_t k = 10; k < 20; ++k) {
            w.add_state(make_state(4, k));
        }
        ASSERT_EQ(w.take_gaps().size(), 1u);
    }
    ls::reader r(db());
    EXPECT_EQ(r.run(4)->gaps, 10);
    const auto gaps = r.gaps(4);
    ASSERT_EQ(gaps.size(), 1u);
    EXPECT_EQ(gaps[0].first_missing, 0);
    EXPECT_EQ(gaps[0].count, 10);
}

TEST_F(logstore_test, duplicates_are_ignored_and_counted)
{
    ls::writer w(db());
    w.begin_run(make_run(5, 0));
    w.add_state(make_state(5, 0));
    auto changed = make_state(5, 0);
    changed.x = 99.0;
    w.add_state(changed);
    EXPECT_EQ(w.counters().duplicates, 1);
    EXPECT_EQ(w.counters().states, 1);
    w.flush();
    ls::reader r(db());
    EXPECT_EQ(r.steps(5).at(0).state.x, 0.0); // the first sample stays
}

TEST_F(logstore_test, first_terminal_event_is_the_outcome)
{
    {
        ls::writer w(db());
        w.begin_run(make_run(6, 0));
        w.add_event({6, ls::outcome_stopped, 3, 0.3, 0, 0, 0, 0, 0, 0, "plant", "stop"});
        w.add_event({6, ls::outcome_aborted, 3, 0.3, 0, 0, 0, 0, 0, 0, "plant", "no command"});
        w.add_event({6, ls::outcome_timeout, 4, 0.4, 0, 0, 0, 0, 0, 0, "plant", "late"});
    }
    ls::reader r(db());
    const auto run = r.run(6);
    ASSERT_TRUE(run);
    // STOPPED counts only while nothing else came; then the first other terminal event wins.
    EXPECT_EQ(run->outcome.value_or(""), "ABORTED");
    EXPECT_EQ(run->reason.value_or(""), "no command");
    EXPECT_EQ(r.events(6).size(), 3u);
}

TEST_F(logstore_test, a_repeated_start_keeps_the_outcome)
{
    {
        ls::writer w(db());
        write_docked_run(w, 1, 10);
    }
    {
        // A restarted logger receives the TRANSIENT_LOCAL RunControl of the last run again,
        // and the RunEvent history.
        ls::writer w(db());
        w.begin_run(make_run(1, 0.5));
        w.add_event({1, ls::event_started, 0, 0.0, 0, 0, 0.5, 0, 0, 0, "plant", ""});
        w.add_event({1, ls::outcome_docked, 9, 0.9, 0, 0, 0, 0, 0, 0, "pilot", "docked"});
        EXPECT_EQ(w.counters().duplicates, 2);
        EXPECT_EQ(w.counters().events, 0);
    }
    ls::reader r(db());
    EXPECT_EQ(r.run(1)->outcome.value_or(""), "DOCKED");
    EXPECT_EQ(r.steps(1).size(), 11u);
    EXPECT_EQ(r.events(1).size(), 2u);
}

TEST_F(logstore_test, reopened_database_keeps_committed_runs_and_appends)
{
    {
        ls::writer w(db());
        write_docked_run(w, 1, 20);
    }
    {
        ls::writer w(db());
        write_docked_run(w, 2, 20);
    }
    ls::reader r(db());
    ASSERT_EQ(r.runs().size(), 2u);
    EXPECT_EQ(r.steps(1).size(), 21u);
    EXPECT_EQ(r.steps(2).size(), 21u);
    EXPECT_EQ(r.run(1)->gaps, 0);
    EXPECT_EQ(r.integrity_check(), "ok");
}

TEST_F(logstore_test, batches_commit_within_the_interval_without_a_flush)
{
    ls::writer_options opt;
    opt.batch_samples = 1'000'000;
    opt.batch_interval = std::chrono::milliseconds(20);
    ls::writer w(db(), opt);
    w.begin_run(make_run(8, 0));
    w.add_state(make_state(8, 0));
    {
        // Uncommitted: a second connection does not see the open batch.
        ls::reader r(db());
        EXPECT_EQ(r.steps(8).size(), 0u);
    }
    ::usleep(40'000);
    w.poll();
    ls::reader r(db());
    EXPECT_EQ(r.steps(8).size(), 1u);
}

TEST_F(logstore_test, batches_commit_when_full)
{
    ls::writer_options opt;
    opt.batch_samples = 10;
    opt.batch_interval = std::chrono::hours(1);
    ls::writer w(db(), opt);
    w.begin_run(make_run(9, 0));
    for (std::int64_t k = 0; k < 25; ++k) {
        w.add_state(make_state(9, k));
    }
    ls::reader r(db());
    EXPECT_EQ(r.steps(9).size(), 19u); // 1 run row + 9 states, then 10 states; 6 still pending
    EXPECT_GE(w.counters().commits, 2);
}

TEST_F(logstore_test, missing_file_is_a_clear_error)
{
    try {
        ls::reader r(db("absent.db"));
        FAIL() << "opened a missing file";
    } catch (const ls::bad_database& e) {
        EXPECT_NE(std::string(e.what()).find("absent.db"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(db("absent.db"))); // a reader never creates one
}

TEST_F(logstore_test, a_file_that_is_not_sqlite_is_a_clear_error)
{
    {
        std::ofstream f(db("junk.db"), std::ios::binary);
        f << "t,x,y\n0,1,2\n" << std::string(5000, 'z');
    }
    try {
        ls::reader r(db("junk.db"));
        FAIL() << "opened a CSV as a log";
    } catch (const ls::bad_database& e) {
        EXPECT_NE(std::string(e.what()).find("junk.db"), std::string::npos) << e.what();
    }
    EXPECT_THROW(ls::writer w(db("junk.db")), ls::bad_database);
}

TEST_F(logstore_test, a_sqlite_file_without_the_schema_is_a_clear_error)
{
    {
        ls::database other(db("other.db"), ls::open_mode::read_write_create);
        other.exec("CREATE TABLE t (a INTEGER)");
    }
    try {
        ls::reader r(db("other.db"));
        FAIL();
    } catch (const ls::bad_database& e) {
        EXPECT_NE(std::string(e.what()).find("not a harbour log"), std::string::npos) << e.what();
    }
}

TEST_F(logstore_test, a_truncated_database_is_a_clear_error_not_a_crash)
{
    {
        ls::writer w(db());
        for (std::int64_t id = 1; id <= 4; ++id) {
            write_docked_run(w, id, 2000);
        }
    }
    // Fold the WAL into the main file, then cut the file in half.
    {
        ls::database d(db(), ls::open_mode::read_write_create);
        d.exec("PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode = DELETE");
    }
    const auto size = fs::file_size(db());
    ASSERT_GT(size, 100'000u);
    fs::resize_file(db(), size / 2);

    bool reported = false;
    try {
        ls::reader r(db());
        // Opening may succeed (page 1 is intact); reading the lost pages must fail cleanly.
        for (const auto& run : r.runs()) {
            (void)r.steps(run.run_id);
        }
        reported = r.integrity_check() != "ok";
    } catch (const ls::bad_database& e) {
        reported = true;
        EXPECT_NE(std::string(e.what()).find("log.db"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(reported);
}

TEST_F(logstore_test, a_corrupted_page_is_a_clear_error_not_a_crash)
{
    {
        ls::writer w(db());
        for (std::int64_t id = 1; id <= 3; ++id) {
            write_docked_run(w, id, 2000);
        }
    }
    {
        ls::database d(db(), ls::open_mode::read_write_create);
        d.exec("PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode = DELETE");
    }
    // Overwrite a run of interior pages (4 KiB each) with garbage.
    {
        std::fstream f(db(), std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(4096 * 5);
        const std::string garbage(4096 * 8, '\xA5');
        f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
    }
    bool reported = false;
    try {
        ls::reader r(db());
        for (const auto& run : r.runs()) {
            (void)r.steps(run.run_id);
            (void)r.dataset({run.run_id});
        }
        reported = r.integrity_check() != "ok";
    } catch (const ls::bad_database&) {
        reported = true;
    }
    EXPECT_TRUE(reported);
}

} // namespace
