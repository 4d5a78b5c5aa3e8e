#pragma once
// A process's side of the readiness handshake (docs/protocol.md, "Readiness"): it announces its
// Presence — name, roles, vessel, and for every peer participant which of its run endpoints are
// matched with that peer — again whenever a match changes, and keeps a protocol::peer_table of
// what every other process announced, with the liveliness of their Presence writers and its own
// side of every match. The plant decides from that table when a run can start; the CLI when to
// start the logger.

#include "harbour/dds/messages.hpp"
#include "harbour/dds/node.hpp"
#include "harbour/protocol/peers.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace harbour::node {

class presence_link {
public:
    // How often the Presence is written again when nothing changed (see the constructor).
    static constexpr std::chrono::seconds refresh_period{1};

    // Creates the Presence topic, writer and reader on the node's participant. Throws
    // dds::error. `roles`: protocol::role_bit() of each role the process plays.
    presence_link(dds::node& n, std::string name, std::uint32_t roles, std::string vessel);

    // One of this process's endpoints that takes part in runs (endpoint::* bit): its matches are
    // announced and kept in the peer table. Before start().
    template <class T> void add(std::uint32_t bit, const dds::writer<T>& w)
    {
        add_entity(bit, w.handle(), true);
    }
    template <class T> void add(std::uint32_t bit, const dds::reader<T>& r)
    {
        add_entity(bit, r.handle(), false);
    }
    // Called under the node's lock after every change of the peer table (a presence, a
    // liveliness change, a match). Before start().
    void on_change(std::function<void()> fn) { on_change_ = std::move(fn); }
    // Announces the first Presence (takes the node's lock). Before the node runs.
    void start();

    const protocol::peer_table& peers() const { return table_; }
    const protocol::peer_id& self() const { return self_; }
    // A commander with a network announces the model in force (under the node's lock).
    void set_model(const std::string& id, std::uint32_t version);
    // Changes the roles announced (a test harness that takes on another one); under the lock.
    void set_roles(std::uint32_t roles);

private:
    struct own_endpoint {
        std::uint32_t bit;
        dds_entity_t entity;
        bool is_writer;
    };
    void add_entity(std::uint32_t bit, dds_entity_t e, bool is_writer);
    void refresh(const own_endpoint& ep);
    void announce();
    void take_presence();
    void on_liveliness(const dds_liveliness_changed_status_t& st);
    void changed();

    dds::node& node_;
    protocol::peer_id self_{};
    protocol::presence mine_;
    std::vector<own_endpoint> endpoints_;
    protocol::peer_table table_;
    std::function<void()> on_change_;
    // Which Presence writer (publication handle) announced which participant.
    std::vector<std::pair<dds_instance_handle_t, protocol::peer_id>> writers_;
    std::vector<harbour_msg_PeerMatch> buffer_;
    bool started_ = false;
    std::chrono::steady_clock::time_point next_refresh_{};
    dds::topic<harbour_msg_Presence> topic_;
    dds::writer<harbour_msg_Presence> writer_;
    dds::reader<harbour_msg_Presence> reader_;
    dds::read_condition readable_;
};

} // namespace harbour::node
