// logstore: what the logger writes is what the CLI and the trainer read back, gaps are found,
// committed runs survive a reopen, runs are keyed by (vessel, run), a version-1 file is read and
// migrated, the completeness verdict follows the run protocol, commits held for a burst wait for
// the hold's end, and a damaged file is a clear error rather than a crash.

#include "harbour/logstore/reader.hpp"
#include "harbour/logstore/schema.hpp"
#include "harbour/logstore/writer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
namespace ls = harbour::logstore;

namespace {

const std::string boat = "boat1";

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

ls::run_info make_run(std::int64_t id, double psi0, const std::string& vessel = boat)
{
    ls::run_info r;
    r.run_id = id;
    r.vessel_id = vessel;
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
void write_docked_run(
    ls::writer& w, std::int64_t id, std::int64_t n, double psi0 = 0.5, const std::string& v = boat)
{
    auto run = make_run(id, psi0, v);
    w.begin_run(run);
    w.set_goal(id, v, 75.0, 35.0, 0.2618, 0.05);
    w.add_event({id, ls::event_started, 0, 0.0, 0, 0, psi0, 0, 0, 0, "plant", ""}, v);
    for (std::int64_t k = 0; k <= n; ++k) {
        w.add_state(make_state(id, k), v);
        if (k < n) {
            w.add_command(make_command(id, k), v);
        }
    }
    const auto last = make_state(id, n - 1);
    w.add_event({id, ls::outcome_docked, n - 1, last.t, last.x, last.y, last.psi, last.u, last.v,
                    last.r, "pilot", "docked"},
        v);
}

// Samples of one run: states 0..states_to, commands 0..commands_to, wave forces 0..waves_to
// (−1: none), leaving out the steps in `skip`.
struct run_samples {
    run_samples(std::int64_t states, std::int64_t commands, std::int64_t waves = -1,
        std::set<std::int64_t> no_states = {}, std::set<std::int64_t> no_commands = {})
        : states_to(states)
        , commands_to(commands)
        , waves_to(waves)
        , skip_states(std::move(no_states))
        , skip_commands(std::move(no_commands))
    {
    }
    std::int64_t states_to, commands_to, waves_to;
    std::set<std::int64_t> skip_states, skip_commands;
};

void write_samples(ls::writer& w, const std::string& v, std::int64_t id, const run_samples& s)
{
    const auto last = std::max({s.states_to, s.commands_to, s.waves_to});
    for (std::int64_t k = 0; k <= last; ++k) {
        if (k <= s.states_to && s.skip_states.count(k) == 0) {
            w.add_state(make_state(id, k), v);
        }
        if (k <= s.commands_to && s.skip_commands.count(k) == 0) {
            w.add_command(make_command(id, k), v);
        }
        if (k <= s.waves_to) {
            w.add_wave({id, k, 0.1 * static_cast<double>(k), 1.0, 2.0, 3.0, 0, 0, 0}, v);
        }
    }
}

void end_run(ls::writer& w, const std::string& v, std::int64_t id, const char* kind,
    std::int64_t step, const std::string& origin)
{
    w.add_event({id, kind, step, 0.1 * static_cast<double>(step), 0, 0, 0, 0, 0, 0, origin, ""}, v);
}

using run_list = std::vector<std::pair<std::string, std::int64_t>>;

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
            w.add_state(make_state(7, k), boat);
            w.add_command(make_command(7, k), boat);
            w.add_wave(
                {7, k, 0.1 * static_cast<double>(k), 10.0 * k, -5.0, 1.5, 0.1, 0.2, 0.01}, boat);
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
            w.add_state(make_state(3, k), boat);
            w.add_command(make_command(3, k), boat);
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
            w.add_state(make_state(4, k), boat);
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
    w.add_state(make_state(5, 0), boat);
    auto changed = make_state(5, 0);
    changed.x = 99.0;
    w.add_state(changed, boat);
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
        w.add_event({6, ls::outcome_stopped, 3, 0.3, 0, 0, 0, 0, 0, 0, "plant", "stop"}, boat);
        w.add_event(
            {6, ls::outcome_aborted, 3, 0.3, 0, 0, 0, 0, 0, 0, "plant", "no command"}, boat);
        w.add_event({6, ls::outcome_timeout, 4, 0.4, 0, 0, 0, 0, 0, 0, "plant", "late"}, boat);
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
        w.add_event({1, ls::event_started, 0, 0.0, 0, 0, 0.5, 0, 0, 0, "plant", ""}, boat);
        w.add_event({1, ls::outcome_docked, 9, 0.9, 0, 0, 0, 0, 0, 0, "pilot", "docked"}, boat);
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
    w.add_state(make_state(8, 0), boat);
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
        w.add_state(make_state(9, k), boat);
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

// --- (vessel, run) keys ---------------------------------------------------------------------

TEST_F(logstore_test, two_vessels_use_the_same_run_ids_without_clashing)
{
    {
        ls::writer w(db());
        write_docked_run(w, 1, 20, 0.5, "boat1");
        write_docked_run(w, 1, 10, -0.5, "boat2"); // same run id, another vessel
        write_docked_run(w, 2, 5, 0.1, "boat2");
        // Gap detection and duplicates are per vessel: boat2's run 1 starts at step 0 again.
        EXPECT_TRUE(w.take_gaps().empty());
        EXPECT_EQ(w.counters().duplicates, 0);
        EXPECT_EQ(w.counters().runs, 3);
        EXPECT_EQ(w.finish_run("boat1", 1, false).value_or(ls::run_verdict{}).last_state_step, 20);
        EXPECT_EQ(w.finish_run("boat2", 1, false).value_or(ls::run_verdict{}).last_state_step, 10);
    }
    ls::reader r(db());
    EXPECT_EQ(r.schema_version(), ls::schema_version);
    const auto runs = r.runs();
    ASSERT_EQ(runs.size(), 3u); // by run_id, then vessel
    EXPECT_EQ(runs[0].key(), (ls::run_key{"boat1", 1}));
    EXPECT_EQ(runs[1].key(), (ls::run_key{"boat2", 1}));
    EXPECT_EQ(runs[2].key(), (ls::run_key{"boat2", 2}));
    EXPECT_EQ(runs[0].steps.value_or(-1), 20);
    EXPECT_EQ(runs[1].steps.value_or(-1), 10);
    EXPECT_DOUBLE_EQ(runs[1].psi0, -0.5);
    EXPECT_EQ(runs[0].gaps, 0);
    EXPECT_EQ(runs[1].gaps, 0);
    EXPECT_EQ(runs[0].complete, std::optional<bool>(true));
    EXPECT_EQ(runs[1].complete, std::optional<bool>(true));
    EXPECT_FALSE(runs[2].complete.has_value()); // never decided
    EXPECT_EQ(r.max_run_id(), 2);
    EXPECT_EQ(r.vessels_of(1), (std::vector<std::string>{"boat1", "boat2"}));

    EXPECT_EQ(r.steps("boat1", 1).size(), 21u);
    EXPECT_EQ(r.steps("boat2", 1).size(), 11u);
    EXPECT_TRUE(r.steps("boat1", 2).empty());
    EXPECT_EQ(r.events("boat2", 1).size(), 2u);
    EXPECT_EQ(r.last_state_step("boat2", 1).value_or(-1), 10);
    EXPECT_TRUE(r.gaps("boat1", 1).empty());
    EXPECT_FALSE(r.has_waves("boat2", 1));
    EXPECT_FALSE(r.run("boat3", 1).has_value());

    // The run-id-only forms work where the id is unique, and name the vessels where it is not.
    EXPECT_EQ(r.run(2)->vessel_id, "boat2");
    EXPECT_EQ(r.steps(2).size(), 6u);
    EXPECT_FALSE(r.run(7).has_value());
    try {
        (void)r.run(1);
        FAIL() << "an ambiguous run id was accepted";
    } catch (const ls::ambiguous_run& e) {
        EXPECT_STREQ(e.what(), "run 1 exists for vessels boat1, boat2: give --vessel");
        EXPECT_EQ(e.run_id(), 1);
        EXPECT_EQ(e.vessels().size(), 2u);
    }
    EXPECT_THROW((void)r.steps(1), ls::ambiguous_run);
    EXPECT_THROW((void)r.events(1), ls::ambiguous_run);
    EXPECT_THROW((void)r.gaps(1), ls::ambiguous_run);
    EXPECT_THROW((void)r.last_state_step(1), ls::ambiguous_run);
    EXPECT_THROW((void)r.has_waves(1), ls::ambiguous_run);
    // A user error (exit status 2 in the CLI), not a damaged file.
    EXPECT_THROW((void)r.run(1), harbour::common::input_error);

    // The dataset joins within a vessel: each run keeps its own commands.
    const auto data = r.dataset();
    ASSERT_EQ(data.size(), 20u + 10u + 5u);
    EXPECT_EQ(data[0].vessel_id, "boat1");
    EXPECT_EQ(data[20].vessel_id, "boat2");
    EXPECT_EQ(data[20].run_id, 1);
    EXPECT_EQ(data[20].step, 0);
    EXPECT_EQ(data.back().vessel_id, "boat2");
    EXPECT_EQ(data.back().run_id, 2);
    EXPECT_EQ(r.dataset({1}).size(), 30u); // a run id selects that run of every vessel
}

// --- version 1 -> 2 ----------------------------------------------------------------------------

// A version-1 file as a version-1 writer left it: run 1 of boat1 (calm, docked at state 3 by the
// pilot: states 0..4, commands 0..3) and run 2 of boat2 (waves, timed out at state 2 by the
// plant: states 0..2, commands 0..1, wave forces 0..2).
void write_v1_log(const std::string& path)
{
    ls::database d(path, ls::open_mode::read_write_create);
    d.exec(ls::schema_v1_sql);
    d.exec("PRAGMA user_version = 1");
    d.exec("INSERT INTO runs (run_id, vessel_id, condition, x0, y0, psi0, u0, v0, r0, goal_x, "
           "goal_y, goal_psi, tolerance, commander, mode, seed, dt, substeps, wave_json, "
           "outcome, time_s, steps, reason, gaps, warp, time_limit_s, origin) VALUES "
           "(1, 'boat1', 'calm', 0, 0, 0.5, 0, 0, 0, 75, 35, 0.2618, 0.05, 'pilot', "
           "'lockstep', 42, 0.1, 10, '', 'DOCKED', 0.3, 4, 'docked', 0, 1, 400, 'pilot'), "
           "(2, 'boat2', 'waves', 1, 0, 0, 0, 0, 0, NULL, NULL, NULL, NULL, 'pilot', "
           "'lockstep', 7, 0.1, 10, '{}', 'TIMEOUT', 0.2, 2, 'time limit', 0, 1, 0.2, 'plant')");
    for (int k = 0; k <= 4; ++k) {
        const std::string ks = std::to_string(k);
        d.exec("INSERT INTO states VALUES (1, " + ks + ", 0.1 * " + ks + ", " + ks
            + ", 0, 0.5, 2, 0, 0)");
        if (k <= 3) {
            d.exec("INSERT INTO commands VALUES (1, " + ks + ", 0.1 * " + ks
                + ", -0.1, 600, 'PILOT')");
        }
        if (k <= 2) {
            d.exec("INSERT INTO states VALUES (2, " + ks + ", 0.1 * " + ks + ", 1, " + ks
                + ", 0, 1, 0, 0)");
            d.exec("INSERT INTO wave_forces VALUES (2, " + ks + ", 0.1 * " + ks
                + ", 100, -50, 12.5, 0, 0, 0)");
        }
        if (k <= 1) {
            d.exec("INSERT INTO commands VALUES (2, " + ks + ", 0.1 * " + ks
                + ", 0.05, 400, 'PILOT')");
        }
    }
    d.exec("INSERT INTO events VALUES (1, 'STARTED', 0, 0, 0, 0, 0.5, 0, 0, 0, 'plant', ''), "
           "(2, 'STARTED', 0, 0, 1, 0, 0, 0, 0, 0, 'plant', ''), "
           "(1, 'DOCKED', 3, 0.3, 3, 0, 0.5, 2, 0, 0, 'pilot', 'docked'), "
           "(2, 'TIMEOUT', 2, 0.2, 1, 2, 0, 1, 0, 0, 'plant', 'time limit')");
}

int user_version(const std::string& path)
{
    ls::database d(path, ls::open_mode::read_only);
    ls::statement q(d, "PRAGMA user_version");
    return q.step() ? static_cast<int>(q.column_int(0)) : -1;
}

// What both versions must read alike.
void expect_v1_content(const ls::reader& r)
{
    const auto runs = r.runs();
    ASSERT_EQ(runs.size(), 2u);
    EXPECT_EQ(runs[0].key(), (ls::run_key{"boat1", 1}));
    EXPECT_EQ(runs[1].key(), (ls::run_key{"boat2", 2}));
    EXPECT_EQ(runs[0].outcome.value_or(""), "DOCKED");
    EXPECT_EQ(runs[0].origin.value_or(""), "pilot");
    EXPECT_DOUBLE_EQ(runs[0].goal_x.value_or(0), 75.0);
    EXPECT_DOUBLE_EQ(runs[0].time_limit_s, 400.0);
    EXPECT_EQ(runs[0].steps.value_or(-1), 4);
    EXPECT_EQ(runs[1].condition, "waves");
    EXPECT_FALSE(runs[1].goal_x.has_value());
    EXPECT_FALSE(runs[0].complete.has_value()); // version 1 never decided
    EXPECT_FALSE(runs[0].complete_detail.has_value());

    const auto steps = r.steps("boat1", 1);
    ASSERT_EQ(steps.size(), 5u);
    EXPECT_TRUE(steps[3].command.has_value());
    EXPECT_FALSE(steps[4].command.has_value());
    EXPECT_EQ(r.steps(1).size(), 5u);
    EXPECT_TRUE(r.steps("boat2", 1).empty()); // run 1 is boat1's
    EXPECT_FALSE(r.run("boat2", 1).has_value());
    EXPECT_TRUE(r.has_waves("boat2", 2));
    ASSERT_EQ(r.steps("boat2", 2).size(), 3u);
    EXPECT_EQ(r.steps("boat2", 2)[2].wave->x_n, 100.0);
    EXPECT_EQ(r.last_state_step("boat2", 2).value_or(-1), 2);
    const auto events = r.events("boat1", 1);
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[0].kind, "STARTED");
    EXPECT_EQ(events[1].kind, "DOCKED");
    EXPECT_TRUE(r.gaps(2).empty());
    const auto data = r.dataset({}, {}, false, true);
    ASSERT_EQ(data.size(), 4u + 2u);
    EXPECT_EQ(data[0].vessel_id, "boat1");
    EXPECT_EQ(data[4].vessel_id, "boat2");
    EXPECT_EQ(r.max_run_id(), 2);
}

TEST_F(logstore_test, a_version_1_file_is_read_as_it_is)
{
    write_v1_log(db());
    const ls::reader r(db());
    EXPECT_EQ(r.schema_version(), 1);
    expect_v1_content(r);
    EXPECT_EQ(user_version(db()), 1); // a reader never migrates
}

TEST_F(logstore_test, the_writer_migrates_a_version_1_file)
{
    write_v1_log(db());
    {
        ls::writer w(db());
        // Every run with an outcome waits for a verdict; both are complete.
        EXPECT_EQ(w.undecided_runs(), (run_list{{"boat1", 1}, {"boat2", 2}}));
        const auto v1 = w.finish_run("boat1", 1, false);
        ASSERT_TRUE(v1);
        EXPECT_TRUE(v1->complete);
        EXPECT_EQ(v1->last_state_step, 4); // the pilot ended it at state 3
        const auto v2 = w.finish_run("boat2", 2, false);
        ASSERT_TRUE(v2);
        EXPECT_TRUE(v2->complete);
        EXPECT_EQ(v2->last_state_step, 2); // the plant ended it at state 2
        EXPECT_TRUE(w.undecided_runs().empty());
        // Run ids are now free per vessel.
        write_docked_run(w, 1, 5, 0.0, "boat2");
    }
    EXPECT_EQ(user_version(db()), ls::schema_version);
    {
        const ls::reader r(db());
        EXPECT_EQ(r.schema_version(), ls::schema_version);
        EXPECT_EQ(r.run("boat1", 1)->complete, std::optional<bool>(true));
        EXPECT_EQ(r.steps("boat2", 1).size(), 6u);
        EXPECT_EQ(r.integrity_check(), "ok");
    }
    {
        // No table of version 1 is left, and the samples carry their run's vessel.
        ls::database d(db(), ls::open_mode::read_only);
        ls::statement left(d, "SELECT COUNT(*) FROM sqlite_master WHERE name LIKE '%_v1'");
        ASSERT_TRUE(left.step());
        EXPECT_EQ(left.column_int(0), 0);
        ls::statement waves(d, "SELECT DISTINCT vessel_id FROM wave_forces");
        ASSERT_TRUE(waves.step());
        EXPECT_EQ(waves.column_text(0), "boat2");
        EXPECT_FALSE(waves.step());
    }
}

TEST_F(logstore_test, a_migrated_file_keeps_every_version_1_row)
{
    write_v1_log(db());
    {
        ls::writer w(db());
    }
    {
        ls::writer again(db()); // the current version already: nothing to migrate
    }
    const ls::reader r(db());
    EXPECT_EQ(r.schema_version(), ls::schema_version);
    {
        SCOPED_TRACE("migrated");
        expect_v1_content(r);
    }
}

TEST_F(logstore_test, a_failed_migration_leaves_the_file_as_it_was)
{
    {
        // user_version 1, but a 'runs' table without the version-1 columns.
        ls::database d(db(), ls::open_mode::read_write_create);
        d.exec("CREATE TABLE runs (a INTEGER); INSERT INTO runs VALUES (7); "
               "PRAGMA user_version = 1");
    }
    try {
        ls::writer w(db());
        FAIL() << "migrated a file that is not a harbour log";
    } catch (const ls::bad_database& e) {
        EXPECT_NE(std::string(e.what()).find("migrate"), std::string::npos) << e.what();
    }
    // One transaction: rolled back whole.
    EXPECT_EQ(user_version(db()), 1);
    ls::database d(db(), ls::open_mode::read_only);
    ls::statement q(d, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table'");
    ASSERT_TRUE(q.step());
    EXPECT_EQ(q.column_int(0), 1);
}

TEST_F(logstore_test, a_newer_schema_is_refused)
{
    {
        ls::writer w(db());
    }
    {
        ls::database d(db(), ls::open_mode::read_write_create);
        d.exec("PRAGMA user_version = " + std::to_string(ls::schema_version + 1));
    }
    EXPECT_THROW(ls::reader r(db()), ls::bad_database);
    EXPECT_THROW(ls::writer w(db()), ls::bad_database);
}

// --- completeness ------------------------------------------------------------------------------

TEST_F(logstore_test, a_run_is_decided_only_after_its_terminal_event)
{
    ls::writer w(db());
    w.begin_run(make_run(1, 0));
    write_samples(w, boat, 1, {10, 9});
    EXPECT_FALSE(w.finish_run(boat, 1, false));
    EXPECT_FALSE(w.finish_run(boat, 1, true)); // not even forced: the run is not over
    EXPECT_FALSE(w.finish_run(boat, 99, true)); // an unknown run
    EXPECT_TRUE(w.undecided_runs().empty());
    end_run(w, boat, 1, ls::outcome_docked, 9, "pilot");
    const auto v = w.finish_run(boat, 1, false);
    ASSERT_TRUE(v);
    EXPECT_TRUE(v->complete);
    EXPECT_EQ(v->detail, "");
    EXPECT_EQ(v->last_state_step, 10);
    // Stored and committed at once (another connection sees it).
    const ls::reader r(db());
    EXPECT_EQ(r.run(boat, 1)->complete, std::optional<bool>(true));
    EXPECT_FALSE(r.run(boat, 1)->complete_detail.has_value());
    EXPECT_FALSE(r.run(boat, 99).has_value()); // finish_run created no row
    EXPECT_TRUE(w.undecided_runs().empty());
}

TEST_F(logstore_test, a_commander_end_needs_the_state_after_the_last_command)
{
    ls::writer w(db());
    w.begin_run(make_run(1, 0));
    write_samples(w, boat, 1, {9, 9}); // state 10 (the plant's answer to command 9) not yet
    end_run(w, boat, 1, ls::outcome_docked, 9, "pilot");
    EXPECT_FALSE(w.finish_run(boat, 1, false)); // may still come
    EXPECT_EQ(w.undecided_runs(), (run_list{{boat, 1}}));
    {
        const ls::reader r(db());
        EXPECT_FALSE(r.run(boat, 1)->complete.has_value());
    }
    const auto forced = w.finish_run(boat, 1, true);
    ASSERT_TRUE(forced);
    EXPECT_FALSE(forced->complete);
    EXPECT_EQ(forced->detail, "states 10 missing (of 0..10)");
    EXPECT_EQ(forced->last_state_step, 10);
    EXPECT_TRUE(w.undecided_runs().empty());
    {
        const ls::reader r(db());
        const auto run = r.run(boat, 1);
        EXPECT_EQ(run->complete, std::optional<bool>(false));
        EXPECT_EQ(run->complete_detail.value_or(""), "states 10 missing (of 0..10)");
    }
    // The state arrives late after all: 0 turns into 1.
    w.add_state(make_state(1, 10), boat);
    const auto later = w.finish_run(boat, 1, false);
    ASSERT_TRUE(later);
    EXPECT_TRUE(later->complete);
    const ls::reader r(db());
    EXPECT_EQ(r.run(boat, 1)->complete, std::optional<bool>(true));
    EXPECT_FALSE(r.run(boat, 1)->complete_detail.has_value());
}

// A run whose RunControl START never reached the logger (its latched sample replaced by the next
// run's before the logger matched) has states and commands but no condition or initial state: it
// is incomplete, and becomes complete when the START arrives after all.
TEST_F(logstore_test, a_run_without_its_run_control_is_incomplete)
{
    ls::writer w(db());
    write_samples(w, boat, 1, {10, 9});
    end_run(w, boat, 1, ls::outcome_docked, 9, "pilot");
    EXPECT_FALSE(w.finish_run(boat, 1, false)); // the START may still come
    const auto forced = w.finish_run(boat, 1, true);
    ASSERT_TRUE(forced);
    EXPECT_FALSE(forced->complete);
    EXPECT_EQ(forced->detail, "run control: not logged");
    {
        const ls::reader r(db());
        EXPECT_EQ(r.run(boat, 1)->complete, std::optional<bool>(false));
    }
    w.begin_run(make_run(1, 0));
    const auto later = w.finish_run(boat, 1, false);
    ASSERT_TRUE(later);
    EXPECT_TRUE(later->complete);
    EXPECT_EQ(later->detail, "");
}

TEST_F(logstore_test, a_plant_end_is_the_last_state)
{
    ls::writer w(db());
    // Timed out by the plant at state 30: states 0..30, commands 0..29.
    w.begin_run(make_run(1, 0));
    write_samples(w, boat, 1, {30, 29});
    end_run(w, boat, 1, ls::outcome_timeout, 30, "plant");
    const auto plant = w.finish_run(boat, 1, false);
    ASSERT_TRUE(plant);
    EXPECT_TRUE(plant->complete);
    EXPECT_EQ(plant->last_state_step, 30);
    // The same samples ended by the commander at state 30 miss its answer and the state after.
    w.begin_run(make_run(2, 0));
    write_samples(w, boat, 2, {30, 29});
    end_run(w, boat, 2, ls::outcome_aborted, 30, "pilot");
    EXPECT_FALSE(w.finish_run(boat, 2, false));
    const auto pilot = w.finish_run(boat, 2, true);
    ASSERT_TRUE(pilot);
    EXPECT_FALSE(pilot->complete);
    EXPECT_EQ(pilot->last_state_step, 31);
    EXPECT_EQ(pilot->detail, "states 31 missing (of 0..31); commands 30 missing (of 0..30)");
}

TEST_F(logstore_test, missing_commands_make_a_run_incomplete)
{
    ls::writer w(db());
    w.begin_run(make_run(1, 0));
    write_samples(w, boat, 1, {50, 49, -1, {}, {10, 11, 12, 20}});
    end_run(w, boat, 1, ls::outcome_docked, 49, "pilot");
    EXPECT_FALSE(w.finish_run(boat, 1, false));
    const auto v = w.finish_run(boat, 1, true);
    ASSERT_TRUE(v);
    EXPECT_FALSE(v->complete);
    EXPECT_EQ(v->detail, "commands 10..12, 20 missing (of 0..49)");
    // Deciding twice is harmless.
    const auto again = w.finish_run(boat, 1, true);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->detail, v->detail);
}

TEST_F(logstore_test, a_waves_run_needs_every_wave_force)
{
    ls::writer w(db());
    auto waves = make_run(1, 0);
    waves.condition = "waves";
    w.begin_run(waves);
    write_samples(w, boat, 1, {20, 19, 14});
    end_run(w, boat, 1, ls::outcome_docked, 19, "pilot");
    EXPECT_FALSE(w.finish_run(boat, 1, false));
    const auto v = w.finish_run(boat, 1, true);
    ASSERT_TRUE(v);
    EXPECT_FALSE(v->complete);
    EXPECT_EQ(v->detail, "wave_forces 15..19 missing (of 0..19)");

    // Wave forces 0..19 and one beyond: complete (extra samples are fine).
    auto full = make_run(2, 0);
    full.condition = "waves";
    w.begin_run(full);
    write_samples(w, boat, 2, {20, 19, 20});
    end_run(w, boat, 2, ls::outcome_docked, 19, "pilot");
    EXPECT_TRUE(w.finish_run(boat, 2, false).value_or(ls::run_verdict{}).complete);

    // A calm run needs none.
    w.begin_run(make_run(3, 0));
    write_samples(w, boat, 3, {20, 19});
    end_run(w, boat, 3, ls::outcome_docked, 19, "pilot");
    EXPECT_TRUE(w.finish_run(boat, 3, false).value_or(ls::run_verdict{}).complete);
}

TEST_F(logstore_test, samples_out_of_order_and_holes_anywhere_are_tracked)
{
    ls::writer w(db());
    w.begin_run(make_run(1, 0));
    for (std::int64_t k : {0, 1, 3, 2, 6, 5, 4, 9, 7}) { // 8 and 10 missing
        w.add_state(make_state(1, k), boat);
        w.add_command(make_command(1, k), boat);
    }
    end_run(w, boat, 1, ls::outcome_docked, 9, "pilot");
    const auto v = w.finish_run(boat, 1, true);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->detail, "states 8, 10 missing (of 0..10); commands 8 missing (of 0..9)");
    w.add_state(make_state(1, 8), boat);
    w.add_command(make_command(1, 8), boat);
    w.add_state(make_state(1, 10), boat);
    EXPECT_TRUE(w.finish_run(boat, 1, false).value_or(ls::run_verdict{}).complete);
}

TEST_F(logstore_test, held_commits_wait_for_the_end_of_the_hold)
{
    ls::writer_options opt;
    opt.batch_samples = 1'000'000;
    opt.batch_interval = std::chrono::hours(1);
    ls::writer w(db(), opt);
    {
        auto hold = w.hold_commits();
        w.begin_run(make_run(1, 0));
        write_samples(w, boat, 1, {5, 4});
        // Each of these commits at once without a hold.
        end_run(w, boat, 1, ls::outcome_timeout, 5, "plant");
        EXPECT_TRUE(w.finish_run(boat, 1, false).value_or(ls::run_verdict{}).complete);
        {
            auto inner = w.hold_commits(); // nested: only the outermost one commits
        }
        const ls::reader r(db());
        EXPECT_FALSE(r.run(boat, 1).has_value()); // nothing on disk yet
        EXPECT_EQ(w.counters().commits, 0);
    }
    EXPECT_EQ(w.counters().commits, 1);
    const ls::reader r(db());
    const auto run = r.run(boat, 1);
    ASSERT_TRUE(run.has_value());
    EXPECT_EQ(run->outcome.value_or(""), "TIMEOUT");
    EXPECT_EQ(run->complete, std::optional<bool>(true));
    // The verdict let go of the run's steps before the commit: counted in the file instead.
    EXPECT_EQ(run->steps.value_or(-1), 5);
    EXPECT_EQ(run->gaps, 0);
    EXPECT_EQ(r.steps(boat, 1).size(), 6u);
}

TEST_F(logstore_test, steps_and_gaps_describe_the_rows_after_a_restart_and_a_verdict)
{
    {
        ls::writer w(db());
        w.begin_run(make_run(1, 0));
        write_samples(w, boat, 1, {10, 9, -1, {3}}); // states 0..10 but 3, commands 0..9
    }
    ls::writer w(db());
    // Restarted in the middle of the run: it counts on from what the file holds.
    for (std::int64_t k = 11; k <= 20; ++k) {
        if (k != 15) {
            w.add_state(make_state(1, k), boat);
        }
        w.add_command(make_command(1, k - 1), boat);
    }
    w.flush();
    {
        const ls::reader r(db());
        EXPECT_EQ(r.run(boat, 1)->steps.value_or(-1), 20);
        EXPECT_EQ(r.run(boat, 1)->gaps, 2); // states 3 and 15
    }
    w.add_state(make_state(1, 3), boat);
    w.add_state(make_state(1, 15), boat);
    end_run(w, boat, 1, ls::outcome_timeout, 20, "plant");
    EXPECT_TRUE(w.finish_run(boat, 1, false).value_or(ls::run_verdict{}).complete);
    {
        const ls::reader r(db());
        EXPECT_EQ(r.run(boat, 1)->gaps, 0);
    }
    // A late sample after the verdict (the run's steps read back from the file).
    w.add_state(make_state(1, 22), boat);
    w.flush();
    const ls::reader r(db());
    EXPECT_EQ(r.run(boat, 1)->steps.value_or(-1), 22);
    EXPECT_EQ(r.run(boat, 1)->gaps, 1); // state 21
}

TEST_F(logstore_test, a_restarted_writer_decides_runs_logged_earlier)
{
    {
        ls::writer w(db());
        write_docked_run(w, 1, 30); // complete
        w.begin_run(make_run(2, 0));
        write_samples(w, boat, 2, {30, 29, -1, {3, 4, 17}});
        end_run(w, boat, 2, ls::outcome_docked, 29, "pilot");
        w.begin_run(make_run(3, 0)); // in progress when the logger stops
        write_samples(w, boat, 3, {10, 10});
    }
    ls::writer w(db());
    EXPECT_EQ(w.undecided_runs(), (run_list{{boat, 1}, {boat, 2}}));
    EXPECT_TRUE(w.finish_run(boat, 1, false).value_or(ls::run_verdict{}).complete);
    EXPECT_FALSE(w.finish_run(boat, 2, false));
    const auto v2 = w.finish_run(boat, 2, true);
    ASSERT_TRUE(v2);
    EXPECT_EQ(v2->detail, "states 3..4, 17 missing (of 0..30)");
    // Run 3 goes on after the restart: no gap, and complete once it ends.
    write_samples(w, boat, 3, {21, 20});
    EXPECT_TRUE(w.take_gaps().empty());
    EXPECT_EQ(w.counters().duplicates, 11 + 11); // states and commands 0..10 again
    end_run(w, boat, 3, ls::outcome_timeout, 21, "plant");
    EXPECT_TRUE(w.finish_run(boat, 3, false).value_or(ls::run_verdict{}).complete);
    EXPECT_TRUE(w.undecided_runs().empty());
}

TEST_F(logstore_test, a_complete_verdict_is_never_undone)
{
    ls::writer w(db());
    w.begin_run(make_run(1, 0));
    write_samples(w, boat, 1, {5, 4});
    end_run(w, boat, 1, ls::outcome_stopped, 5, "plant");
    EXPECT_TRUE(w.finish_run(boat, 1, false).value_or(ls::run_verdict{}).complete);
    // A sample after the verdict continues where the run was: no gap, a duplicate counted.
    w.add_state(make_state(1, 5), boat);
    w.add_state(make_state(1, 6), boat);
    EXPECT_TRUE(w.take_gaps().empty());
    EXPECT_EQ(w.counters().duplicates, 1);
    // A DOCKED after the STOPPED becomes the outcome; its end would need command 5, but a run
    // found complete stays complete.
    end_run(w, boat, 1, ls::outcome_docked, 5, "pilot");
    const auto v = w.finish_run(boat, 1, true);
    ASSERT_TRUE(v);
    EXPECT_TRUE(v->complete);
    const ls::reader r(db());
    EXPECT_EQ(r.run(boat, 1)->outcome.value_or(""), "DOCKED");
    EXPECT_EQ(r.run(boat, 1)->complete, std::optional<bool>(true));
}

TEST_F(logstore_test, the_dataset_can_leave_out_incomplete_runs)
{
    {
        ls::writer w(db());
        write_docked_run(w, 1, 10); // decided complete
        ASSERT_TRUE(w.finish_run(boat, 1, false));
        w.begin_run(make_run(2, 0)); // decided incomplete
        write_samples(w, boat, 2, {10, 9, -1, {5}});
        end_run(w, boat, 2, ls::outcome_docked, 9, "pilot");
        ASSERT_FALSE(w.finish_run(boat, 2, true).value_or(ls::run_verdict{true, "", 0}).complete);
        write_docked_run(w, 3, 10); // never decided: taken
    }
    const ls::reader r(db());
    auto run_ids = [](const std::vector<ls::dataset_row>& rows) {
        std::set<std::int64_t> ids;
        for (const auto& row : rows) {
            ids.insert(row.run_id);
        }
        return ids;
    };
    EXPECT_EQ(run_ids(r.dataset()), (std::set<std::int64_t>{1, 2, 3}));
    EXPECT_EQ(run_ids(r.dataset({}, {}, false, true)), (std::set<std::int64_t>{1, 3}));
    EXPECT_EQ(run_ids(r.dataset({2}, "calm", true, true)), (std::set<std::int64_t>{}));
    EXPECT_EQ(r.dataset({}, {}, false, true).size(), 20u);
}

// --- version 2 -> 3: source, navigation fields, live and truth runs ------------------------------

// A version-2 file as a version-2 writer left it: run 1 of boat1 (calm, docked by the pilot at
// state 2: states 0..3, commands 0..2), decided complete.
void write_v2_log(const std::string& path)
{
    ls::database d(path, ls::open_mode::read_write_create);
    d.exec(ls::schema_v2_sql);
    d.exec("PRAGMA user_version = 2");
    d.exec("INSERT INTO runs (run_id, vessel_id, condition, x0, y0, psi0, u0, v0, r0, goal_x, "
           "goal_y, goal_psi, tolerance, commander, mode, seed, dt, substeps, wave_json, "
           "outcome, time_s, steps, reason, gaps, warp, time_limit_s, origin, complete, "
           "complete_detail) VALUES ('1', 'boat1', 'calm', 0, 0, 0.5, 0, 0, 0, 75, 35, 0.2618, "
           "0.05, 'pilot', 'lockstep', 42, 0.1, 10, '', 'DOCKED', 0.2, 3, 'docked', 0, 1, 400, "
           "'pilot', 1, NULL)");
    for (int k = 0; k <= 3; ++k) {
        const std::string ks = std::to_string(k);
        d.exec("INSERT INTO states VALUES ('boat1', 1, " + ks + ", 0.1 * " + ks + ", " + ks
            + ", 0, 0.5, 2, 0, 0)");
        if (k <= 2) {
            d.exec("INSERT INTO commands VALUES ('boat1', 1, " + ks + ", 0.1 * " + ks
                + ", -0.1, 600, 'PILOT')");
        }
    }
    d.exec("INSERT INTO events VALUES ('boat1', 1, 'STARTED', 0, 0, 0, 0, 0.5, 0, 0, 0, 'plant', "
           "''), ('boat1', 1, 'DOCKED', 2, 0.2, 2, 0, 0.5, 2, 0, 0, 'pilot', 'docked')");
}

ls::state_nav gnss_nav(std::int64_t k)
{
    ls::state_nav n;
    n.source = ls::source_gnss;
    n.valid = 1 | 2 | ls::state_valid_geo;
    n.lat_deg = 59.9 + 1e-6 * static_cast<double>(k);
    n.lon_deg = 10.7;
    n.fix_quality = 4;
    n.measured_ns = 1'700'000'000'000'000'000 + k * 100'000'000;
    n.h_accuracy_m = 0.02;
    n.datum_lat_deg = 59.9;
    n.datum_lon_deg = 10.7;
    return n;
}

TEST_F(logstore_test, a_version_2_file_is_read_and_migrated_in_place)
{
    write_v2_log(db());
    {
        const ls::reader r(db());
        EXPECT_EQ(r.schema_version(), 2);
        ASSERT_EQ(r.runs().size(), 1u);
        EXPECT_FALSE(r.runs()[0].source.has_value());
        EXPECT_FALSE(r.steps(boat, 1).at(0).nav.has_value());
        EXPECT_FALSE(r.has_geo(boat, 1));
    }
    EXPECT_EQ(user_version(db()), 2); // a reader never migrates
    {
        ls::writer w(db());
        EXPECT_TRUE(w.undecided_runs().empty()); // the v2 verdict is kept
        auto run = make_run(2, 0.0);
        run.mode = "realtime";
        w.begin_run(run);
        for (std::int64_t k = 0; k <= 4; ++k) {
            const auto nav = gnss_nav(k);
            w.add_state(make_state(2, k), boat, &nav);
        }
    }
    EXPECT_EQ(user_version(db()), 3);
    const ls::reader r(db());
    EXPECT_EQ(r.schema_version(), 3);
    EXPECT_EQ(r.integrity_check(), "ok");
    const auto r1 = r.run(boat, 1);
    ASSERT_TRUE(r1);
    EXPECT_EQ(r1->complete, std::optional<bool>(true));
    EXPECT_EQ(r1->outcome.value_or(""), "DOCKED");
    EXPECT_FALSE(r1->source.has_value()); // not recorded by version 2: not guessed
    const auto old_steps = r.steps(boat, 1);
    ASSERT_EQ(old_steps.size(), 4u);
    EXPECT_DOUBLE_EQ(old_steps[3].state.x, 3.0);
    EXPECT_TRUE(old_steps[2].command.has_value());
    EXPECT_FALSE(old_steps[0].nav.has_value());
    EXPECT_EQ(r.run(boat, 2)->source.value_or(""), "gnss");
    const auto steps = r.steps(boat, 2);
    ASSERT_EQ(steps.size(), 5u);
    ASSERT_TRUE(steps[3].nav.has_value());
    EXPECT_EQ(steps[3].nav->valid, 7);
    EXPECT_DOUBLE_EQ(steps[3].nav->lat_deg.value_or(0), 59.9 + 3e-6);
    EXPECT_EQ(steps[3].nav->fix_quality.value_or(0), 4);
    EXPECT_EQ(steps[3].nav->measured_ns, 1'700'000'000'300'000'000);
    EXPECT_DOUBLE_EQ(steps[3].nav->h_accuracy_m, 0.02);
    EXPECT_DOUBLE_EQ(steps[3].nav->datum_lon_deg.value_or(0), 10.7);
    EXPECT_TRUE(r.has_geo(boat, 2));
    EXPECT_FALSE(r.has_geo(boat, 1));
}

TEST_F(logstore_test, a_version_1_file_migrates_through_2_to_3)
{
    write_v1_log(db());
    {
        ls::writer w(db());
    }
    EXPECT_EQ(user_version(db()), 3);
    const ls::reader r(db());
    expect_v1_content(r);
    // The altered tables are the ones a new file gets: same columns, same order.
    ls::database fresh(db("fresh.db"), ls::open_mode::read_write_create);
    ls::ensure_schema(fresh);
    ls::database migrated(db(), ls::open_mode::read_only);
    for (const char* table : {"runs", "states", "commands", "wave_forces", "events"}) {
        auto columns = [&](const ls::database& d) {
            ls::statement q(d,
                std::string("SELECT name, type FROM pragma_table_info('") + table
                    + "') ORDER BY cid");
            std::string out;
            while (q.step()) {
                out += q.column_text(0) + " " + q.column_text(1) + ",";
            }
            return out;
        };
        EXPECT_EQ(columns(migrated), columns(fresh)) << table;
    }
}

TEST_F(logstore_test, the_source_of_a_run_is_recorded_and_mixed_when_it_changes)
{
    {
        ls::writer w(db());
        ls::state_nav sim;
        sim.source = ls::source_simulation;
        sim.valid = 3;
        write_docked_run(w, 1, 3);
        w.add_state(make_state(2, 0), boat, &sim);
        w.add_state(make_state(2, 1), boat, &sim);
        const auto replay = [] {
            ls::state_nav n;
            n.source = ls::source_replay;
            return n;
        }();
        w.add_state(make_state(3, 0), boat, &sim);
        w.add_state(make_state(3, 1), boat, &replay);
        w.add_state(make_state(3, 2), boat, &sim);
    }
    const ls::reader r(db());
    EXPECT_FALSE(r.run(boat, 1)->source.has_value()); // states without their source
    EXPECT_EQ(r.run(boat, 2)->source.value_or(""), "simulation");
    EXPECT_EQ(r.run(boat, 3)->source.value_or(""), "mixed");
    EXPECT_FALSE(r.has_geo(boat, 2)); // no geo bit: no fix stored
    EXPECT_EQ(r.steps(boat, 2).at(1).nav->valid, 3);
}

TEST_F(logstore_test, live_runs_number_states_by_arrival_above_every_wire_run_id)
{
    const std::int64_t start_s = 1'700'000'000;
    std::int64_t first = 0;
    {
        ls::writer w(db());
        write_docked_run(w, 5, 3);
        EXPECT_THROW(w.add_live_state(make_state(0, 0), boat), std::logic_error);
        first = w.begin_live_session(start_s);
        EXPECT_EQ(first, ls::live_run_id_base + start_s);
        EXPECT_TRUE(ls::is_live_run_id(first));
        for (std::int64_t k : {40, 41, 41, 7}) { // the feed's own steps: repeated, backwards
            auto s = make_state(0, k);
            const auto nav = gnss_nav(k);
            w.add_live_state(s, boat, &nav);
        }
        w.add_live_state(make_state(0, 3), "boat2");
        EXPECT_EQ(w.open_live_runs(), (std::vector<ls::run_key>{{boat, first}, {"boat2", first}}));
        w.end_live_run({boat, first}, "logger", "logger stopped");
        EXPECT_FALSE(w.finish_run(boat, first, false)); // nothing says which state is the last
        const auto v = w.finish_run(boat, first, true);
        ASSERT_TRUE(v);
        EXPECT_TRUE(v->complete) << v->detail;
        EXPECT_EQ(v->last_state_step, 3);
        EXPECT_EQ(w.open_live_runs(), (std::vector<ls::run_key>{{"boat2", first}}));
    }
    {
        // A second session in the same second (a restart) gets a run of its own.
        ls::writer w(db());
        EXPECT_EQ(w.begin_live_session(start_s), first + 1);
        EXPECT_EQ(w.begin_live_session(start_s - 100), first + 1); // clock behind
    }
    const ls::reader r(db());
    EXPECT_EQ(r.max_run_id(), 5); // new runs are numbered after the real ones
    const auto live = r.run(boat, first);
    ASSERT_TRUE(live);
    EXPECT_EQ(live->mode, "live");
    EXPECT_EQ(live->source.value_or(""), "gnss");
    EXPECT_EQ(live->outcome.value_or(""), "STOPPED");
    EXPECT_EQ(live->reason.value_or(""), "logger stopped");
    EXPECT_EQ(live->origin.value_or(""), "logger");
    EXPECT_EQ(live->steps.value_or(-1), 3);
    EXPECT_EQ(live->gaps, 0);
    EXPECT_EQ(live->complete, std::optional<bool>(true));
    const auto steps = r.steps(boat, first);
    ASSERT_EQ(steps.size(), 4u); // every sample, duplicates of the feed's step included
    EXPECT_DOUBLE_EQ(steps[3].state.t, 0.7); // arrival order, the feed's own time
    EXPECT_DOUBLE_EQ(steps[1].nav->lat_deg.value_or(0), 59.9 + 41e-6);
    EXPECT_FALSE(r.run("boat2", first)->outcome.has_value()); // never ended: still open
    EXPECT_TRUE(r.dataset().size() == 3u); // the docked run's commands; live runs have none
}

TEST_F(logstore_test, a_truth_run_is_decided_on_its_feeds_terminal_event)
{
    const std::string truth = ls::truth_vessel(boat);
    EXPECT_EQ(truth, "boat1.truth");
    std::string main;
    EXPECT_TRUE(ls::is_truth_vessel(truth, &main));
    EXPECT_EQ(main, boat);
    EXPECT_FALSE(ls::is_truth_vessel(".truth"));
    {
        ls::writer w(db());
        auto run = make_run(3, 0.25);
        run.mode = "realtime";
        w.begin_run(run);
        for (std::int64_t k = 0; k <= 20; ++k) { // the feed's counter
            const auto nav = gnss_nav(k);
            w.add_state(make_state(3, k), boat, &nav);
        }
        ls::state_nav sim;
        sim.source = ls::source_simulation;
        for (std::int64_t k = 0; k <= 50; ++k) { // the plant's counter, k = 30 lost
            if (k != 30) {
                w.add_state(make_state(3, k), truth, &sim);
            }
        }
        EXPECT_FALSE(w.finish_run(truth, 3, true)); // its feed's run has not ended
        EXPECT_TRUE(w.undecided_runs().empty());
        end_run(w, boat, 3, ls::outcome_timeout, 50, "plant"); // the plant's step 50
        EXPECT_EQ(w.undecided_runs(), (run_list{{boat, 3}, {truth, 3}}));
        EXPECT_FALSE(w.finish_run(boat, 3, false)); // more of the feed's states may come
        const auto feed = w.finish_run(boat, 3, true);
        ASSERT_TRUE(feed); // states 0..20 of the feed; the plant's 50 is not the feed's
        EXPECT_TRUE(feed->complete) << feed->detail;
        EXPECT_EQ(feed->last_state_step, 20);
        EXPECT_FALSE(w.finish_run(truth, 3, false)); // a hole: wait for it
        const auto t = w.finish_run(truth, 3, true);
        ASSERT_TRUE(t);
        EXPECT_FALSE(t->complete);
        EXPECT_EQ(t->detail, "states 30 missing (of 0..50)");
        EXPECT_TRUE(w.undecided_runs().empty());
    }
    const ls::reader r(db());
    const auto t = r.run(truth, 3);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->outcome.value_or(""), "TIMEOUT"); // the run's, copied
    EXPECT_EQ(t->mode, "realtime");
    EXPECT_DOUBLE_EQ(t->psi0, 0.25);
    EXPECT_EQ(t->source.value_or(""), "simulation");
    EXPECT_EQ(t->complete, std::optional<bool>(false));
    EXPECT_TRUE(r.events(truth, 3).empty());
    EXPECT_EQ(r.run(boat, 3)->source.value_or(""), "gnss");
    EXPECT_THROW((void)r.run(3), ls::ambiguous_run); // two vessels have run 3
}

TEST_F(logstore_test, real_time_runs_need_contiguous_states_not_every_command)
{
    ls::writer w(db());
    auto run = make_run(1, 0);
    run.mode = "realtime";
    // A plant's own real-time run: the pilot answers some states, docks at state 12, the plant
    // has published up to 14 by then.
    w.begin_run(run);
    for (std::int64_t k = 0; k <= 14; ++k) {
        w.add_state(make_state(1, k), boat);
        if (k % 3 == 0 && k <= 12) {
            w.add_command(make_command(1, k), boat);
        }
    }
    end_run(w, boat, 1, ls::outcome_docked, 12, "pilot");
    auto v = w.finish_run(boat, 1, false);
    ASSERT_TRUE(v);
    EXPECT_TRUE(v->complete) << v->detail;
    EXPECT_EQ(v->last_state_step, 14);
    // A feed's run docked at the feed's step 9 with only states 0..7 logged: 8 and 9 missing.
    run.run_id = 2;
    w.begin_run(run);
    for (std::int64_t k = 0; k <= 7; ++k) {
        const auto nav = gnss_nav(k);
        w.add_state(make_state(2, k), boat, &nav);
    }
    end_run(w, boat, 2, ls::outcome_docked, 9, "pilot");
    EXPECT_FALSE(w.finish_run(boat, 2, false));
    v = w.finish_run(boat, 2, true);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->detail, "states 8..9 missing (of 0..9)");
    // A plant's real-time run timed out at 30 with states 0..29: state 30 missing.
    run.run_id = 3;
    w.begin_run(run);
    write_samples(w, boat, 3, {29, -1, -1});
    end_run(w, boat, 3, ls::outcome_timeout, 30, "plant");
    v = w.finish_run(boat, 3, true);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->detail, "states 30 missing (of 0..30)");
    // Lockstep keeps its rule: the same states and commands are incomplete there.
    w.begin_run(make_run(4, 0));
    for (std::int64_t k = 0; k <= 14; ++k) {
        w.add_state(make_state(4, k), boat);
        if (k % 3 == 0 && k <= 12) {
            w.add_command(make_command(4, k), boat);
        }
    }
    end_run(w, boat, 4, ls::outcome_docked, 12, "pilot");
    EXPECT_FALSE(w.finish_run(boat, 4, false));
    v = w.finish_run(boat, 4, true);
    ASSERT_TRUE(v);
    EXPECT_FALSE(v->complete);
    EXPECT_EQ(v->last_state_step, 13);
}

} // namespace
