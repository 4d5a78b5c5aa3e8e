#pragma once
// The models a trainer made, kept in the log beside the runs they were trained on and flown in:
// table `models`, one row per (model_id, version). A row is written in one transaction once the
// model file is on disk, so a trainer killed mid-training leaves no row and no file of the
// model it was making. Like shadow_commands the table is optional: created by the first
// registry that opens a log, never looked at by readers that do not know it.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace harbour::logstore {

struct model_record {
    std::string model_id;
    std::int64_t version = 0; // ≥ 1, per model_id
    std::string vessel_id; // whom its ModelUpdate is for ("": the default model)
    std::string created_utc; // "2026-01-31T12:00:00Z"
    std::string file; // the model file (JSON), absolute
    std::int64_t runs = 0; // runs and samples trained on
    std::int64_t samples = 0;
    double train_mse = 0.0; // scaled units, as the model's metrics
    double test_mse = 0.0;
    // The error that decided "better" (sum over targets of test MSE / target variance, on this
    // training's test part), for this model and for the last published one on the same data;
    // empty: there was none, or it takes other features.
    double score = 0.0;
    std::optional<double> previous_score;
    bool published = false; // sent as a ModelUpdate (it was better)
    // Closed loop: runs flown with it in force, and of those docked.
    std::int64_t flown = 0;
    std::int64_t docked = 0;
    std::string metrics_json; // the model's metrics
    std::string data_json; // which runs it learned from
};

class model_registry {
public:
    // Opens the log at `path` for writing (it must exist: bad_database otherwise) and creates
    // the table if missing.
    explicit model_registry(const std::string& path);
    ~model_registry();
    model_registry(model_registry&&) noexcept;
    model_registry& operator=(model_registry&&) noexcept;
    model_registry(const model_registry&) = delete;
    model_registry& operator=(const model_registry&) = delete;

    // The next free version of `model_id` (1 for a new one).
    std::int64_t next_version(const std::string& model_id) const;
    // Adds a row; throws sqlite_error if (model_id, version) exists.
    void add(const model_record& r);
    // One more run flown with (model_id, version) in force; `docked`: it docked.
    void count_flight(const std::string& model_id, std::int64_t version, bool docked);
    // Every row, oldest first.
    std::vector<model_record> all() const;
    // The newest published row of `model_id`, if any.
    std::optional<model_record> last_published(const std::string& model_id) const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::logstore
