#include "harbour/logstore/writer.hpp"

#include "harbour/logstore/schema.hpp"

#include <iostream>

namespace harbour::logstore {

namespace {

enum stream_index { stream_states = 0, stream_commands = 1, stream_waves = 2 };
constexpr const char* stream_names[3] = {"states", "commands", "wave_forces"};

database open_for_writing(const std::string& path)
{
    database db(path, open_mode::read_write_create);
    // WAL: readers (the CLI, the trainer) never block the logger and vice versa. NORMAL
    // synchronous is durable across a crash of the process (not of the OS), which is the failure
    // the logger must survive.
    {
        statement wal(db, "PRAGMA journal_mode = WAL");
        if (!wal.step() || wal.column_text(0) != "wal") {
            throw bad_database(path + ": cannot switch the log database to WAL mode");
        }
    }
    db.exec("PRAGMA synchronous = NORMAL");
    ensure_schema(db);
    return db;
}

} // namespace

bool is_terminal(const std::string& kind)
{
    return kind == outcome_docked || kind == outcome_timeout || kind == outcome_aborted
        || kind == outcome_fault || kind == outcome_stopped;
}

writer::writer(const std::string& path, writer_options options)
    : db_(open_for_writing(path))
    , options_(options)
    , insert_run_(db_, "INSERT OR IGNORE INTO runs (run_id, vessel_id) VALUES (?, ?)")
    , update_run_(db_,
          "UPDATE runs SET vessel_id = ?, condition = ?, x0 = ?, y0 = ?, psi0 = ?, "
          "u0 = ?, v0 = ?, r0 = ?, commander = ?, mode = ?, seed = ?, dt = ?, "
          "substeps = ?, wave_json = ?, warp = ?, time_limit_s = ? "
          "WHERE run_id = ?")
    , update_goal_(db_,
          "UPDATE runs SET goal_x = ?, goal_y = ?, goal_psi = ?, tolerance = ? "
          "WHERE run_id = ?")
    , insert_state_(db_,
          "INSERT OR IGNORE INTO states (run_id, step, t, x, y, psi, u, v, r) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)")
    , insert_command_(db_,
          "INSERT OR IGNORE INTO commands (run_id, step, t, rudder, rpm, source) "
          "VALUES (?, ?, ?, ?, ?, ?)")
    , insert_wave_(db_,
          "INSERT OR IGNORE INTO wave_forces (run_id, step, t, x_n, y_n, n_nm, "
          "eta_surge_m, eta_sway_m, eta_yaw_rad) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)")
    , insert_event_(db_,
          "INSERT INTO events (run_id, kind, step, t, x, y, psi, u, v, r, origin, "
          "reason) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
    ,
    // The first terminal event wins; STOPPED only while nothing else came (the brief's rule).
    set_outcome_(db_,
        "UPDATE runs SET outcome = ?1, time_s = ?2, reason = ?3, origin = ?4 "
        "WHERE run_id = ?5 AND (outcome IS NULL OR (outcome = 'STOPPED' AND "
        "?1 <> 'STOPPED'))")
    , count_stream_{statement(db_, "SELECT COUNT(*), MAX(step) FROM states WHERE run_id = ?"),
          statement(db_, "SELECT COUNT(*), MAX(step) FROM commands WHERE run_id = ?"),
          statement(db_, "SELECT COUNT(*), MAX(step) FROM wave_forces WHERE run_id = ?")}
    , set_steps_gaps_(db_, "UPDATE runs SET steps = ?, gaps = ? WHERE run_id = ?")
    , find_event_(db_, "SELECT 1 FROM events WHERE run_id = ? AND kind = ? AND step = ?")
{
}

writer::~writer()
{
    try {
        flush();
    } catch (const std::exception& e) {
        std::cerr << "logstore: final commit to " << db_.path() << " failed: " << e.what() << '\n';
    }
}

void writer::begin_batch()
{
    if (!in_batch_) {
        db_.exec("BEGIN IMMEDIATE");
        in_batch_ = true;
        pending_ = 0;
        batch_start_ = std::chrono::steady_clock::now();
    }
}

void writer::ensure_run(std::int64_t run_id, const std::string& vessel_id)
{
    if (runs_known_.count(run_id) != 0) {
        return;
    }
    insert_run_.bind(1, run_id).bind(2, std::string_view(vessel_id));
    insert_run_.run();
    if (db_.changes() > 0) {
        ++counters_.runs;
    }
    runs_known_.insert(run_id);
}

void writer::begin_run(const run_info& run)
{
    begin_batch();
    ensure_run(run.run_id, run.vessel_id);
    auto& q = update_run_;
    q.bind(1, std::string_view(run.vessel_id))
        .bind(2, std::string_view(run.condition))
        .bind(3, run.x0)
        .bind(4, run.y0)
        .bind(5, run.psi0)
        .bind(6, run.u0)
        .bind(7, run.v0)
        .bind(8, run.r0)
        .bind(9, std::string_view(run.commander))
        .bind(10, std::string_view(run.mode))
        .bind(11, run.seed)
        .bind(12, run.dt)
        .bind(13, run.substeps)
        .bind(14, std::string_view(run.wave_json))
        .bind(15, run.warp)
        .bind(16, run.time_limit_s)
        .bind(17, run.run_id);
    q.run();
    if (run.goal_x && run.goal_y && run.goal_psi && run.tolerance) {
        update_goal_.bind(1, *run.goal_x)
            .bind(2, *run.goal_y)
            .bind(3, *run.goal_psi)
            .bind(4, *run.tolerance)
            .bind(5, run.run_id);
        update_goal_.run();
    }
    dirty_runs_.insert(run.run_id);
    after_add();
}

void writer::set_goal(std::int64_t run_id, const std::string& vessel_id, double x, double y,
    double psi, double tolerance)
{
    begin_batch();
    ensure_run(run_id, vessel_id);
    update_goal_.bind(1, x).bind(2, y).bind(3, psi).bind(4, tolerance).bind(5, run_id);
    update_goal_.run();
    after_add();
}

void writer::track(std::int64_t run_id, int stream, std::int64_t step)
{
    const auto key = std::make_pair(run_id, stream);
    auto it = next_step_.find(key);
    if (it == next_step_.end()) {
        // First sample of this stream since the writer opened: continue after whatever an
        // earlier logger committed for the run (a restart in the middle of a run).
        auto& q = count_stream_[stream];
        q.bind(1, run_id);
        std::int64_t expected = 0;
        if (q.step() && !q.is_null(1)) {
            expected = q.column_int(1) + 1;
        }
        q.reset();
        it = next_step_.emplace(key, expected).first;
    }
    if (step > it->second) {
        gap_report g{run_id, stream_names[stream], it->second, step - it->second};
        counters_.missing_steps += g.count;
        new_gaps_.push_back(std::move(g));
    }
    if (step >= it->second) {
        it->second = step + 1;
    }
}

void writer::insert_sample(statement& insert, std::int64_t run_id, const std::string& vessel_id,
    int stream, std::int64_t step, std::int64_t& added)
{
    begin_batch();
    ensure_run(run_id, vessel_id);
    // Before the insert: the first sample of a stream looks up what is already logged.
    track(run_id, stream, step);
    insert.run();
    if (db_.changes() == 0) {
        ++counters_.duplicates;
    } else {
        ++added;
    }
    dirty_runs_.insert(run_id);
    after_add();
}

void writer::add_state(const state_row& s, const std::string& vessel_id)
{
    insert_state_.bind(1, s.run_id)
        .bind(2, s.step)
        .bind(3, s.t)
        .bind(4, s.x)
        .bind(5, s.y)
        .bind(6, s.psi)
        .bind(7, s.u)
        .bind(8, s.v)
        .bind(9, s.r);
    insert_sample(insert_state_, s.run_id, vessel_id, stream_states, s.step, counters_.states);
}

void writer::add_command(const command_row& c, const std::string& vessel_id)
{
    insert_command_.bind(1, c.run_id)
        .bind(2, c.step)
        .bind(3, c.t)
        .bind(4, c.rudder)
        .bind(5, c.rpm)
        .bind(6, std::string_view(c.source));
    insert_sample(
        insert_command_, c.run_id, vessel_id, stream_commands, c.step, counters_.commands);
}

void writer::add_wave(const wave_row& w, const std::string& vessel_id)
{
    insert_wave_.bind(1, w.run_id)
        .bind(2, w.step)
        .bind(3, w.t)
        .bind(4, w.x_n)
        .bind(5, w.y_n)
        .bind(6, w.n_nm)
        .bind(7, w.eta_surge_m)
        .bind(8, w.eta_sway_m)
        .bind(9, w.eta_yaw_rad);
    insert_sample(insert_wave_, w.run_id, vessel_id, stream_waves, w.step, counters_.waves);
}

void writer::add_event(const event_row& e, const std::string& vessel_id)
{
    begin_batch();
    ensure_run(e.run_id, vessel_id);
    // RunEvents are TRANSIENT_LOCAL: a restarted logger receives the old ones again.
    find_event_.bind(1, e.run_id).bind(2, std::string_view(e.kind)).bind(3, e.step);
    const bool seen = find_event_.step();
    find_event_.reset();
    if (seen) {
        ++counters_.duplicates;
        after_add();
        return;
    }
    insert_event_.bind(1, e.run_id)
        .bind(2, std::string_view(e.kind))
        .bind(3, e.step)
        .bind(4, e.t)
        .bind(5, e.x)
        .bind(6, e.y)
        .bind(7, e.psi)
        .bind(8, e.u)
        .bind(9, e.v)
        .bind(10, e.r)
        .bind(11, std::string_view(e.origin))
        .bind(12, std::string_view(e.reason));
    insert_event_.run();
    ++counters_.events;
    dirty_runs_.insert(e.run_id);
    if (is_terminal(e.kind)) {
        set_outcome_.bind(1, std::string_view(e.kind))
            .bind(2, e.t)
            .bind(3, std::string_view(e.reason))
            .bind(4, std::string_view(e.origin))
            .bind(5, e.run_id);
        set_outcome_.run();
        // A run's end is the moment a reader (the campaign, a test) looks: commit it now.
        commit();
        return;
    }
    after_add();
}

void writer::after_add()
{
    ++pending_;
    if (pending_ >= options_.batch_samples
        || std::chrono::steady_clock::now() - batch_start_ >= options_.batch_interval) {
        commit();
    }
}

void writer::poll()
{
    if (in_batch_ && std::chrono::steady_clock::now() - batch_start_ >= options_.batch_interval) {
        commit();
    }
}

void writer::flush()
{
    commit();
}

void writer::refresh_run(std::int64_t run_id)
{
    // Authoritative gap count from what is committed: every stream must hold steps 0..max.
    std::int64_t gaps = 0;
    std::optional<std::int64_t> last_state;
    for (int s = 0; s < 3; ++s) {
        auto& q = count_stream_[s];
        q.bind(1, run_id);
        if (q.step() && !q.is_null(1)) {
            const std::int64_t count = q.column_int(0);
            const std::int64_t max = q.column_int(1);
            gaps += (max + 1) - count;
            if (s == stream_states) {
                last_state = max;
            }
        }
        q.reset();
    }
    set_steps_gaps_.bind(1, last_state).bind(2, gaps).bind(3, run_id);
    set_steps_gaps_.run();
}

void writer::commit()
{
    if (!in_batch_) {
        return;
    }
    for (std::int64_t run_id : dirty_runs_) {
        refresh_run(run_id);
    }
    db_.exec("COMMIT");
    in_batch_ = false;
    pending_ = 0;
    dirty_runs_.clear();
    ++counters_.commits;
}

std::vector<gap_report> writer::take_gaps()
{
    std::vector<gap_report> out;
    out.swap(new_gaps_);
    return out;
}

} // namespace harbour::logstore
