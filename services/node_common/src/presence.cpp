#include "harbour/node/presence.hpp"

#include "harbour/node/convert.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace harbour::node {

presence_link::presence_link(
    dds::node& n, std::string name, std::uint32_t roles, std::string vessel)
    : node_(n)
    , topic_(n.pp())
    , writer_(n.pp(), topic_, dds::qos::presence())
    , reader_(n.pp(), topic_, dds::qos::presence())
    , readable_(reader_)
{
    dds_guid_t g{};
    dds::check(dds_get_guid(n.pp().handle(), &g), "dds_get_guid");
    self_ = to_peer(g);
    table_.set_self(self_);
    mine_.id = self_;
    mine_.name = std::move(name);
    mine_.roles = roles;
    mine_.vessel = std::move(vessel);
    node_.on_trigger(readable_, [this] { take_presence(); });
    // The same Presence again every refresh_period. A process that stopped running (SIGSTOP,
    // a hang) loses its writer's liveliness within the lease and is held for as not alive; DDS
    // does not report the liveliness back when it runs again, but its next sample does.
    node_.on_timer(
        [this](std::chrono::steady_clock::time_point now) {
            if (started_ && now >= next_refresh_) {
                announce();
            }
        },
        [this]() -> std::optional<std::chrono::steady_clock::time_point> {
            if (!started_) {
                return std::nullopt;
            }
            return next_refresh_;
        });
    node_.on_liveliness(
        reader_, [this](const dds_liveliness_changed_status_t& st) { on_liveliness(st); });
}

void presence_link::add_entity(std::uint32_t bit, dds_entity_t e, bool is_writer)
{
    endpoints_.push_back(own_endpoint{bit, e, is_writer});
    mine_.endpoints |= bit;
    const own_endpoint ep = endpoints_.back();
    const std::uint32_t mask
        = is_writer ? DDS_PUBLICATION_MATCHED_STATUS : DDS_SUBSCRIPTION_MATCHED_STATUS;
    node_.on_status(e, mask, [this, ep] { refresh(ep); });
}

void presence_link::refresh(const own_endpoint& ep)
{
    // Reading the status resets its trigger.
    if (ep.is_writer) {
        dds_publication_matched_status_t st{};
        (void)dds_get_publication_matched_status(ep.entity, &st);
    } else {
        dds_subscription_matched_status_t st{};
        (void)dds_get_subscription_matched_status(ep.entity, &st);
    }
    auto peers = to_peers(dds::detail::matched_participants(ep.entity, ep.is_writer));
    std::sort(peers.begin(), peers.end());
    peers.erase(std::unique(peers.begin(), peers.end()), peers.end());
    if (table_.own(ep.bit) == peers) {
        return;
    }
    spdlog::debug("presence: endpoint {} now matched with {} participant(s)", ep.bit, peers.size());
    table_.set_own(ep.bit, std::move(peers));
    if (started_) {
        announce();
    }
    changed();
}

void presence_link::announce()
{
    mine_.matches = table_.own_matches();
    harbour_msg_Presence m;
    to_wire(mine_, buffer_, m);
    // Written at once, not through the outbox: the sample points into buffer_, which the next
    // announcement rewrites. A KEEP_LAST writer never waits for room, so this cannot block.
    writer_.write(m);
    node_.flush(writer_);
    next_refresh_ = std::chrono::steady_clock::now() + refresh_period;
}

void presence_link::start()
{
    auto lock = node_.lock();
    for (const auto& ep : endpoints_) {
        table_.set_own(
            ep.bit, to_peers(dds::detail::matched_participants(ep.entity, ep.is_writer)));
    }
    started_ = true;
    announce();
}

void presence_link::set_roles(std::uint32_t roles)
{
    mine_.roles = roles;
    if (started_) {
        announce();
    }
}

void presence_link::set_model(const std::string& id, std::uint32_t version)
{
    if (mine_.model_id == id && mine_.model_version == version) {
        return;
    }
    mine_.model_id = id;
    mine_.model_version = version;
    if (started_) {
        announce();
    }
}

void presence_link::take_presence()
{
    bool any = false;
    reader_.take_each_with_invalid(
        [&](const harbour_msg_Presence& m, const dds_sample_info_t& info) {
            protocol::peer_id id{};
            std::copy(std::begin(m.participant), std::end(m.participant), id.begin());
            if (id == self_) {
                return;
            }
            any = true;
            if (info.valid_data) {
                const auto it = std::find_if(writers_.begin(), writers_.end(),
                    [&](const auto& w) { return w.first == info.publication_handle; });
                if (it == writers_.end()) {
                    writers_.emplace_back(info.publication_handle, id);
                }
                table_.announce(to_domain(m));
            } else {
                // Disposed (a clean exit, or DDS giving up on a writer that lost liveliness) or
                // without writers: not alive. Whether it is gone is for our own matches to say:
                // a dead process's endpoints linger until its lease runs out, and hold our
                // writers until then.
                table_.set_alive(id, false);
            }
        });
    if (any) {
        changed();
    }
}

void presence_link::on_liveliness(const dds_liveliness_changed_status_t& st)
{
    const auto it = std::find_if(writers_.begin(), writers_.end(),
        [&](const auto& w) { return w.first == st.last_publication_handle; });
    if (it == writers_.end()) {
        return; // its first sample has not come yet; it marks the peer alive when it does
    }
    if (st.alive_count_change > 0) {
        table_.set_alive(it->second, true);
    } else if (st.alive_count_change < 0) {
        table_.set_alive(it->second, false);
    }
    changed();
}

void presence_link::changed()
{
    if (on_change_) {
        on_change_();
    }
}

} // namespace harbour::node
