#include "harbour/logstore/reader.hpp"

#include "harbour/logstore/schema.hpp"

#include <array>
#include <utility>

namespace harbour::logstore {

namespace {

// The columns read_run() reads, in its order. Version 1 has no verdict columns.
std::string run_columns(int version)
{
    return std::string("run_id, vessel_id, condition, x0, y0, psi0, u0, v0, r0, goal_x, goal_y, "
                       "goal_psi, tolerance, commander, mode, seed, dt, substeps, wave_json, "
                       "warp, time_limit_s, outcome, time_s, steps, reason, origin, gaps, ")
        + (version >= 2 ? "complete, complete_detail, " : "NULL, NULL, ")
        + (version >= 3 ? "source" : "NULL") + " FROM runs";
}

// runs.vessel_id as a key: NOT NULL from version 2 on; a hand-made version-1 file may hold NULL,
// which the reader shows as "".
const char* runs_vessel(int version)
{
    return version >= 2 ? "vessel_id" : "COALESCE(vessel_id, '')";
}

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
    if (!q.is_null(27)) {
        r.complete = q.column_int(27) != 0;
    }
    r.complete_detail = q.column_opt_text(28);
    r.source = q.column_opt_text(29);
    return r;
}

std::string list_vessels(const std::vector<std::string>& vessels)
{
    std::string out;
    for (const auto& v : vessels) {
        if (!out.empty()) {
            out += ", ";
        }
        out += v.empty() ? std::string("''") : v;
    }
    return out;
}

} // namespace

ambiguous_run::ambiguous_run(std::int64_t run_id, std::vector<std::string> vessels)
    : common::input_error("run " + std::to_string(run_id) + " exists for vessels "
        + list_vessels(vessels) + ": give --vessel")
    , run_id_(run_id)
    , vessels_(std::move(vessels))
{
}

reader::reader(const std::string& path)
    : db_(path, open_mode::read_only)
    , version_(check_schema(db_))
{
}

std::string reader::key_filter(const std::string& alias) const
{
    const std::string p = alias.empty() ? std::string() : alias + ".";
    if (version_ >= 2) {
        return p + "vessel_id = ?1 AND " + p + "run_id = ?2";
    }
    // Version 1: a sample's vessel is its run's (run ids are unique there).
    return p + "run_id = ?2 AND EXISTS (SELECT 1 FROM runs WHERE run_id = ?2 AND "
        + runs_vessel(version_) + " = ?1)";
}

std::vector<run_info> reader::runs() const
{
    statement q(
        db_, "SELECT " + run_columns(version_) + " ORDER BY run_id, " + runs_vessel(version_));
    std::vector<run_info> out;
    while (q.step()) {
        out.push_back(read_run(q));
    }
    return out;
}

std::optional<run_info> reader::run(const std::string& vessel_id, std::int64_t run_id) const
{
    statement q(db_,
        "SELECT " + run_columns(version_) + " WHERE " + runs_vessel(version_)
            + " = ? AND run_id = ?");
    q.bind(1, std::string_view(vessel_id)).bind(2, run_id);
    if (!q.step()) {
        return std::nullopt;
    }
    return read_run(q);
}

std::optional<run_info> reader::run(std::int64_t run_id) const
{
    const auto vessel = vessel_of(run_id);
    return vessel ? run(*vessel, run_id) : std::nullopt;
}

std::int64_t reader::max_run_id() const
{
    // Live runs' ids are not in the wire's range: whoever numbers new runs counts past the others.
    statement q(db_, "SELECT COALESCE(MAX(run_id), 0) FROM runs WHERE run_id < ?");
    q.bind(1, live_run_id_base);
    return q.step() ? q.column_int(0) : 0;
}

std::vector<std::string> reader::vessels_of(std::int64_t run_id) const
{
    const std::string vessel = runs_vessel(version_);
    statement q(db_, "SELECT " + vessel + " FROM runs WHERE run_id = ? ORDER BY " + vessel);
    q.bind(1, run_id);
    std::vector<std::string> out;
    while (q.step()) {
        out.push_back(q.column_text(0));
    }
    return out;
}

std::optional<std::string> reader::vessel_of(std::int64_t run_id) const
{
    auto vessels = vessels_of(run_id);
    if (vessels.empty()) {
        return std::nullopt;
    }
    if (vessels.size() > 1) {
        throw ambiguous_run(run_id, std::move(vessels));
    }
    return std::move(vessels.front());
}

std::vector<step_row> reader::steps(const std::string& vessel_id, std::int64_t run_id) const
{
    const std::string same_vessel_c = version_ >= 2 ? "c.vessel_id = s.vessel_id AND " : "";
    const std::string same_vessel_w = version_ >= 2 ? "w.vessel_id = s.vessel_id AND " : "";
    statement q(db_,
        "SELECT s.step, s.t, s.x, s.y, s.psi, s.u, s.v, s.r, "
        "c.step, c.t, c.rudder, c.rpm, c.source, "
        "w.step, w.t, w.x_n, w.y_n, w.n_nm, w.eta_surge_m, w.eta_sway_m, "
        "w.eta_yaw_rad, "
            + std::string(version_ >= 3 ? "s.valid, s.lat_deg, s.lon_deg, s.fix_quality, "
                                          "s.measured_ns, s.h_accuracy_m, s.datum_lat_deg, "
                                          "s.datum_lon_deg "
                                        : "NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL ")
            + "FROM states s "
              "LEFT JOIN commands c ON "
            + same_vessel_c
            + "c.run_id = s.run_id AND c.step = s.step "
              "LEFT JOIN wave_forces w ON "
            + same_vessel_w + "w.run_id = s.run_id AND w.step = s.step WHERE " + key_filter("s")
            + " ORDER BY s.step");
    q.bind(1, std::string_view(vessel_id)).bind(2, run_id);
    std::vector<step_row> out;
    while (q.step()) {
        step_row row;
        row.state = state_row{run_id, q.column_int(0), q.column_double(1), q.column_double(2),
            q.column_double(3), q.column_double(4), q.column_double(5), q.column_double(6),
            q.column_double(7)};
        if (!q.is_null(21)) {
            state_nav nav;
            nav.valid = q.column_int(21);
            nav.lat_deg = q.column_opt_double(22);
            nav.lon_deg = q.column_opt_double(23);
            nav.fix_quality = q.column_opt_int(24);
            nav.measured_ns = q.column_opt_int(25).value_or(0);
            nav.h_accuracy_m = q.column_opt_double(26).value_or(0.0);
            nav.datum_lat_deg = q.column_opt_double(27);
            nav.datum_lon_deg = q.column_opt_double(28);
            row.nav = std::move(nav);
        }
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

std::vector<step_row> reader::steps(std::int64_t run_id) const
{
    const auto vessel = vessel_of(run_id);
    return vessel ? steps(*vessel, run_id) : std::vector<step_row>{};
}

std::optional<std::int64_t> reader::last_state_step(
    const std::string& vessel_id, std::int64_t run_id) const
{
    statement q(db_, "SELECT MAX(step) FROM states WHERE " + key_filter(""));
    q.bind(1, std::string_view(vessel_id)).bind(2, run_id);
    return q.step() ? q.column_opt_int(0) : std::nullopt;
}

std::optional<std::int64_t> reader::last_state_step(std::int64_t run_id) const
{
    const auto vessel = vessel_of(run_id);
    return vessel ? last_state_step(*vessel, run_id) : std::nullopt;
}

bool reader::has_waves(const std::string& vessel_id, std::int64_t run_id) const
{
    statement q(db_, "SELECT EXISTS (SELECT 1 FROM wave_forces WHERE " + key_filter("") + ")");
    q.bind(1, std::string_view(vessel_id)).bind(2, run_id);
    return q.step() && q.column_int(0) != 0;
}

bool reader::has_geo(const std::string& vessel_id, std::int64_t run_id) const
{
    if (version_ < 3) {
        return false;
    }
    statement q(db_,
        "SELECT EXISTS (SELECT 1 FROM states WHERE " + key_filter("")
            + " AND lat_deg IS NOT NULL)");
    q.bind(1, std::string_view(vessel_id)).bind(2, run_id);
    return q.step() && q.column_int(0) != 0;
}

bool reader::has_waves(std::int64_t run_id) const
{
    const auto vessel = vessel_of(run_id);
    return vessel && has_waves(*vessel, run_id);
}

std::vector<event_row> reader::events(const std::string& vessel_id, std::int64_t run_id) const
{
    statement q(db_,
        "SELECT kind, step, t, x, y, psi, u, v, r, origin, reason FROM events WHERE "
            + key_filter("") + " ORDER BY rowid");
    q.bind(1, std::string_view(vessel_id)).bind(2, run_id);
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

std::vector<event_row> reader::events(std::int64_t run_id) const
{
    const auto vessel = vessel_of(run_id);
    return vessel ? events(*vessel, run_id) : std::vector<event_row>{};
}

std::vector<dataset_row> reader::dataset(const std::vector<std::int64_t>& run_ids,
    const std::string& condition, bool only_docked, bool only_complete,
    const std::string& label_source) const
{
    std::string sql;
    if (!label_source.empty() && version_ >= 2) {
        // The command of that source where the run obeyed it, else that source's shadow label
        // (?2): a state the source commanded and one it only watched teach the same thing.
        const bool shadow = has_shadow_commands(db_);
        sql = "SELECT s.vessel_id, s.run_id, s.step, s.t, s.x, s.y, s.psi, s.u, s.v, s.r, ";
        sql += shadow ? "COALESCE(c.rudder, h.rudder), COALESCE(c.rpm, h.rpm) "
                      : "c.rudder, c.rpm ";
        sql += "FROM states s "
               "LEFT JOIN commands c ON c.vessel_id = s.vessel_id AND c.run_id = s.run_id "
               "AND c.step = s.step AND c.source = ?2 ";
        if (shadow) {
            sql += "LEFT JOIN shadow_commands h ON h.vessel_id = s.vessel_id AND h.run_id = "
                   "s.run_id AND h.step = s.step AND h.source = ?2 ";
        }
        sql += "JOIN runs r ON r.vessel_id = s.vessel_id AND r.run_id = s.run_id WHERE ";
        sql += shadow ? "(c.step IS NOT NULL OR h.step IS NOT NULL)" : "c.step IS NOT NULL";
        if (only_complete) {
            sql += " AND (r.complete IS NULL OR r.complete <> 0)";
        }
    } else if (version_ >= 2) {
        sql = "SELECT s.vessel_id, s.run_id, s.step, s.t, s.x, s.y, s.psi, s.u, s.v, s.r, "
              "c.rudder, c.rpm FROM states s "
              "JOIN commands c ON c.vessel_id = s.vessel_id AND c.run_id = s.run_id "
              "AND c.step = s.step "
              "JOIN runs r ON r.vessel_id = s.vessel_id AND r.run_id = s.run_id WHERE 1";
        if (only_complete) {
            sql += " AND (r.complete IS NULL OR r.complete <> 0)";
        }
    } else {
        // Version 1 keeps no verdict: every run is "not decided", so only_complete keeps all.
        sql = "SELECT COALESCE(r.vessel_id, ''), s.run_id, s.step, s.t, s.x, s.y, s.psi, s.u, "
              "s.v, s.r, c.rudder, c.rpm FROM states s "
              "JOIN commands c ON c.run_id = s.run_id AND c.step = s.step "
              "JOIN runs r ON r.run_id = s.run_id WHERE 1";
        if (!label_source.empty()) {
            sql += " AND c.source = ?2";
        }
    }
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
    sql += version_ >= 2 ? " ORDER BY s.run_id, s.vessel_id, s.step" : " ORDER BY s.run_id, s.step";
    statement q(db_, sql);
    if (!condition.empty()) {
        q.bind(1, std::string_view(condition));
    }
    if (!label_source.empty()) {
        q.bind(2, std::string_view(label_source));
    }
    std::vector<dataset_row> out;
    while (q.step()) {
        dataset_row d;
        d.vessel_id = q.column_text(0);
        d.run_id = q.column_int(1);
        d.step = q.column_int(2);
        d.t = q.column_double(3);
        d.x = q.column_double(4);
        d.y = q.column_double(5);
        d.psi = q.column_double(6);
        d.u = q.column_double(7);
        d.v = q.column_double(8);
        d.r = q.column_double(9);
        d.rudder = q.column_double(10);
        d.rpm = q.column_double(11);
        out.push_back(std::move(d));
    }
    return out;
}

std::vector<gap_report> reader::gaps(const std::string& vessel_id, std::int64_t run_id) const
{
    std::vector<gap_report> out;
    for (const char* table : std::array{"states", "commands", "wave_forces"}) {
        // Each step whose predecessor in the stream is not step − 1 ends a hole; the first
        // step's predecessor is taken as −1, so a stream that starts late is a hole too.
        statement q(db_,
            std::string("SELECT prev + 1, step - prev - 1 FROM (SELECT step, "
                        "LAG(step, 1, -1) OVER (ORDER BY step) AS prev FROM ")
                + table + " WHERE " + key_filter("") + ") WHERE step - prev > 1 ORDER BY step");
        q.bind(1, std::string_view(vessel_id)).bind(2, run_id);
        while (q.step()) {
            out.push_back(gap_report{run_id, table, q.column_int(0), q.column_int(1), vessel_id});
        }
    }
    return out;
}

std::vector<gap_report> reader::gaps(std::int64_t run_id) const
{
    const auto vessel = vessel_of(run_id);
    return vessel ? gaps(*vessel, run_id) : std::vector<gap_report>{};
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
