#pragma once
// Typed topic, writer and reader over the generated C types of idl/. A type T is usable once
// topic_traits<T> is specialised (messages.hpp does it for every harbour_msg type): it names the
// descriptor, the topic name, and whether T is "plain" (no pointers inside, so a shallow copy is a
// full copy and reader::take can hand out values).

#include "harbour/dds/entity.hpp"
#include "harbour/dds/qos.hpp"

#include <dds/dds.h>

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

namespace harbour::dds {

// Specialise with: static const dds_topic_descriptor_t* descriptor(); static constexpr const
// char* name; static constexpr bool plain.
template <class T> struct topic_traits;

namespace detail {
// Blocks until the entity's matched count (publication-matched for a writer, subscription-matched
// for a reader) reaches n, or the timeout passes. Uses a private waitset; no polling.
bool wait_for_match(
    dds_entity_t ent, bool is_writer, std::uint32_t n, std::chrono::nanoseconds timeout);
// Participant GUIDs of the matched remote (or local) endpoints, one per endpoint.
std::vector<dds_guid_t> matched_participants(dds_entity_t ent, bool is_writer);

// The listener callbacks owned by a reader; Cyclone's listener argument points at it.
struct callback_slot {
    std::function<void()> fn; // data available
    std::function<void(const dds_liveliness_changed_status_t&)> on_liveliness;
    std::mutex mutex;
    std::exception_ptr error;
    void rethrow()
    {
        std::lock_guard lock(mutex);
        if (error) {
            std::rethrow_exception(error);
        }
    }
};
// Installs a listener calling slot->fn on DATA_AVAILABLE and slot->on_liveliness on
// LIVELINESS_CHANGED, for those that are set (exceptions caught into slot->error).
void set_listeners(dds_entity_t reader, callback_slot* slot);
} // namespace detail

// Whether two GUIDs are the same.
inline bool same_guid(const dds_guid_t& a, const dds_guid_t& b)
{
    for (std::size_t i = 0; i < sizeof a.v; ++i) {
        if (a.v[i] != b.v[i]) {
            return false;
        }
    }
    return true;
}

namespace detail {
// A reader or writer just made on `topic`: unchanged when it is one, else a dds::error that names
// the topic (and, refused by DDS-Security, the rights that refused it).
inline dds_entity_t checked_on_topic(dds_entity_t e, const char* call, dds_entity_t topic)
{
    if (e < 0) {
        char name[128] = "?";
        dds_get_name(topic, name, sizeof name);
        throw error(call, e,
            std::string("topic ") + name
                + (e == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY
                        ? ", not in the rights of the DDS-Security role this process joined as"
                        : ""));
    }
    return e;
}
} // namespace detail

template <class T> class topic : public entity {
public:
    // `name` defaults to the harbour topic name; tests may pass a unique one. Throws dds::error.
    explicit topic(const participant& pp, const char* name = topic_traits<T>::name)
        : entity(
            dds_create_topic(pp.handle(), topic_traits<T>::descriptor(), name, nullptr, nullptr),
            "dds_create_topic")
    {
    }
};

template <class T> class writer : public entity {
public:
    writer(const participant& pp, const topic<T>& t, const qos_profile& q)
        : entity(
            detail::checked_on_topic(dds_create_writer(pp.handle(), t.handle(), q.get(), nullptr),
                "dds_create_writer", t.handle()),
            "dds_create_writer")
    {
    }

    // Throws dds::error (e.g. DDS_RETCODE_TIMEOUT when a reliable history stayed full).
    void write(const T& sample) const { check(dds_write(handle(), &sample), "dds_write"); }
    // Writes unless the writer's history is too full of unacknowledged data and its QoS does
    // not allow blocking long enough (state_stream_nonblocking): then returns false and nothing
    // was written. Throws dds::error on any other failure.
    bool try_write(const T& sample) const
    {
        const dds_return_t rc = dds_write(handle(), &sample);
        if (rc == DDS_RETCODE_TIMEOUT) {
            return false;
        }
        check(rc, "dds_write");
        return true;
    }
    // Marks the instance (key fields of `key`) disposed for every reader.
    void dispose(const T& key) const { check(dds_dispose(handle(), &key), "dds_dispose"); }

    dds_publication_matched_status_t publication_matched() const
    {
        dds_publication_matched_status_t st{};
        check(dds_get_publication_matched_status(handle(), &st),
            "dds_get_publication_matched_status");
        return st;
    }
    // True once at least n readers are matched; false on timeout. Adds PUBLICATION_MATCHED to
    // this writer's status mask while it waits, and puts the mask back.
    bool wait_for_readers(std::uint32_t n, std::chrono::nanoseconds timeout) const
    {
        return detail::wait_for_match(handle(), true, n, timeout);
    }
    // The participants of the readers matched now (one entry per reader): lets a node check
    // that one process has both endpoints it needs (e.g. a commander's state reader and
    // command writer) before it starts a lockstep exchange.
    std::vector<dds_guid_t> matched_reader_participants() const
    {
        return detail::matched_participants(handle(), true);
    }
    // Blocks until every matched reliable reader acknowledged everything written.
    void wait_for_acks(std::chrono::nanoseconds timeout) const
    {
        check(dds_wait_for_acks(handle(), static_cast<dds_duration_t>(timeout.count())),
            "dds_wait_for_acks");
    }
};

template <class T> class reader : public entity {
public:
    reader(const participant& pp, const topic<T>& t, const qos_profile& q)
        : entity(
            detail::checked_on_topic(dds_create_reader(pp.handle(), t.handle(), q.get(), nullptr),
                "dds_create_reader", t.handle()),
            "dds_create_reader")
    {
    }
    reader(reader&&) noexcept = default;
    reader& operator=(reader&&) noexcept = default;
    // Deletes the reader first: Cyclone waits for a running data-available callback, so the
    // callback is never destroyed under its feet.
    ~reader() { reset(); }

    // Calls fn on Cyclone's receive thread whenever data arrives: the low-latency path (no
    // thread hop to a waitset's thread, as ddsperf's default listener mode). fn should take()
    // what arrived, may write to writers, and must lock whatever it shares with other threads.
    // An exception escaping fn is caught (never thrown through Cyclone's C code) and kept for
    // rethrow_callback_error(). Replaces an earlier callback. Throws dds::error.
    void on_data_available(std::function<void()> fn)
    {
        auto slot = next_slot();
        slot->fn = std::move(fn);
        install(std::move(slot));
    }
    // Calls fn on Cyclone's thread at every change of the matched writers' liveliness, one
    // writer at a time (status.last_publication_handle names it): a waitset on the status would
    // only see the sum of several changes. Same rules as on_data_available.
    void on_liveliness_changed(std::function<void(const dds_liveliness_changed_status_t&)> fn)
    {
        auto slot = next_slot();
        slot->on_liveliness = std::move(fn);
        install(std::move(slot));
    }
    // Rethrows the first exception a data-available callback let escape, if any.
    void rethrow_callback_error() const
    {
        if (callback_) {
            callback_->rethrow();
        }
    }

    // Takes everything available and calls fn(const T&, const dds_sample_info_t&) for each sample
    // with valid data (disposals and unregistrations carry none and are skipped). The samples are
    // loaned from Cyclone: fn must copy what it keeps. Returns the number passed to fn.
    // Exceptions from fn propagate after the loan is returned.
    template <class F> std::size_t take_each(F&& fn) const
    {
        constexpr std::size_t batch = 64;
        std::size_t delivered = 0;
        for (;;) {
            std::array<void*, batch> buf{};
            std::array<dds_sample_info_t, batch> info;
            const dds_return_t n
                = check(dds_take(handle(), buf.data(), info.data(), batch, batch), "dds_take");
            if (n == 0) {
                return delivered;
            }
            loan_guard guard{handle(), buf.data(), n};
            for (dds_return_t i = 0; i < n; ++i) {
                if (info[static_cast<std::size_t>(i)].valid_data) {
                    fn(*static_cast<const T*>(buf[static_cast<std::size_t>(i)]),
                        info[static_cast<std::size_t>(i)]);
                    ++delivered;
                }
            }
            if (static_cast<std::size_t>(n) < batch) {
                return delivered;
            }
        }
    }

    // As take_each, but fn also sees the samples without data, which carry only the key fields
    // and an instance state change (info.valid_data false): a writer that was disposed, lost
    // its liveliness or went away (DDS_IST_NOT_ALIVE_NO_WRITERS). Returns the number of samples.
    template <class F> std::size_t take_each_with_invalid(F&& fn) const
    {
        constexpr std::size_t batch = 64;
        std::size_t delivered = 0;
        for (;;) {
            std::array<void*, batch> buf{};
            std::array<dds_sample_info_t, batch> info;
            const dds_return_t n
                = check(dds_take(handle(), buf.data(), info.data(), batch, batch), "dds_take");
            if (n == 0) {
                return delivered;
            }
            loan_guard guard{handle(), buf.data(), n};
            for (dds_return_t i = 0; i < n; ++i) {
                fn(*static_cast<const T*>(buf[static_cast<std::size_t>(i)]),
                    info[static_cast<std::size_t>(i)]);
                ++delivered;
            }
            if (static_cast<std::size_t>(n) < batch) {
                return delivered;
            }
        }
    }

    // Appends every available valid sample to `out`; returns how many. Only for plain types
    // (no pointers inside); use take_each for the others.
    std::size_t take(std::vector<T>& out) const
    {
        static_assert(topic_traits<T>::plain,
            "reader::take copies samples shallowly; use take_each for this type");
        return take_each([&out](const T& s, const dds_sample_info_t&) { out.push_back(s); });
    }

    // Liveliness of the matched writers; reading it resets the LIVELINESS_CHANGED trigger.
    dds_liveliness_changed_status_t liveliness_changed() const
    {
        dds_liveliness_changed_status_t st{};
        check(
            dds_get_liveliness_changed_status(handle(), &st), "dds_get_liveliness_changed_status");
        return st;
    }
    dds_subscription_matched_status_t subscription_matched() const
    {
        dds_subscription_matched_status_t st{};
        check(dds_get_subscription_matched_status(handle(), &st),
            "dds_get_subscription_matched_status");
        return st;
    }
    // The participants of the writers matched now (one entry per writer).
    std::vector<dds_guid_t> matched_writer_participants() const
    {
        return detail::matched_participants(handle(), false);
    }
    // True once at least n writers are matched; false on timeout. Adds SUBSCRIPTION_MATCHED to
    // this reader's status mask while it waits, and puts the mask back.
    bool wait_for_writers(std::uint32_t n, std::chrono::nanoseconds timeout) const
    {
        return detail::wait_for_match(handle(), false, n, timeout);
    }

private:
    std::unique_ptr<detail::callback_slot> next_slot() const
    {
        auto slot = std::make_unique<detail::callback_slot>();
        if (callback_) {
            slot->fn = callback_->fn;
            slot->on_liveliness = callback_->on_liveliness;
        }
        return slot;
    }
    void install(std::unique_ptr<detail::callback_slot> slot)
    {
        detail::set_listeners(handle(), slot.get());
        callback_ = std::move(slot);
    }
    std::unique_ptr<detail::callback_slot> callback_;
    struct loan_guard {
        dds_entity_t rd;
        void** buf;
        dds_return_t n;
        ~loan_guard() { (void)dds_return_loan(rd, buf, n); }
    };
};

} // namespace harbour::dds
