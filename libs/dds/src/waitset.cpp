#include "harbour/dds/waitset.hpp"

#include "harbour/dds/topic.hpp"

#include <algorithm>
#include <new>

namespace harbour::dds {

dds_duration_t to_duration(std::chrono::nanoseconds d)
{
    if (d.count() >= DDS_INFINITY) {
        return DDS_INFINITY;
    }
    return std::max<dds_duration_t>(0, static_cast<dds_duration_t>(d.count()));
}

read_condition::read_condition(const entity& reader, std::uint32_t mask)
    : entity(dds_create_readcondition(reader.handle(), mask), "dds_create_readcondition")
{
}

guard_condition::guard_condition(const participant& pp)
    : entity(dds_create_guardcondition(pp.handle()), "dds_create_guardcondition")
{
}

void guard_condition::trigger() const
{
    check(dds_set_guardcondition(handle(), true), "dds_set_guardcondition");
}

void guard_condition::reset() const
{
    check(dds_set_guardcondition(handle(), false), "dds_set_guardcondition");
}

bool guard_condition::triggered() const
{
    bool t = false;
    check(dds_read_guardcondition(handle(), &t), "dds_read_guardcondition");
    return t;
}

bool guard_condition::take() const
{
    bool t = false;
    check(dds_take_guardcondition(handle(), &t), "dds_take_guardcondition");
    return t;
}

waitset::waitset(const participant& pp)
    : entity(dds_create_waitset(pp.handle()), "dds_create_waitset")
{
}

void waitset::attach(dds_entity_t e, dds_attach_t token)
{
    check(dds_waitset_attach(handle(), e, token), "dds_waitset_attach");
    triggered_.resize(triggered_.size() + 1);
}

void waitset::detach(dds_entity_t e)
{
    check(dds_waitset_detach(handle(), e), "dds_waitset_detach");
    if (!triggered_.empty()) {
        triggered_.pop_back();
    }
}

std::span<const dds_attach_t> waitset::wait(std::chrono::nanoseconds timeout)
{
    const dds_return_t n = check(
        dds_waitset_wait(handle(), triggered_.data(), triggered_.size(), to_duration(timeout)),
        "dds_waitset_wait");
    return {triggered_.data(), std::min(static_cast<std::size_t>(n), triggered_.size())};
}

std::span<const dds_attach_t> waitset::wait_until(dds_time_t deadline)
{
    const dds_return_t n
        = check(dds_waitset_wait_until(handle(), triggered_.data(), triggered_.size(), deadline),
            "dds_waitset_wait_until");
    return {triggered_.data(), std::min(static_cast<std::size_t>(n), triggered_.size())};
}

namespace detail {

bool wait_for_match(
    dds_entity_t ent, bool is_writer, std::uint32_t n, std::chrono::nanoseconds timeout)
{
    const auto count = [&]() -> std::uint32_t {
        if (is_writer) {
            dds_publication_matched_status_t st{};
            check(
                dds_get_publication_matched_status(ent, &st), "dds_get_publication_matched_status");
            return st.current_count;
        }
        dds_subscription_matched_status_t st{};
        check(dds_get_subscription_matched_status(ent, &st), "dds_get_subscription_matched_status");
        return st.current_count;
    };
    const dds_time_t deadline
        = timeout.count() >= DDS_INFINITY ? DDS_NEVER : dds_time() + to_duration(timeout);
    const dds_entity_t pp = check(dds_get_participant(ent), "dds_get_participant");
    entity ws(dds_create_waitset(pp), "dds_create_waitset");
    // The caller's status mask (a node may watch other statuses of this entity) is put back
    // whatever way this returns.
    uint32_t old_mask = 0;
    check(dds_get_status_mask(ent, &old_mask), "dds_get_status_mask");
    const uint32_t matched
        = is_writer ? DDS_PUBLICATION_MATCHED_STATUS : DDS_SUBSCRIPTION_MATCHED_STATUS;
    check(dds_set_status_mask(ent, old_mask | matched), "dds_set_status_mask");
    struct restore {
        dds_entity_t ws, ent;
        uint32_t mask;
        ~restore()
        {
            (void)dds_waitset_detach(ws, ent);
            (void)dds_set_status_mask(ent, mask);
        }
    };
    check(dds_waitset_attach(ws.handle(), ent, 0), "dds_waitset_attach");
    const restore put_back{ws.handle(), ent, old_mask};
    for (;;) {
        // Reading the status resets its trigger, so the next wait blocks until it changes.
        if (count() >= n) {
            return true;
        }
        dds_attach_t token = 0;
        const dds_return_t rc = check(
            dds_waitset_wait_until(ws.handle(), &token, 1, deadline), "dds_waitset_wait_until");
        if (rc == 0 && dds_time() >= deadline) {
            return count() >= n;
        }
    }
}

namespace {
template <class F> void guarded(callback_slot* slot, F&& f)
{
    try {
        f();
    } catch (...) {
        // Never let an exception unwind through Cyclone's C code.
        std::lock_guard lock(slot->mutex);
        if (!slot->error) {
            slot->error = std::current_exception();
        }
    }
}

extern "C" void data_available_trampoline(dds_entity_t, void* arg)
{
    auto* slot = static_cast<callback_slot*>(arg);
    if (slot->fn) {
        guarded(slot, [&] { slot->fn(); });
    }
}

extern "C" void liveliness_trampoline(
    dds_entity_t, const dds_liveliness_changed_status_t status, void* arg)
{
    auto* slot = static_cast<callback_slot*>(arg);
    if (slot->on_liveliness) {
        guarded(slot, [&] { slot->on_liveliness(status); });
    }
}
} // namespace

void set_listeners(dds_entity_t reader, callback_slot* slot)
{
    dds_listener_t* l = dds_create_listener(slot);
    if (l == nullptr) {
        throw std::bad_alloc();
    }
    if (slot->fn) {
        dds_lset_data_available(l, data_available_trampoline);
    }
    if (slot->on_liveliness) {
        dds_lset_liveliness_changed(l, liveliness_trampoline);
    }
    const dds_return_t rc = dds_set_listener(reader, l);
    dds_delete_listener(l);
    check(rc, "dds_set_listener");
}

std::vector<dds_guid_t> matched_participants(dds_entity_t ent, bool is_writer)
{
    std::vector<dds_instance_handle_t> handles(8);
    for (;;) {
        const dds_return_t n = is_writer
            ? check(dds_get_matched_subscriptions(ent, handles.data(), handles.size()),
                "dds_get_matched_subscriptions")
            : check(dds_get_matched_publications(ent, handles.data(), handles.size()),
                "dds_get_matched_publications");
        // n is the total number matched, which may exceed the room given.
        if (static_cast<std::size_t>(n) <= handles.size()) {
            handles.resize(static_cast<std::size_t>(n));
            break;
        }
        handles.resize(static_cast<std::size_t>(n));
    }
    std::vector<dds_guid_t> out;
    out.reserve(handles.size());
    for (dds_instance_handle_t ih : handles) {
        dds_builtintopic_endpoint_t* ep = is_writer ? dds_get_matched_subscription_data(ent, ih)
                                                    : dds_get_matched_publication_data(ent, ih);
        if (ep == nullptr) {
            continue; // unmatched meanwhile
        }
        out.push_back(ep->participant_key);
        dds_builtintopic_free_endpoint(ep);
    }
    return out;
}

} // namespace detail

} // namespace harbour::dds
