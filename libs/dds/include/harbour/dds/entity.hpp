#pragma once
// Move-only owners of Cyclone entity handles. The destructor deletes the entity (and, as Cyclone
// does, all its children) and never throws; deleting a child after its parent is harmless.

#include "harbour/dds/error.hpp"

#include <dds/dds.h>

#include <string>

namespace harbour::dds {

class entity {
public:
    entity() = default;
    // Takes ownership of a handle returned by a dds_create_* call; throws dds::error naming
    // `call` if the handle is a negative error code.
    entity(dds_entity_t handle, const char* call)
        : handle_(check(handle, call))
    {
    }
    entity(const entity&) = delete;
    entity& operator=(const entity&) = delete;
    entity(entity&& o) noexcept
        : handle_(o.handle_)
    {
        o.handle_ = 0;
    }
    entity& operator=(entity&& o) noexcept
    {
        if (this != &o) {
            reset();
            handle_ = o.handle_;
            o.handle_ = 0;
        }
        return *this;
    }
    ~entity() { reset(); }

    dds_entity_t handle() const { return handle_; }
    explicit operator bool() const { return handle_ > 0; }

    // Deletes the entity now (idempotent).
    void reset() noexcept
    {
        if (handle_ > 0) {
            // The only failures are "already deleted" (its parent went first) or bad handle;
            // neither can be acted on in a destructor.
            (void)dds_delete(handle_);
        }
        handle_ = 0;
    }

    // Which statuses (DDS_*_STATUS bits) make this entity trigger a waitset it is attached to.
    void set_status_mask(uint32_t mask) const
    {
        check(dds_set_status_mask(handle_, mask), "dds_set_status_mask");
    }

private:
    dds_entity_t handle_ = 0;
};

class qos_profile;

// A domain with an explicit configuration (Cyclone's dds_create_domain): for a program that must
// not depend on CYCLONEDDS_URI — the CLI pins its own participant to the loopback config this
// way instead of changing its environment. `config` is what CYCLONEDDS_URI would hold (an XML
// fragment or "file://…", comma-separated). Create it before any participant of the domain;
// deleting it deletes them. Throws dds::error (e.g. the domain exists already in this process).
class domain : public entity {
public:
    domain(dds_domainid_t id, const std::string& config);
};

// A domain participant. The Cyclone configuration (network interface, peers) comes from the
// CYCLONEDDS_URI environment variable, as for every Cyclone program; harbour's tests and
// launchers point it at deploy/dds/cyclonedds-loopback.xml. Throws dds::error.
class participant : public entity {
public:
    explicit participant(dds_domainid_t domain = DDS_DOMAIN_DEFAULT);
    participant(dds_domainid_t domain, const qos_profile& qos);
    dds_domainid_t domain() const { return domain_; }

private:
    dds_domainid_t domain_;
};

} // namespace harbour::dds
