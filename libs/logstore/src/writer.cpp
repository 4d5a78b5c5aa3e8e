#include "harbour/logstore/writer.hpp"

#include "harbour/common/version.hpp"
#include "harbour/logstore/schema.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <iostream>
#include <iterator>

namespace harbour::logstore {

namespace {

enum stream_index { stream_states = 0, stream_commands = 1, stream_waves = 2 };
constexpr const char* stream_names[3] = {"states", "commands", "wave_forces"};

// The steps logged in one stream of a run, as disjoint, non-adjacent ranges [first, end). A run
// logged in order is one range, so this stays a handful of entries whatever the run's length.
class step_set {
public:
    void insert(std::int64_t step)
    {
        auto next = ranges_.upper_bound(step); // first range starting after step
        if (next != ranges_.begin()) {
            const auto prev = std::prev(next);
            if (prev->second > step) {
                return; // already there
            }
            if (prev->second == step) {
                prev->second = step + 1;
                if (next != ranges_.end() && next->first == step + 1) {
                    prev->second = next->second;
                    ranges_.erase(next);
                }
                return;
            }
        }
        if (next != ranges_.end() && next->first == step + 1) {
            const std::int64_t end = next->second;
            ranges_.erase(next);
            ranges_.emplace(step, end);
            return;
        }
        ranges_.emplace(step, step + 1);
    }

    // Adds first..last (inclusive), merging with what is there.
    void insert_range(std::int64_t first, std::int64_t last)
    {
        // Ranges come from the file once per run, a few of them: one insert per step would do,
        // but a long run would make that a loop over thousands.
        std::int64_t end = last + 1;
        auto it = ranges_.upper_bound(first);
        if (it != ranges_.begin() && std::prev(it)->second >= first) {
            --it;
            first = std::min(first, it->first);
        }
        while (it != ranges_.end() && it->first <= end) {
            end = std::max(end, it->second);
            it = ranges_.erase(it);
        }
        ranges_.emplace(first, end);
    }

    // One past the largest step, 0 when empty: the next step expected in order.
    std::int64_t end() const { return ranges_.empty() ? 0 : ranges_.rbegin()->second; }
    bool empty() const { return ranges_.empty(); }
    // How many steps: a few ranges to add up.
    std::int64_t count() const
    {
        std::int64_t n = 0;
        for (const auto& [first, end] : ranges_) {
            n += end - first;
        }
        return n;
    }

    // The holes in first..last, as inclusive ranges.
    std::vector<std::pair<std::int64_t, std::int64_t>> missing(
        std::int64_t first, std::int64_t last) const
    {
        std::vector<std::pair<std::int64_t, std::int64_t>> holes;
        std::int64_t cursor = first;
        auto it = ranges_.upper_bound(first);
        if (it != ranges_.begin() && std::prev(it)->second > first) {
            cursor = std::prev(it)->second;
        }
        for (; it != ranges_.end() && it->first <= last; ++it) {
            if (it->first > cursor) {
                holes.emplace_back(cursor, it->first - 1);
            }
            cursor = std::max(cursor, it->second);
        }
        if (cursor <= last) {
            holes.emplace_back(cursor, last);
        }
        return holes;
    }

private:
    std::map<std::int64_t, std::int64_t> ranges_; // first → one past the last
};

// "states 1495..1795 missing (of 0..1795)"; a long list of holes is cut after a few.
std::string describe_missing(const char* stream,
    const std::vector<std::pair<std::int64_t, std::int64_t>>& holes, std::int64_t last)
{
    constexpr std::size_t shown = 8;
    std::string out = stream;
    for (std::size_t i = 0; i < holes.size() && i < shown; ++i) {
        out += i == 0 ? " " : ", ";
        out += std::to_string(holes[i].first);
        if (holes[i].second != holes[i].first) {
            out += "..";
            out += std::to_string(holes[i].second);
        }
    }
    if (holes.size() > shown) {
        out += " (+";
        out += std::to_string(holes.size() - shown);
        out += " more ranges)";
    }
    out += " missing (of 0..";
    out += std::to_string(last);
    out += ')';
    return out;
}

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
    // Which builds wrote the file: the first, and the latest (a key-value table beside the
    // schema's; readers of any version ignore it).
    db.exec("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)");
    statement(db, "INSERT OR IGNORE INTO meta (key, value) VALUES ('created_by', ?)")
        .bind(1, std::string_view(common::version))
        .step();
    statement(db, "INSERT OR REPLACE INTO meta (key, value) VALUES ('last_written_by', ?)")
        .bind(1, std::string_view(common::version))
        .step();
    return db;
}

std::string count_sql(const char* table)
{
    return std::string("SELECT COUNT(*), MAX(step) FROM ") + table
        + " WHERE vessel_id = ? AND run_id = ?";
}

// The contiguous ranges of steps of a stream ("gaps and islands": step − row number is constant
// along a range), one row per range.
std::string islands_sql(const char* table)
{
    return std::string("SELECT MIN(step), MAX(step) FROM (SELECT step, step - ROW_NUMBER() "
                       "OVER (ORDER BY step) AS island FROM ")
        + table + " WHERE vessel_id = ? AND run_id = ?) GROUP BY island";
}

} // namespace

struct writer::run_track {
    bool row_known = false; // the run's row exists
    // Steps logged per stream, read from the file on first use (before this writer's first
    // insert into it), then kept up to date in memory.
    std::array<std::optional<step_set>, 3> streams;
    // The terminal event that is the run's outcome, read from the file on first use.
    struct terminal_event {
        std::string kind;
        std::int64_t step = 0;
        std::string origin;
    };
    bool terminal_loaded = false;
    std::optional<terminal_event> terminal;
    // From the run's row, on first use: its condition, mode, source and the verdict stored
    // (runs.complete). begin_run and add_state keep condition, mode and source up to date.
    bool row_loaded = false;
    std::string condition;
    std::string mode;
    std::string source; // "" while NULL
    std::optional<bool> stored;
};

std::string truth_vessel(const std::string& vessel_id)
{
    return vessel_id + truth_suffix;
}

bool is_truth_vessel(const std::string& vessel_id, std::string* main)
{
    constexpr std::string_view suffix = truth_suffix;
    if (vessel_id.size() <= suffix.size()
        || vessel_id.compare(vessel_id.size() - suffix.size(), suffix.size(), suffix) != 0) {
        return false;
    }
    if (main != nullptr) {
        *main = vessel_id.substr(0, vessel_id.size() - suffix.size());
    }
    return true;
}

bool is_terminal(const std::string& kind)
{
    return kind == outcome_docked || kind == outcome_timeout || kind == outcome_aborted
        || kind == outcome_fault || kind == outcome_stopped;
}

std::string to_string(const run_key& key)
{
    return key.vessel_id + "/" + std::to_string(key.run_id);
}

writer::writer(const std::string& path, writer_options options)
    : db_(open_for_writing(path))
    , options_(options)
    , insert_run_(db_, "INSERT OR IGNORE INTO runs (vessel_id, run_id) VALUES (?, ?)")
    , update_run_(db_,
          "UPDATE runs SET condition = ?, x0 = ?, y0 = ?, psi0 = ?, "
          "u0 = ?, v0 = ?, r0 = ?, commander = ?, mode = ?, seed = ?, dt = ?, "
          "substeps = ?, wave_json = ?, warp = ?, time_limit_s = ? "
          "WHERE vessel_id = ? AND run_id = ?")
    , update_goal_(db_,
          "UPDATE runs SET goal_x = ?, goal_y = ?, goal_psi = ?, tolerance = ? "
          "WHERE vessel_id = ? AND run_id = ?")
    , insert_state_(db_,
          "INSERT OR IGNORE INTO states (vessel_id, run_id, step, t, x, y, psi, u, v, r, valid, "
          "lat_deg, lon_deg, fix_quality, measured_ns, h_accuracy_m, datum_lat_deg, "
          "datum_lon_deg) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
    , insert_command_(db_,
          "INSERT OR IGNORE INTO commands (vessel_id, run_id, step, t, rudder, rpm, source) "
          "VALUES (?, ?, ?, ?, ?, ?, ?)")
    , insert_shadow_(db_,
          "INSERT OR IGNORE INTO shadow_commands (vessel_id, run_id, step, t, rudder, rpm, "
          "source) VALUES (?, ?, ?, ?, ?, ?, ?)")
    , insert_wave_(db_,
          "INSERT OR IGNORE INTO wave_forces (vessel_id, run_id, step, t, x_n, y_n, n_nm, "
          "eta_surge_m, eta_sway_m, eta_yaw_rad) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
    , insert_event_(db_,
          "INSERT INTO events (vessel_id, run_id, kind, step, t, x, y, psi, u, v, r, origin, "
          "reason) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
    ,
    // The first terminal event wins; STOPPED only while nothing else came (docs/logging.md,
    // `outcome`).
    set_outcome_(db_,
        "UPDATE runs SET outcome = ?1, time_s = ?2, reason = ?3, origin = ?4 "
        "WHERE vessel_id = ?5 AND run_id = ?6 AND (outcome IS NULL OR (outcome = 'STOPPED' AND "
        "?1 <> 'STOPPED'))")
    , count_stream_{statement(db_, count_sql("states")), statement(db_, count_sql("commands")),
          statement(db_, count_sql("wave_forces"))}
    , islands_{statement(db_, islands_sql("states")), statement(db_, islands_sql("commands")),
          statement(db_, islands_sql("wave_forces"))}
    , set_steps_gaps_(db_, "UPDATE runs SET steps = ?, gaps = ? WHERE vessel_id = ? AND run_id = ?")
    , find_event_(
          db_, "SELECT 1 FROM events WHERE vessel_id = ? AND run_id = ? AND kind = ? AND step = ?")
    ,
    // The same rule as set_outcome_, over the events already logged: the first non-STOPPED
    // terminal event, else the first STOPPED (rowid order is arrival order).
    find_terminal_(db_,
        "SELECT kind, step, origin FROM events WHERE vessel_id = ? AND run_id = ? AND kind IN "
        "('DOCKED', 'TIMEOUT', 'ABORTED', 'FAULT', 'STOPPED') "
        "ORDER BY kind = 'STOPPED', rowid LIMIT 1")
    , find_row_(db_,
          "SELECT condition, complete, mode, source FROM runs WHERE vessel_id = ? AND run_id = ?")
    , set_complete_(db_,
          "UPDATE runs SET complete = ?, complete_detail = ? WHERE vessel_id = ? AND run_id = ?")
    , set_source_(db_, "UPDATE runs SET source = ? WHERE vessel_id = ? AND run_id = ?")
    ,
    // A truth run takes what its feed's run was asked to do and how it ended, once (the feed's
    // run has the RunControl and the events; the truth run has none of its own).
    copy_main_(db_,
        "UPDATE runs SET (condition, x0, y0, psi0, u0, v0, r0, goal_x, goal_y, goal_psi, "
        "tolerance, commander, mode, seed, dt, substeps, wave_json, warp, time_limit_s, outcome, "
        "time_s, reason, origin) = (SELECT condition, x0, y0, psi0, u0, v0, r0, goal_x, goal_y, "
        "goal_psi, tolerance, commander, mode, seed, dt, substeps, wave_json, warp, "
        "time_limit_s, outcome, time_s, reason, origin FROM runs m WHERE m.vessel_id = ?1 AND "
        "m.run_id = ?3) WHERE vessel_id = ?2 AND run_id = ?3 AND outcome IS NULL")
    , has_run_(db_, "SELECT 1 FROM runs WHERE vessel_id = ? AND run_id = ?")
    , last_state_(db_,
          "SELECT step, t, x, y, psi, u, v, r FROM states WHERE vessel_id = ? AND run_id = ? "
          "ORDER BY step DESC LIMIT 1")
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
    if (failed_) {
        throw *failed_;
    }
    if (!in_batch_) {
        db_.exec("BEGIN IMMEDIATE");
        in_batch_ = true;
        pending_ = 0;
        batch_start_ = std::chrono::steady_clock::now();
    }
}

writer::run_track& writer::track_of(const run_key& key)
{
    auto it = runs_.find(key);
    if (it == runs_.end()) {
        it = runs_.emplace(key, std::make_unique<run_track>()).first;
    }
    return *it->second;
}

writer::run_track& writer::ensure_run(const run_key& key)
{
    run_track& t = track_of(key);
    if (!t.row_known) {
        insert_run_.bind(1, std::string_view(key.vessel_id)).bind(2, key.run_id);
        insert_run_.run();
        if (db_.changes() > 0) {
            ++counters_.runs;
        }
        t.row_known = true;
    }
    return t;
}

void writer::begin_run(const run_info& run)
{
    begin_batch();
    const run_key key = run.key();
    run_track& t = ensure_run(key);
    auto& q = update_run_;
    q.bind(1, std::string_view(run.condition))
        .bind(2, run.x0)
        .bind(3, run.y0)
        .bind(4, run.psi0)
        .bind(5, run.u0)
        .bind(6, run.v0)
        .bind(7, run.r0)
        .bind(8, std::string_view(run.commander))
        .bind(9, std::string_view(run.mode))
        .bind(10, run.seed)
        .bind(11, run.dt)
        .bind(12, run.substeps)
        .bind(13, std::string_view(run.wave_json))
        .bind(14, run.warp)
        .bind(15, run.time_limit_s)
        .bind(16, std::string_view(key.vessel_id))
        .bind(17, key.run_id);
    q.run();
    // finish_run's rule depends on it (wave forces for a waves run); a later load_row reads the
    // same value back from the row.
    t.condition = run.condition;
    t.mode = run.mode;
    if (run.goal_x && run.goal_y && run.goal_psi && run.tolerance) {
        update_goal_.bind(1, *run.goal_x)
            .bind(2, *run.goal_y)
            .bind(3, *run.goal_psi)
            .bind(4, *run.tolerance)
            .bind(5, std::string_view(key.vessel_id))
            .bind(6, key.run_id);
        update_goal_.run();
    }
    dirty_runs_.insert(key);
    after_add();
}

void writer::set_goal(std::int64_t run_id, const std::string& vessel_id, double x, double y,
    double psi, double tolerance)
{
    begin_batch();
    const run_key key{vessel_id, run_id};
    ensure_run(key);
    update_goal_.bind(1, x)
        .bind(2, y)
        .bind(3, psi)
        .bind(4, tolerance)
        .bind(5, std::string_view(vessel_id))
        .bind(6, run_id);
    update_goal_.run();
    after_add();
}

void writer::load_stream(const run_key& key, run_track& t, int stream)
{
    if (t.streams[static_cast<std::size_t>(stream)]) {
        return;
    }
    // What an earlier logger committed for the run (a restart in the middle of a run, or a run
    // decided after a restart). Read before this writer's first insert into the stream.
    step_set steps;
    auto& q = islands_[stream];
    q.bind(1, std::string_view(key.vessel_id)).bind(2, key.run_id);
    while (q.step()) {
        steps.insert_range(q.column_int(0), q.column_int(1));
    }
    q.reset();
    t.streams[static_cast<std::size_t>(stream)] = std::move(steps);
}

void writer::track(const run_key& key, run_track& t, int stream, std::int64_t step)
{
    load_stream(key, t, stream);
    // Live gap detection: the next expected step continues after the largest one logged.
    const std::int64_t expected = t.streams[static_cast<std::size_t>(stream)]->end();
    if (step > expected) {
        gap_report g{key.run_id, stream_names[stream], expected, step - expected, key.vessel_id};
        counters_.missing_steps += g.count;
        new_gaps_.push_back(std::move(g));
    }
}

void writer::insert_sample(
    statement& insert, const run_key& key, int stream, std::int64_t step, std::int64_t& added)
{
    begin_batch();
    run_track& t = ensure_run(key);
    // Before the insert: the first sample of a stream looks up what is already logged.
    track(key, t, stream, step);
    insert.run();
    if (db_.changes() == 0) {
        ++counters_.duplicates;
    } else {
        ++added;
        t.streams[static_cast<std::size_t>(stream)]->insert(step);
    }
    dirty_runs_.insert(key);
    after_add();
}

void writer::add_state(const state_row& s, const std::string& vessel_id, const state_nav* nav)
{
    insert_state_.bind(1, std::string_view(vessel_id))
        .bind(2, s.run_id)
        .bind(3, s.step)
        .bind(4, s.t)
        .bind(5, s.x)
        .bind(6, s.y)
        .bind(7, s.psi)
        .bind(8, s.u)
        .bind(9, s.v)
        .bind(10, s.r);
    if (nav != nullptr) {
        insert_state_.bind(11, nav->valid)
            .bind(12, nav->lat_deg)
            .bind(13, nav->lon_deg)
            .bind(14, nav->fix_quality)
            .bind(15, nav->measured_ns)
            .bind(16, nav->h_accuracy_m)
            .bind(17, nav->datum_lat_deg)
            .bind(18, nav->datum_lon_deg);
    } else {
        for (int i = 11; i <= 18; ++i) {
            insert_state_.bind(i, nullptr);
        }
    }
    const run_key key{vessel_id, s.run_id};
    insert_sample(insert_state_, key, stream_states, s.step, counters_.states);
    if (nav != nullptr && !nav->source.empty()) {
        note_source(key, nav->source);
    }
}

void writer::note_source(const run_key& key, const std::string& source)
{
    run_track& t = track_of(key);
    load_row(key, t);
    if (t.source == source || t.source == source_mixed) {
        return; // the common case: one query per run, then none
    }
    begin_batch();
    t.source = t.source.empty() ? source : std::string(source_mixed);
    set_source_.bind(1, std::string_view(t.source))
        .bind(2, std::string_view(key.vessel_id))
        .bind(3, key.run_id);
    set_source_.run();
    dirty_runs_.insert(key);
    after_add();
}

bool writer::has_run(const run_key& key)
{
    const auto it = runs_.find(key);
    if (it != runs_.end() && it->second->row_known) {
        return true;
    }
    has_run_.bind(1, std::string_view(key.vessel_id)).bind(2, key.run_id);
    const bool found = has_run_.step();
    has_run_.reset();
    return found;
}

std::int64_t writer::begin_live_session(std::int64_t unix_seconds)
{
    // Above every id an earlier session used, even one started in the same second (a restart)
    // or by a machine whose clock was behind: a live run is never appended to by a later session.
    statement q(db_, "SELECT MAX(run_id) FROM runs WHERE run_id >= ?");
    q.bind(1, live_run_id_base);
    std::int64_t id = live_run_id_base + std::max<std::int64_t>(unix_seconds, 0);
    if (q.step() && !q.is_null(0)) {
        id = std::max(id, q.column_int(0) + 1);
    }
    live_run_id_ = id;
    return id;
}

std::int64_t writer::add_live_state(state_row s, const std::string& vessel_id, const state_nav* nav)
{
    if (!live_run_id_) {
        throw std::logic_error("logstore: add_live_state before begin_live_session");
    }
    const run_key key{vessel_id, *live_run_id_};
    run_track& t = track_of(key);
    if (!t.row_known && !has_run(key)) {
        run_info r;
        r.run_id = key.run_id;
        r.vessel_id = vessel_id;
        r.mode = mode_live;
        // Nothing was asked of a live run: no step, no substeps, no time limit.
        r.dt = 0;
        r.substeps = 0;
        r.warp = 0;
        begin_run(r);
    }
    load_stream(key, t, stream_states);
    // Numbered by arrival: the feed's own step counts nothing the log can check here.
    s.run_id = key.run_id;
    s.step = t.streams[stream_states]->end();
    add_state(s, vessel_id, nav);
    return s.step;
}

std::vector<run_key> writer::open_live_runs() const
{
    statement q(db_,
        "SELECT vessel_id, run_id FROM runs WHERE run_id >= ? AND outcome IS NULL "
        "ORDER BY run_id, vessel_id");
    q.bind(1, live_run_id_base);
    std::vector<run_key> out;
    while (q.step()) {
        out.push_back({q.column_text(0), q.column_int(1)});
    }
    return out;
}

void writer::end_live_run(const run_key& key, const std::string& origin, const std::string& reason)
{
    event_row e;
    e.run_id = key.run_id;
    e.kind = outcome_stopped;
    last_state_.bind(1, std::string_view(key.vessel_id)).bind(2, key.run_id);
    if (last_state_.step()) {
        e.step = last_state_.column_int(0);
        e.t = last_state_.column_double(1);
        e.x = last_state_.column_double(2);
        e.y = last_state_.column_double(3);
        e.psi = last_state_.column_double(4);
        e.u = last_state_.column_double(5);
        e.v = last_state_.column_double(6);
        e.r = last_state_.column_double(7);
    }
    last_state_.reset();
    e.origin = origin;
    e.reason = reason;
    add_event(e, key.vessel_id);
}

void writer::add_command(const command_row& c, const std::string& vessel_id)
{
    insert_command_.bind(1, std::string_view(vessel_id))
        .bind(2, c.run_id)
        .bind(3, c.step)
        .bind(4, c.t)
        .bind(5, c.rudder)
        .bind(6, c.rpm)
        .bind(7, std::string_view(c.source));
    insert_sample(
        insert_command_, {vessel_id, c.run_id}, stream_commands, c.step, counters_.commands);
}

void writer::add_shadow_command(const command_row& c, const std::string& vessel_id)
{
    // No run row, gap tracking or verdict: a shadow's labels say nothing about whether the run
    // itself was logged whole, and may come after its verdict.
    begin_batch();
    insert_shadow_.bind(1, std::string_view(vessel_id))
        .bind(2, c.run_id)
        .bind(3, c.step)
        .bind(4, c.t)
        .bind(5, c.rudder)
        .bind(6, c.rpm)
        .bind(7, std::string_view(c.source));
    insert_shadow_.run();
    if (db_.changes() == 0) {
        ++counters_.duplicates;
    } else {
        ++counters_.shadow_commands;
    }
    after_add();
}

void writer::add_wave(const wave_row& w, const std::string& vessel_id)
{
    insert_wave_.bind(1, std::string_view(vessel_id))
        .bind(2, w.run_id)
        .bind(3, w.step)
        .bind(4, w.t)
        .bind(5, w.x_n)
        .bind(6, w.y_n)
        .bind(7, w.n_nm)
        .bind(8, w.eta_surge_m)
        .bind(9, w.eta_sway_m)
        .bind(10, w.eta_yaw_rad);
    insert_sample(insert_wave_, {vessel_id, w.run_id}, stream_waves, w.step, counters_.waves);
}

void writer::load_terminal(const run_key& key, run_track& t)
{
    if (t.terminal_loaded) {
        return;
    }
    find_terminal_.bind(1, std::string_view(key.vessel_id)).bind(2, key.run_id);
    if (find_terminal_.step()) {
        t.terminal = run_track::terminal_event{find_terminal_.column_text(0),
            find_terminal_.column_int(1), find_terminal_.column_text(2)};
    }
    find_terminal_.reset();
    t.terminal_loaded = true;
}

void writer::add_event(const event_row& e, const std::string& vessel_id)
{
    begin_batch();
    const run_key key{vessel_id, e.run_id};
    run_track& t = ensure_run(key);
    // RunEvents are TRANSIENT_LOCAL: a restarted logger receives the old ones again.
    find_event_.bind(1, std::string_view(vessel_id))
        .bind(2, e.run_id)
        .bind(3, std::string_view(e.kind))
        .bind(4, e.step);
    const bool seen = find_event_.step();
    find_event_.reset();
    if (seen) {
        ++counters_.duplicates;
        after_add();
        return;
    }
    insert_event_.bind(1, std::string_view(vessel_id))
        .bind(2, e.run_id)
        .bind(3, std::string_view(e.kind))
        .bind(4, e.step)
        .bind(5, e.t)
        .bind(6, e.x)
        .bind(7, e.y)
        .bind(8, e.psi)
        .bind(9, e.u)
        .bind(10, e.v)
        .bind(11, e.r)
        .bind(12, std::string_view(e.origin))
        .bind(13, std::string_view(e.reason));
    insert_event_.run();
    ++counters_.events;
    dirty_runs_.insert(key);
    if (is_terminal(e.kind)) {
        if (!t.terminal_loaded) {
            // Reads the events logged, this one included: the same rule as below.
            load_terminal(key, t);
        } else if (!t.terminal
            || (t.terminal->kind == outcome_stopped && e.kind != outcome_stopped)) {
            t.terminal = run_track::terminal_event{e.kind, e.step, e.origin};
        }
        set_outcome_.bind(1, std::string_view(e.kind))
            .bind(2, e.t)
            .bind(3, std::string_view(e.reason))
            .bind(4, std::string_view(e.origin))
            .bind(5, std::string_view(vessel_id))
            .bind(6, e.run_id);
        set_outcome_.run();
        // A run's end is the moment a reader (the campaign, a test) looks: commit it now (or
        // when the caller's hold_commits() ends).
        commit_now();
        return;
    }
    after_add();
}

void writer::load_row(const run_key& key, run_track& t)
{
    if (t.row_loaded) {
        return;
    }
    find_row_.bind(1, std::string_view(key.vessel_id)).bind(2, key.run_id);
    if (find_row_.step()) {
        t.condition = find_row_.column_text(0);
        if (!find_row_.is_null(1)) {
            t.stored = find_row_.column_int(1) != 0;
        }
        t.mode = find_row_.column_text(2);
        t.source = find_row_.column_text(3);
    }
    find_row_.reset();
    t.row_loaded = true;
}

void writer::store_verdict(const run_key& key, run_track& t, const run_verdict& v)
{
    begin_batch();
    set_complete_.bind(1, std::int64_t{v.complete ? 1 : 0});
    if (v.complete) {
        set_complete_.bind(2, nullptr);
    } else {
        set_complete_.bind(2, std::string_view(v.detail));
    }
    set_complete_.bind(3, std::string_view(key.vessel_id)).bind(4, key.run_id);
    set_complete_.run();
    t.stored = v.complete;
    // The verdict is what the logger's bookkeeping and the campaign wait for: on disk now (or
    // when the caller's hold_commits() ends), with the run's steps and gaps from memory.
    commit_now();
    if (v.complete) {
        // A complete run needs its steps no more (the verdict is final); a late sample reloads
        // them from the file. Keeps a long-lived logger's memory to the runs still open.
        for (auto& steps : t.streams) {
            steps.reset();
        }
    }
}

std::optional<run_verdict> writer::finish_run(
    const std::string& vessel_id, std::int64_t run_id, bool force)
{
    const run_key key{vessel_id, run_id};
    // A run this writer has not seen gets a tracking entry, never a row: an unknown run has no
    // terminal event, so nothing is stored for it.
    run_track& t = track_of(key);
    std::string main_vessel;
    const bool truth = is_truth_vessel(vessel_id, &main_vessel);
    std::optional<run_track::terminal_event> terminal;
    if (truth) {
        // The truth run ends with its feed's run: that run's terminal event is its basis.
        if (!has_run(key)) {
            return std::nullopt;
        }
        const run_key main{main_vessel, run_id};
        run_track& m = track_of(main);
        load_terminal(main, m);
        terminal = m.terminal;
    } else {
        load_terminal(key, t);
        terminal = t.terminal;
    }
    if (!terminal) {
        return std::nullopt;
    }
    load_row(key, t);
    run_verdict v;
    struct need {
        int stream;
        std::int64_t last;
    };
    std::vector<need> needs;
    const bool states_only = truth || t.mode == "realtime" || t.mode == mode_live;
    if (!states_only) {
        // Lockstep (and any run without a RunControl): every state answered, in order.
        v.last_state_step = terminal->origin == "plant" ? terminal->step : terminal->step + 1;
        const std::int64_t last = v.last_state_step;
        needs = {{stream_states, last}, {stream_commands, last - 1}};
        if (t.condition == "waves") {
            needs.push_back({stream_waves, last - 1});
        }
    } else {
        // Real time, live and truth: the states' own counter, contiguous from 0 to the last one
        // logged; commanders answer only some states, so commands are not required. The terminal
        // event's step counts these states only when both come from the same clock: not the
        // plant's TIMEOUT of a run whose states a navigation feed numbers, not a commander's
        // DOCKED at a feed's step for the truth (the plant's steps), never for a live run.
        load_stream(key, t, stream_states);
        const std::int64_t last_seen = t.streams[stream_states]->end() - 1;
        bool same_clock = false;
        if (truth) {
            same_clock = terminal->origin == "plant";
        } else if (t.mode == "realtime") {
            same_clock
                = terminal->origin != "plant" || t.source.empty() || t.source == source_simulation;
        }
        v.last_state_step = std::max(last_seen, same_clock ? terminal->step : -1);
        needs = {{stream_states, v.last_state_step}};
        if (!same_clock && !force && t.stored != true) {
            // Nothing says which state is the last: states still on their way would be judged
            // beyond the end. Decided when forced (the logger's patience, its shutdown).
            return std::nullopt;
        }
    }
    if (t.stored == true) {
        // Never 1 into 0: samples are never removed, so what was complete stays complete (a
        // STOPPED outcome replaced by a later DOCKED does not reopen the question).
        v.complete = true;
        return v;
    }
    std::string detail;
    if (states_only && v.last_state_step < 0) {
        detail = "states: none logged";
    }
    for (const auto& n : needs) {
        if (n.last < 0) {
            continue;
        }
        load_stream(key, t, n.stream);
        const auto holes = t.streams[static_cast<std::size_t>(n.stream)]->missing(0, n.last);
        if (!holes.empty()) {
            if (!detail.empty()) {
                detail += "; ";
            }
            detail += describe_missing(stream_names[n.stream], holes, n.last);
        }
    }
    if (!truth && t.mode.empty() && t.condition.empty()) {
        // No RunControl START logged: the run's condition, initial state and commander are
        // unknown, so the states cannot be used as a run (and a late START may still come).
        detail = "run control: not logged" + (detail.empty() ? "" : "; " + detail);
    }
    v.complete = detail.empty();
    if (!v.complete && !force) {
        return std::nullopt;
    }
    v.detail = std::move(detail);
    if (truth) {
        begin_batch();
        copy_main_.bind(1, std::string_view(main_vessel))
            .bind(2, std::string_view(vessel_id))
            .bind(3, run_id);
        copy_main_.run();
    }
    store_verdict(key, t, v);
    return v;
}

std::vector<std::pair<std::string, std::int64_t>> writer::undecided_runs() const
{
    // A truth run has no outcome of its own until it is decided: it waits once its feed's run
    // has one.
    statement q(db_,
        "SELECT vessel_id, run_id FROM runs r WHERE complete IS NULL AND (outcome IS NOT NULL "
        "OR (length(vessel_id) > 6 AND substr(vessel_id, -6) = '.truth' AND EXISTS (SELECT 1 "
        "FROM runs m WHERE m.run_id = r.run_id AND m.vessel_id = substr(r.vessel_id, 1, "
        "length(r.vessel_id) - 6) AND m.outcome IS NOT NULL))) ORDER BY run_id, vessel_id");
    std::vector<std::pair<std::string, std::int64_t>> out;
    while (q.step()) {
        out.emplace_back(q.column_text(0), q.column_int(1));
    }
    return out;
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

void writer::refresh_run(const run_key& key)
{
    // Authoritative gap count from what is committed: every stream must hold steps 0..max.
    // A stream this writer tracks holds exactly the rows of the file (read from it before the
    // first insert, then every insert that added a row), so its count and largest step are
    // taken from memory; one it does not is counted in the file. Counting a long run's rows at
    // every commit would cost more than inserting them.
    std::int64_t gaps = 0;
    std::optional<std::int64_t> last_state;
    const auto it = runs_.find(key);
    for (int s = 0; s < 3; ++s) {
        if (it != runs_.end() && it->second->streams[static_cast<std::size_t>(s)]) {
            const step_set& steps = *it->second->streams[static_cast<std::size_t>(s)];
            if (!steps.empty()) {
                gaps += steps.end() - steps.count();
                if (s == stream_states) {
                    last_state = steps.end() - 1;
                }
            }
            continue;
        }
        auto& q = count_stream_[s];
        q.bind(1, std::string_view(key.vessel_id)).bind(2, key.run_id);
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
    set_steps_gaps_.bind(1, last_state)
        .bind(2, gaps)
        .bind(3, std::string_view(key.vessel_id))
        .bind(4, key.run_id);
    set_steps_gaps_.run();
}

void writer::commit_now()
{
    if (holds_ > 0) {
        commit_due_ = true;
        return;
    }
    commit();
}

writer::commit_hold writer::hold_commits()
{
    ++holds_;
    return commit_hold(*this);
}

void writer::release_hold()
{
    if (--holds_ == 0 && commit_due_) {
        commit();
    }
}

writer::commit_hold::~commit_hold()
{
    if (w_ == nullptr) {
        return;
    }
    try {
        w_->release_hold();
    } catch (const std::exception& e) {
        // A destructor must not throw; the next commit (poll, flush, destructor) retries.
        std::cerr << "logstore: commit to " << w_->db_.path() << " failed: " << e.what() << '\n';
    }
}

void writer::commit()
{
    commit_due_ = false;
    if (failed_) {
        throw *failed_;
    }
    if (!in_batch_) {
        return;
    }
    try {
        for (const run_key& key : dirty_runs_) {
            refresh_run(key);
        }
        db_.exec("COMMIT");
    } catch (const sqlite_error& e) {
        // SQLite ends the transaction itself on some errors (SQLITE_FULL, SQLITE_IOERR): the
        // batch is gone, and a COMMIT retried later would only say "no transaction is active".
        if (sqlite3_get_autocommit(db_.handle()) != 0) {
            in_batch_ = false;
            failed_ = e;
        }
        throw;
    }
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
