#include "harbour/controller/model_updates.hpp"

#include "harbour/common/error.hpp"

#include <spdlog/spdlog.h>

namespace harbour::controller {

namespace {

// Whom a model of vessel id `vessel` answers, for messages.
std::string whose(std::string_view vessel)
{
    return vessel.empty() ? std::string("every vessel without a model of its own")
                          : fmt::format("'{}'", vessel);
}

} // namespace

model_loader::model_loader(ann_policy& policy)
    : policy_(policy)
    , worker_([this] { work(); })
{
}

model_loader::~model_loader()
{
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
        jobs_.clear();
    }
    cv_.notify_all();
    worker_.join();
}

void model_loader::submit(
    std::string json_text, std::string model_id, std::uint32_t version, std::string vessel)
{
    {
        std::lock_guard lock(mutex_);
        jobs_.push_back(job{std::move(json_text), std::move(model_id), std::move(vessel), version});
    }
    cv_.notify_all();
}

bool model_loader::wait_idle(std::chrono::milliseconds timeout)
{
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [this] { return jobs_.empty() && !busy_; });
}

void model_loader::work()
{
    std::unique_lock lock(mutex_);
    for (;;) {
        cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
        if (stop_) {
            return;
        }
        job j = std::move(jobs_.front());
        jobs_.pop_front();
        busy_ = true;
        lock.unlock();
        // Parsing and validation take milliseconds for the paper's network and longer for big
        // ones: here, never on the thread that answers ShipStates.
        const auto t0 = std::chrono::steady_clock::now();
        try {
            auto m = parse_update(j.text, j.id, j.version);
            const double ms
                = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                      .count();
            spdlog::info(
                "ModelUpdate '{}' v{} accepted ({} bytes parsed and checked in {:.1f} ms): "
                "{}; in force from the next step of {}",
                j.id, j.version, j.text.size(), ms, m->describe(), whose(j.vessel));
            // Counted first: whoever the offer wakes sees it accepted.
            ++counters_.accepted;
            policy_.offer(j.vessel, std::move(m));
        } catch (const std::exception& e) {
            ++counters_.rejected;
            const auto keep = policy_.model_for(j.vessel);
            spdlog::error("ModelUpdate '{}' v{} rejected, keeping {} for {}: {}", j.id, j.version,
                keep ? keep->describe() : std::string("no model"), whose(j.vessel), e.what());
        }
        lock.lock();
        busy_ = false;
        cv_.notify_all();
    }
}

model_updates::model_updates(const dds::participant& pp, std::string vessel, ann_policy& policy)
    : vessel_(std::move(vessel))
    , policy_(policy)
    , topic_(pp)
    , reader_(pp, topic_, dds::qos::latched())
    , condition_(reader_)
    , loader_(policy)
{
    auto remember = [&](const std::string& id) {
        if (const auto m = policy_.newest(id)) {
            known_[id] = known_model{m->id, m->version};
        }
    };
    remember({});
    for (const auto& id : policy_.vessels_with_models()) {
        remember(id);
    }
}

void model_updates::on_trigger()
{
    reader_.take_each([&](const harbour_msg_ModelUpdate& u, const dds_sample_info_t&) {
        ++counters_.received;
        const std::string vessel(dds::get_string(u.vessel_id));
        const std::string id(dds::get_string(u.model_id));
        if (!vessel_.empty() && !vessel.empty() && vessel != vessel_) {
            ++counters_.other_vessel;
            return;
        }
        const auto it = known_.find(vessel);
        if (it != known_.end() && id == it->second.id && u.version <= it->second.version) {
            ++counters_.not_newer;
            spdlog::info("ModelUpdate '{}' v{} for {} ignored: v{} is already known", id, u.version,
                whose(vessel), it->second.version);
            return;
        }
        known_[vessel] = known_model{id, u.version};
        spdlog::info("ModelUpdate '{}' v{} for {} received (train mse {:.4g}, test mse {:.4g}); "
                     "checking it",
            id, u.version, whose(vessel), u.train_mse, u.test_mse);
        loader_.submit(u.model_json != nullptr ? std::string(u.model_json) : std::string(), id,
            u.version, vessel);
    });
}

std::string model_updates::summary() const
{
    return fmt::format("model updates received {} (other vessel {}, not newer {}, accepted {}, "
                       "rejected {})",
        counters_.received.load(), counters_.other_vessel.load(), counters_.not_newer.load(),
        loader_.counters().accepted.load(), loader_.counters().rejected.load());
}

} // namespace harbour::controller
