// The trainer's models table (models.hpp).

#include "harbour/logstore/models.hpp"

#include "harbour/logstore/sqlite.hpp"

#include <filesystem>

namespace harbour::logstore {

namespace {

constexpr const char* create_models = R"(
CREATE TABLE IF NOT EXISTS models (
  model_id TEXT NOT NULL,
  version INTEGER NOT NULL,
  vessel_id TEXT NOT NULL,
  created_utc TEXT NOT NULL,
  file TEXT NOT NULL,
  runs INTEGER NOT NULL,
  samples INTEGER NOT NULL,
  train_mse REAL,
  test_mse REAL,
  score REAL,
  previous_score REAL,
  published INTEGER NOT NULL,
  flown INTEGER NOT NULL DEFAULT 0,
  docked INTEGER NOT NULL DEFAULT 0,
  metrics TEXT,
  data TEXT,
  PRIMARY KEY (model_id, version)
))";

constexpr const char* columns
    = "model_id, version, vessel_id, created_utc, file, runs, samples, train_mse, test_mse, "
      "score, previous_score, published, flown, docked, metrics, data";

model_record row_of(const statement& s)
{
    model_record r;
    r.model_id = s.column_text(0);
    r.version = s.column_int(1);
    r.vessel_id = s.column_text(2);
    r.created_utc = s.column_text(3);
    r.file = s.column_text(4);
    r.runs = s.column_int(5);
    r.samples = s.column_int(6);
    r.train_mse = s.column_opt_double(7).value_or(0.0);
    r.test_mse = s.column_opt_double(8).value_or(0.0);
    r.score = s.column_opt_double(9).value_or(0.0);
    r.previous_score = s.column_opt_double(10);
    r.published = s.column_int(11) != 0;
    r.flown = s.column_int(12);
    r.docked = s.column_int(13);
    r.metrics_json = s.column_opt_text(14).value_or("");
    r.data_json = s.column_opt_text(15).value_or("");
    return r;
}

} // namespace

struct model_registry::impl {
    database db;
    explicit impl(const std::string& path)
        : db(path, open_mode::read_write_create)
    {
        db.exec(create_models);
    }
};

model_registry::model_registry(const std::string& path)
{
    // read_write_create would make an empty file of a mistyped path: the log must be there.
    if (!std::filesystem::exists(path)) {
        throw bad_database(path
            + ": no such log (the trainer records its models in an existing "
              "log, the one the logger writes)");
    }
    impl_ = std::make_unique<impl>(path);
}

model_registry::~model_registry() = default;
model_registry::model_registry(model_registry&&) noexcept = default;
model_registry& model_registry::operator=(model_registry&&) noexcept = default;

std::int64_t model_registry::next_version(const std::string& model_id) const
{
    statement s(impl_->db, "SELECT COALESCE(MAX(version), 0) + 1 FROM models WHERE model_id = ?");
    s.bind(1, model_id);
    return s.step() ? s.column_int(0) : 1;
}

void model_registry::add(const model_record& r)
{
    statement s(impl_->db,
        std::string("INSERT INTO models (") + columns
            + ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    s.bind(1, r.model_id)
        .bind(2, r.version)
        .bind(3, r.vessel_id)
        .bind(4, r.created_utc)
        .bind(5, r.file)
        .bind(6, r.runs)
        .bind(7, r.samples)
        .bind(8, r.train_mse)
        .bind(9, r.test_mse)
        .bind(10, r.score)
        .bind(11, r.previous_score)
        .bind(12, std::int64_t{r.published ? 1 : 0})
        .bind(13, r.flown)
        .bind(14, r.docked)
        .bind(15, std::string_view(r.metrics_json))
        .bind(16, std::string_view(r.data_json));
    s.run();
}

void model_registry::count_flight(const std::string& model_id, std::int64_t version, bool docked)
{
    statement s(impl_->db,
        "UPDATE models SET flown = flown + 1, docked = docked + ? WHERE model_id = ? AND "
        "version = ?");
    s.bind(1, std::int64_t{docked ? 1 : 0}).bind(2, model_id).bind(3, version);
    s.run();
}

std::vector<model_record> model_registry::all() const
{
    statement s(impl_->db, std::string("SELECT ") + columns + " FROM models ORDER BY rowid");
    std::vector<model_record> out;
    while (s.step()) {
        out.push_back(row_of(s));
    }
    return out;
}

std::optional<model_record> model_registry::last_published(const std::string& model_id) const
{
    statement s(impl_->db,
        std::string("SELECT ") + columns
            + " FROM models WHERE model_id = ? AND published <> 0 ORDER BY version DESC LIMIT 1");
    s.bind(1, model_id);
    if (s.step()) {
        return row_of(s);
    }
    return std::nullopt;
}

} // namespace harbour::logstore
