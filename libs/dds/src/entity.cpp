#include "harbour/dds/entity.hpp"

#include "harbour/dds/qos.hpp"

namespace harbour::dds {

domain::domain(dds_domainid_t id, const std::string& config)
    : entity(dds_create_domain(id, config.c_str()), "dds_create_domain")
{
}

participant::participant(dds_domainid_t domain)
    : entity(dds_create_participant(domain, nullptr, nullptr), "dds_create_participant")
    , domain_(domain)
{
}

participant::participant(dds_domainid_t domain, const qos_profile& qos)
    : entity(dds_create_participant(domain, qos.get(), nullptr), "dds_create_participant")
    , domain_(domain)
{
}

} // namespace harbour::dds
