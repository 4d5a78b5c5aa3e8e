#include "harbour/dds/qos.hpp"

#include "harbour/dds/error.hpp"

#include <new>

namespace harbour::dds {

namespace {
dds_duration_t to_dds(std::chrono::nanoseconds d)
{
    return static_cast<dds_duration_t>(d.count());
}

dds_qos_t* make()
{
    dds_qos_t* q = dds_create_qos();
    if (q == nullptr) {
        throw std::bad_alloc();
    }
    return q;
}
} // namespace

qos_profile::qos_profile()
    : q_(make())
{
}

qos_profile::qos_profile(const qos_profile& o)
    : q_(make())
{
    if (o.q_ != nullptr) {
        check(dds_copy_qos(q_, o.q_), "dds_copy_qos");
    }
}

qos_profile& qos_profile::operator=(const qos_profile& o)
{
    if (this != &o) {
        qos_profile copy(o);
        *this = std::move(copy);
    }
    return *this;
}

qos_profile& qos_profile::operator=(qos_profile&& o) noexcept
{
    if (this != &o) {
        if (q_ != nullptr) {
            dds_delete_qos(q_);
        }
        q_ = o.q_;
        o.q_ = nullptr;
    }
    return *this;
}

qos_profile::~qos_profile()
{
    if (q_ != nullptr) {
        dds_delete_qos(q_);
    }
}

qos_profile& qos_profile::reliable(std::chrono::nanoseconds max_blocking)
{
    dds_qset_reliability(q_, DDS_RELIABILITY_RELIABLE, to_dds(max_blocking));
    return *this;
}

qos_profile& qos_profile::best_effort()
{
    dds_qset_reliability(q_, DDS_RELIABILITY_BEST_EFFORT, 0);
    return *this;
}

qos_profile& qos_profile::keep_all()
{
    dds_qset_history(q_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    return *this;
}

qos_profile& qos_profile::keep_last(std::int32_t depth)
{
    dds_qset_history(q_, DDS_HISTORY_KEEP_LAST, depth);
    return *this;
}

qos_profile& qos_profile::volatile_durability()
{
    dds_qset_durability(q_, DDS_DURABILITY_VOLATILE);
    return *this;
}

qos_profile& qos_profile::transient_local(std::int32_t depth_per_instance)
{
    dds_qset_durability(q_, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_durability_service(q_, 0, DDS_HISTORY_KEEP_LAST, depth_per_instance,
        DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
    return *this;
}

qos_profile& qos_profile::liveliness_automatic(std::chrono::nanoseconds lease)
{
    dds_qset_liveliness(q_, DDS_LIVELINESS_AUTOMATIC, to_dds(lease));
    return *this;
}

qos_profile& qos_profile::by_source_timestamp()
{
    dds_qset_destination_order(q_, DDS_DESTINATIONORDER_BY_SOURCE_TIMESTAMP);
    return *this;
}

namespace qos {

qos_profile state_stream()
{
    qos_profile q;
    q.reliable().keep_all().volatile_durability().liveliness_automatic(liveliness_lease);
    return q;
}

qos_profile state_stream_nonblocking()
{
    qos_profile q = state_stream();
    q.reliable(std::chrono::nanoseconds(0));
    return q;
}

qos_profile latched()
{
    qos_profile q;
    q.reliable().keep_last(1).transient_local(1);
    return q;
}

qos_profile latched_record()
{
    qos_profile q;
    q.reliable().keep_all().transient_local(1);
    return q;
}

qos_profile events()
{
    qos_profile q;
    q.reliable().keep_all().transient_local(event_history_depth);
    return q;
}

qos_profile events_nonblocking()
{
    qos_profile q = events();
    q.reliable(std::chrono::nanoseconds(0));
    return q;
}

qos_profile presence()
{
    qos_profile q;
    q.reliable().keep_last(1).transient_local(1).liveliness_automatic(liveliness_lease);
    return q;
}

qos_profile monitor(std::int32_t depth)
{
    qos_profile q;
    q.best_effort().keep_last(depth).volatile_durability().liveliness_automatic(liveliness_lease);
    return q;
}

} // namespace qos

} // namespace harbour::dds
