// harbour-trainer's node (trainer_node.hpp).

#include "harbour/trainer/trainer_node.hpp"

#include "harbour/ann/model.hpp"
#include "harbour/common/error.hpp"
#include "harbour/logstore/models.hpp"
#include "harbour/node/convert.hpp"
#include "harbour/node/presence.hpp"
#include "harbour/protocol/types.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace harbour::trainer {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// Thrown from the epoch callback to abandon a training when the node stops.
struct abandoned { };

std::string scope_of(const std::string& vessel)
{
    return vessel.empty() ? std::string("every vessel") : "vessel '" + vessel + "'";
}

} // namespace

struct trainer_node::impl {
    trainer_options opt;
    logstore::model_registry registry;
    dds::node n;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::topic<harbour_msg_ModelUpdate> t_model;
    dds::reader<harbour_msg_RunEvent> r_event;
    dds::writer<harbour_msg_ModelUpdate> w_model;
    dds::read_condition c_event;
    node::presence_link presence;
    trainer_counters counters;

    // The last published model, the one a new one must beat.
    std::shared_ptr<const ann::model> previous;
    std::int64_t previous_version = 0;
    int new_runs = 0; // logged complete since the last training began
    // Runs started while a controller flew one of our models: whose flight they count to.
    std::map<std::pair<std::string, std::uint32_t>, std::int64_t> flown_with;
    // When this process sent each version (DDS source time, ns). A run counts for a version only
    // when its STARTED was written after that: a STARTED from before this trainer joined (the
    // events' durable history, delivered whenever discovery completes) says nothing about the
    // model that flew it.
    std::map<std::int64_t, dds_time_t> offered_at;

    // The worker: one training at a time. `result`/`failure` are handed over under `done_mutex`.
    std::thread worker;
    std::atomic<bool> abandon{false};
    bool training = false;
    std::int64_t training_version = 0;
    std::mutex done_mutex;
    std::optional<retrain_result> result;
    std::optional<std::string> failure;
    bool finished = false;

    explicit impl(trainer_options o)
        : opt(std::move(o))
        , registry(opt.request.db)
        , n(opt.domain, opt.dds_config)
        , t_event(n.pp())
        , t_model(n.pp())
        , r_event(n.pp(), t_event, dds::qos::events())
        , w_model(n.pp(), t_model, dds::qos::latched())
        , c_event(r_event)
        , presence(n, opt.name, protocol::role_bit(protocol::role::trainer), opt.vessel)
    {
        namespace ep = protocol::endpoint;
        presence.add(ep::event_reader, r_event);
        fs::create_directories(opt.out_dir);
        if (auto last = registry.last_published(opt.model_id)) {
            try {
                previous = std::make_shared<const ann::model>(ann::load_model(last->file));
                previous_version = last->version;
            } catch (const std::exception& e) {
                spdlog::warn("last published model '{}' v{} not loadable ({}): the next model "
                             "is published whatever its score",
                    opt.model_id, last->version, e.what());
            }
        }
        n.on_trigger(c_event, [this] { take_events(); });
        n.on_timer([this](dds::node::clock::time_point) { collect(); },
            []() -> std::optional<dds::node::clock::time_point> { return std::nullopt; });
    }

    ~impl()
    {
        abandon = true;
        if (worker.joinable()) {
            worker.join();
        }
        n.close();
    }

    // Who flies a run of `vessel` now: our model's version if the controller has one in force.
    // Who flew a run of `vessel` that started at `started` (source time): our model's version if
    // the controller has it in force and we had sent it before the run started.
    std::optional<std::int64_t> our_model_in_force(
        const std::string& vessel, dds_time_t started) const
    {
        for (const auto& p : presence.peers().peers()) {
            if (p.name == opt.controller && p.has(protocol::role::commander) && p.serves(vessel)
                && p.model_id == opt.model_id && p.model_version > 0) {
                const auto v = static_cast<std::int64_t>(p.model_version);
                const auto sent = offered_at.find(v);
                if (sent == offered_at.end() || started < sent->second) {
                    return std::nullopt;
                }
                return v;
            }
        }
        return std::nullopt;
    }

    void take_events()
    {
        r_event.take_each([&](const harbour_msg_RunEvent& m, const dds_sample_info_t& info) {
            ++counters.events;
            const auto e = node::to_domain(m);
            if (!opt.vessel.empty() && e.vessel != opt.vessel) {
                return;
            }
            const auto key = std::make_pair(e.vessel, e.run_id);
            if (e.kind == protocol::event_kind::started) {
                if (auto v = our_model_in_force(e.vessel, info.source_timestamp)) {
                    flown_with[key] = *v;
                }
                return;
            }
            if (protocol::is_terminal(e.kind)) {
                if (auto it = flown_with.find(key); it != flown_with.end()) {
                    registry.count_flight(
                        opt.model_id, it->second, e.kind == protocol::event_kind::docked);
                    ++counters.flights;
                    spdlog::info("'{}' v{} flew {} run {}: {}", opt.model_id, it->second, e.vessel,
                        e.run_id, protocol::name_of(e.kind));
                    flown_with.erase(it);
                }
                return;
            }
            if (e.kind == protocol::event_kind::logged && e.reason == "complete") {
                ++counters.runs_logged;
                ++new_runs;
            }
        });
        if (opt.every_runs > 0 && new_runs >= opt.every_runs) {
            start_training();
        }
    }

    void start_training()
    {
        if (training) {
            return; // the runs stay counted: the next training starts when this one ends
        }
        if (worker.joinable()) {
            worker.join();
        }
        new_runs = 0;
        training = true;
        training_version = registry.next_version(opt.model_id);
        spdlog::info(
            "training '{}' v{} on the log {}", opt.model_id, training_version, opt.request.db);
        worker = std::thread([this, req = opt.request, prev = previous,
                                 version = training_version] {
            std::optional<retrain_result> r;
            std::optional<std::string> err;
            const int epochs = req.fit.train.epochs;
            try {
                r = retrain(req, prev.get(), [&](int epoch, double loss) {
                    if (abandon) {
                        throw abandoned{};
                    }
                    if (epochs >= 10 && epoch % (epochs / 10) == 0) {
                        spdlog::info("v{}: epoch {}/{}, loss {:.6f}", version, epoch, epochs, loss);
                    }
                });
            } catch (const abandoned&) {
                return; // stopping: nothing of it is kept
            } catch (const std::exception& e) {
                err = e.what();
            }
            {
                std::lock_guard l(done_mutex);
                result = std::move(r);
                failure = std::move(err);
                finished = true;
            }
            n.wake();
        });
    }

    // On the loop thread after a wake: a finished training is recorded, and published if better.
    void collect()
    {
        std::optional<retrain_result> r;
        std::optional<std::string> err;
        {
            std::lock_guard l(done_mutex);
            if (!finished) {
                return;
            }
            finished = false;
            r = std::move(result);
            err = std::move(failure);
            result.reset();
            failure.reset();
        }
        training = false;
        ++counters.trainings;
        if (err || !r) {
            ++counters.failed;
            spdlog::warn("training '{}' v{} failed: {}", opt.model_id, training_version,
                err.value_or("no result"));
        } else {
            keep(std::move(*r));
        }
        if (opt.every_runs > 0 && new_runs >= opt.every_runs) {
            start_training();
        }
    }

    void keep(retrain_result r)
    {
        const std::int64_t v = training_version;
        r.model.provenance["trainer"] = json{{"model_id", opt.model_id}, {"version", v},
            {"previous_version", previous ? json(previous_version) : json(nullptr)},
            {"score", r.score},
            {"previous_score", r.previous_score ? json(*r.previous_score) : json(nullptr)},
            {"published", r.better}};
        const fs::path file = fs::absolute(
            fs::path(opt.out_dir) / (opt.model_id + ".v" + std::to_string(v) + ".json"));
        ann::save_model(r.model, file.string());
        logstore::model_record row;
        row.model_id = opt.model_id;
        row.version = v;
        row.vessel_id = opt.vessel;
        row.created_utc = r.model.provenance.value("created_utc", std::string());
        row.file = file.string();
        row.runs = static_cast<std::int64_t>(r.runs);
        row.samples = r.samples;
        row.train_mse = r.evaluation.train_mse;
        row.test_mse = r.evaluation.test_mse;
        row.score = r.score;
        row.previous_score = r.previous_score;
        row.published = r.better;
        row.metrics_json = r.model.metrics.dump();
        row.data_json = r.model.provenance.value("data", json()).dump();
        registry.add(row);
        const std::string against = r.previous_score
            ? fmt::format("v{} {:.5f}", previous_version, *r.previous_score)
            : std::string("no earlier model");
        if (!r.better) {
            ++counters.kept;
            spdlog::info("'{}' v{}: {} runs, {} samples, score {:.5f} against {}: kept {}, not "
                         "published",
                opt.model_id, v, r.runs, r.samples, r.score, against, file.string());
            return;
        }
        previous = std::make_shared<const ann::model>(std::move(r.model));
        previous_version = v;
        publish(*previous, v);
        ++counters.published;
        presence.set_model(opt.model_id, static_cast<std::uint32_t>(v));
        spdlog::info("'{}' v{}: {} runs, {} samples, score {:.5f} against {}: published for {} "
                     "({})",
            opt.model_id, v, r.runs, r.samples, r.score, against, scope_of(opt.vessel),
            file.string());
    }

    void publish(const ann::model& m, std::int64_t version)
    {
        const std::string text = ann::to_text(m);
        harbour_msg_ModelUpdate msg{};
        dds::set_string(msg.vessel_id, opt.vessel);
        dds::set_string(msg.model_id, opt.model_id);
        msg.version = static_cast<std::uint32_t>(version);
        msg.train_mse = m.metrics.value("train_mse", std::numeric_limits<double>::quiet_NaN());
        msg.test_mse = m.metrics.value("test_mse", std::numeric_limits<double>::quiet_NaN());
        msg.model_json = const_cast<char*>(text.c_str()); // not owned: written before it goes
        offered_at.try_emplace(version, dds_time());
        w_model.write(msg);
    }
};

trainer_node::trainer_node(trainer_options options)
{
    if (options.model_id.empty() || options.model_id.size() > 63) {
        throw common::input_error("--model-id: 1..63 characters");
    }
    impl_ = std::make_unique<impl>(std::move(options));
}

trainer_node::~trainer_node() = default;

void trainer_node::run()
{
    auto& m = *impl_;
    spdlog::info("trainer '{}' on domain {}: model '{}' for {}, {} log {}, models in {}",
        m.opt.name, m.opt.domain, m.opt.model_id, scope_of(m.opt.vessel),
        m.opt.every_runs > 0 ? "retrains after every " + std::to_string(m.opt.every_runs)
                + " runs logged complete in"
                             : std::string("trains on"),
        m.opt.request.db, m.opt.out_dir);
    m.presence.start();
    {
        auto lock = m.n.lock();
        if (m.previous) {
            // For controllers that start after us: the model they should fly (one that has it
            // already ignores the same id and version).
            m.publish(*m.previous, m.previous_version);
            m.presence.set_model(m.opt.model_id, static_cast<std::uint32_t>(m.previous_version));
            spdlog::info(
                "offering '{}' v{} again (the last published)", m.opt.model_id, m.previous_version);
        }
        if (m.opt.train_at_start) {
            m.start_training();
        }
    }
    m.n.run();
    spdlog::info("{}", summary());
}

void trainer_node::stop()
{
    impl_->n.stop();
}

const dds::guard_condition& trainer_node::wake_guard() const
{
    return impl_->n.wake_guard();
}

trainer_counters trainer_node::counters() const
{
    auto lock = impl_->n.lock();
    return impl_->counters;
}

std::string trainer_node::summary() const
{
    const auto c = counters();
    return fmt::format("trainer summary: events {}, runs logged complete {}; trainings {} "
                       "(failed {}), published {}, kept {}; flights counted {}",
        c.events, c.runs_logged, c.trainings, c.failed, c.published, c.kept, c.flights);
}

} // namespace harbour::trainer
