#include "harbour/dds/node.hpp"

#include "harbour/dds/signals.hpp"

#include <algorithm>

namespace harbour::dds {

namespace {
constexpr dds_attach_t guard_token = 0;
// While the outbox holds samples the loop comes back to it at least this often.
constexpr std::chrono::milliseconds drain_period{20};
} // namespace

participant node::make_participant(
    dds_domainid_t domain, const std::string& config, std::optional<class domain>& keep)
{
    if (!config.empty()) {
        keep.emplace(domain, config);
    }
    return participant(domain);
}

node::node(dds_domainid_t domain, const std::string& config)
    : pp_(make_participant(domain, config, domain_))
    , guard_(pp_)
    , ws_(pp_)
{
    ws_.attach(guard_, guard_token);
}

node::~node()
{
    // Deleting the participant deletes every reader and writer made on it, and Cyclone waits for
    // a receive-thread handler that is running: none can run while the members go away.
    pp_.reset();
}

node::watched& node::watch(dds_entity_t e)
{
    for (auto& w : watched_) {
        if (w.entity == e) {
            return w;
        }
    }
    const auto token = static_cast<dds_attach_t>(watched_.size() + 1);
    watched_.push_back(watched{e, token, {}, true, std::nullopt, 0});
    ws_.attach(e, token);
    return watched_.back();
}

void node::on_trigger(const entity& condition, std::function<void()> fn)
{
    watch(condition.handle()).handlers.push_back(std::move(fn));
}

void node::on_status(dds_entity_t e, std::uint32_t mask, std::function<void()> fn)
{
    // Only the statuses asked for here: an entity's default mask has them all, and a reader
    // whose DATA_AVAILABLE status triggered the waitset would wake the loop at every sample.
    watched& w = watch(e);
    w.status_mask |= mask;
    check(dds_set_status_mask(e, w.status_mask), "dds_set_status_mask");
    w.handlers.push_back(std::move(fn));
}

void node::on_timer(std::function<void(clock::time_point)> fire,
    std::function<std::optional<clock::time_point>()> next)
{
    timers_.push_back(timer{std::move(fire), std::move(next)});
}

void node::pause(const entity& condition, clock::time_point until)
{
    for (auto& w : watched_) {
        if (w.entity == condition.handle()) {
            if (w.attached) {
                ws_.detach(w.entity);
                w.attached = false;
            }
            w.resume_at = until;
        }
    }
}

void node::resume_paused(clock::time_point now)
{
    for (auto& w : watched_) {
        if (!w.attached && w.resume_at && now >= *w.resume_at) {
            ws_.attach(w.entity, w.token);
            w.attached = true;
            w.resume_at.reset();
        }
    }
}

std::optional<node::clock::time_point> node::next_deadline() const
{
    std::optional<clock::time_point> next;
    const auto earliest = [&](clock::time_point t) { next = next ? std::min(*next, t) : t; };
    for (const auto& t : timers_) {
        if (const auto d = t.next()) {
            earliest(*d);
        }
    }
    for (const auto& w : watched_) {
        if (w.resume_at) {
            earliest(*w.resume_at);
        }
    }
    if (!out_.empty()) {
        earliest(clock::now() + drain_period);
    }
    return next;
}

void node::stop()
{
    stop_requested_.store(true);
    guard_.trigger();
}

bool node::run_until(const std::function<bool()>& done, std::optional<clock::time_point> deadline)
{
    std::unique_lock lk(mutex_);
    const auto rethrow = [&] {
        if (error_) {
            auto e = error_;
            error_ = nullptr;
            std::rethrow_exception(e);
        }
    };
    for (;;) {
        rethrow();
        const auto now = clock::now();
        resume_paused(now);
        for (auto& t : timers_) {
            t.fire(now);
        }
        if (!out_.empty()) {
            out_.drain(lk);
        }
        rethrow();
        if (done && done()) {
            return true;
        }
        if (stop_requested_.load() || shutdown_signals::requested()) {
            return false;
        }
        auto next = next_deadline();
        if (deadline) {
            if (clock::now() >= *deadline) {
                return false;
            }
            next = next ? std::min(*next, *deadline) : *deadline;
        }
        const auto timeout = next
            ? std::max(std::chrono::nanoseconds(0),
                std::chrono::duration_cast<std::chrono::nanoseconds>(*next - clock::now()))
            : forever;
        lk.unlock();
        // Valid until the next wait; no handler waits on this waitset.
        const auto woke = ws_.wait(timeout);
        lk.lock();
        for (const dds_attach_t t : woke) {
            if (t == guard_token) {
                (void)guard_.take();
                continue;
            }
            const auto i = static_cast<std::size_t>(t - 1);
            if (i < watched_.size()) {
                for (auto& h : watched_[i].handlers) {
                    h();
                }
            }
        }
    }
}

} // namespace harbour::dds
