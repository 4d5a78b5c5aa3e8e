#include "harbour/logstore/reader.hpp"

#include "harbour/logstore/schema.hpp"

#include <array>

namespace harbour::logstore {

namespace {

constexpr const char* run_columns
    = "run_id, vessel_id, condition, x0, y0, psi0, u0, v0, r0, goal_x, goal_y, goal_psi, "
      "tolerance, commander, mode, seed, dt, substeps, wave_json, warp, time_limit_s, outcome, "
      "time_s, steps, reason, origin, gaps FROM runs";

run_info read_run(const statement& q)
{
    run_info r;
    r.run_id = q.column_int(0);
    r.vessel_id = q.column_text(1);
    r.condition = q.column_text(2);
    r.x0 = q.column_double(3);
    r.y0 = q.column_double(4);
    r.psi0 = q.column_double(5);
    r.u0 = q.column_double(6);
    r.v0 = q.column_double(7);
    r.r0 = q.column_double(8);
    r.goal_x = q.column_opt_double(9);
    r.goal_y = q.column_opt_double(10);
    r.goal_psi = q.column_opt_double(11);
    r.tolerance = q.column_opt_double(12);
    r.commander = q.column_text(13);
    r.mode = q.column_text(14);
    r.seed = q.column_int(15);
    r.dt = q.column_double(16);
    r.substeps = q.column_int(17);
    r.wave_json = q.column_text(18);
    r.warp = q.column_double(19);
    r.time_limit_s = q.column_double(20);
    r.outcome = q.column_opt_text(21);
    r.time_s = q.column_opt_double(22);
    r.steps = q.column_opt_int(23);
    r.reason = q.column_opt_text(24);
    r.origin = q.column_opt_text(25);
    r.gaps = q.column_int(26);
    return r;
}

database open_for_reading(const std::string& path)
{
    database db(path, open_mode::read_only);
    check_schema(db);
    return db;
}

} // namespace

reader::reader(const std::string& path)
    : db_(open_for_reading(path))
{
}

std::vector<run_info> reader::runs() const
{
    statement q(db_, std::string("SELECT ") + run_columns + " ORDER BY run_id");
    std::vector<run_info> out;
    while (q.step()) {
        out.push_back(read_run(q));
    }
    return out;
}

std::optional<run_info> reader::run(std::int64_t run_id) const
{
    statement q(db_, std::string("SELECT ") + run_columns + " WHERE run_id = ?");
    q.bind(1, run_id);
    if (!q.step()) {
        return std::nullopt;
    }
    return read_run(q);
}

std::int64_t reader::max_run_id() const
{
    statement q(db_, "SELECT COALESCE(MAX(run_id), 0) FROM runs");
    return q.step() ? q.column_int(0) : 0;
}

std::vector<step_row> reader::steps(std::int64_t run_id) const
{
    statement q(db_,
        "SELECT s.step, s.t, s.x, s.y, s.psi, s.u, s.v, s.r, "
        "c.step, c.t, c.rudder, c.rpm, c.source, "
        "w.step, w.t, w.x_n, w.y_n, w.n_nm, w.eta_surge_m, w.eta_sway_m, "
        "w.eta_yaw_rad "
        "FROM states s "
        "LEFT JOIN commands c ON c.run_id = s.run_id AND c.step = s.step "
        "LEFT JOIN wave_forces w ON w.run_id = s.run_id AND w.step = s.step "
        "WHERE s.run_id = ? ORDER BY s.step");
    q.bind(1, run_id);
    std::vector<step_row> out;
    while (q.step()) {
        step_row row;
        row.state = state_row{run_id, q.column_int(0), q.column_double(1), q.column_double(2),
            q.column_double(3), q.column_double(4), q.column_double(5), q.column_double(6),
            q.column_double(7)};
        if (!q.is_null(8)) {
            row.command = command_row{run_id, q.column_int(8), q.column_double(9),
                q.column_double(10), q.column_double(11), q.column_text(12)};
        }
        if (!q.is_null(13)) {
            row.wave = wave_row{run_id, q.column_int(13), q.column_double(14), q.column_double(15),
                q.column_double(16), q.column_double(17), q.column_double(18), q.column_double(19),
                q.column_double(20)};
        }
        out.push_back(std::move(row));
    }
    return out;
}

std::optional<std::int64_t> reader::last_state_step(std::int64_t run_id) const
{
    statement q(db_, "SELECT MAX(step) FROM states WHERE run_id = ?");
    q.bind(1, run_id);
    return q.step() ? q.column_opt_int(0) : std::nullopt;
}

bool reader::has_waves(std::int64_t run_id) const
{
    statement q(db_, "SELECT EXISTS (SELECT 1 FROM wave_forces WHERE run_id = ?)");
    q.bind(1, run_id);
    return q.step() && q.column_int(0) != 0;
}

std::vector<event_row> reader::events(std::int64_t run_id) const
{
    statement q(db_,
        "SELECT kind, step, t, x, y, psi, u, v, r, origin, reason FROM events "
        "WHERE run_id = ? ORDER BY rowid");
    q.bind(1, run_id);
    std::vector<event_row> out;
    while (q.step()) {
        event_row e;
        e.run_id = run_id;
        e.kind = q.column_text(0);
        e.step = q.column_int(1);
        e.t = q.column_double(2);
        e.x = q.column_double(3);
        e.y = q.column_double(4);
        e.psi = q.column_double(5);
        e.u = q.column_double(6);
        e.v = q.column_double(7);
        e.r = q.column_double(8);
        e.origin = q.column_text(9);
        e.reason = q.column_text(10);
        out.push_back(std::move(e));
    }
    return out;
}

std::vector<dataset_row> reader::dataset(
    const std::vector<std::int64_t>& run_ids, const std::string& condition, bool only_docked) const
{
    std::string sql = "SELECT s.run_id, s.step, s.t, s.x, s.y, s.psi, s.u, s.v, s.r, c.rudder, "
                      "c.rpm FROM states s "
                      "JOIN commands c ON c.run_id = s.run_id AND c.step = s.step "
                      "JOIN runs r ON r.run_id = s.run_id WHERE 1";
    if (!condition.empty()) {
        sql += " AND r.condition = ?1";
    }
    if (only_docked) {
        sql += " AND r.outcome = 'DOCKED'";
    }
    if (!run_ids.empty()) {
        // carray is not in stock SQLite; the ids are integers, so inline them.
        sql += " AND s.run_id IN (";
        for (std::size_t i = 0; i < run_ids.size(); ++i) {
            // Two appends, not "," + to_string(): GCC 12 warns falsely (-Wrestrict) on the latter.
            if (i != 0) {
                sql += ',';
            }
            sql += std::to_string(run_ids[i]);
        }
        sql += ")";
    }
    sql += " ORDER BY s.run_id, s.step";
    statement q(db_, sql);
    if (!condition.empty()) {
        q.bind(1, std::string_view(condition));
    }
    std::vector<dataset_row> out;
    while (q.step()) {
        dataset_row d;
        d.run_id = q.column_int(0);
        d.step = q.column_int(1);
        d.t = q.column_double(2);
        d.x = q.column_double(3);
        d.y = q.column_double(4);
        d.psi = q.column_double(5);
        d.u = q.column_double(6);
        d.v = q.column_double(7);
        d.r = q.column_double(8);
        d.rudder = q.column_double(9);
        d.rpm = q.column_double(10);
        out.push_back(d);
    }
    return out;
}

std::vector<gap_report> reader::gaps(std::int64_t run_id) const
{
    std::vector<gap_report> out;
    for (const char* table : std::array{"states", "commands", "wave_forces"}) {
        // Each step whose predecessor in the stream is not step − 1 ends a hole; the first
        // step's predecessor is taken as −1, so a stream that starts late is a hole too.
        statement q(db_,
            std::string("SELECT prev + 1, step - prev - 1 FROM (SELECT step, "
                        "LAG(step, 1, -1) OVER (ORDER BY step) AS prev FROM ")
                + table + " WHERE run_id = ?) WHERE step - prev > 1 ORDER BY step");
        q.bind(1, run_id);
        while (q.step()) {
            out.push_back(gap_report{run_id, table, q.column_int(0), q.column_int(1)});
        }
    }
    return out;
}

std::string reader::integrity_check() const
{
    statement q(db_, "PRAGMA integrity_check");
    std::string out;
    while (q.step()) {
        if (!out.empty()) {
            out += "; ";
        }
        out += q.column_text(0);
    }
    return out;
}

} // namespace harbour::logstore
