#include "harbour/protocol/peers.hpp"

#include <algorithm>
#include <bit>
#include <cstdio>

namespace harbour::protocol {

namespace {

int bit_index(std::uint32_t bit)
{
    return std::countr_zero(bit);
}

} // namespace

std::string to_string(const peer_id& id)
{
    std::string out;
    out.reserve(32);
    char buf[3];
    for (const auto b : id) {
        std::snprintf(buf, sizeof buf, "%02x", b);
        out += buf;
    }
    return out;
}

role main_role(std::uint32_t roles)
{
    for (unsigned b = 0; b < 8; ++b) {
        if ((roles & (1u << b)) != 0) {
            return static_cast<role>(b);
        }
    }
    return role::client;
}

std::uint32_t presence::matched_with(const peer_id& p) const
{
    for (const auto& m : matches) {
        if (m.peer == p) {
            return m.endpoints;
        }
    }
    return 0;
}

peer_table::peer_table(peer_id self)
    : self_(self)
{
}

void peer_table::announce(presence p)
{
    for (std::size_t i = 0; i < peers_.size(); ++i) {
        if (peers_[i].id == p.id) {
            peers_[i] = std::move(p);
            alive_[i] = true;
            return;
        }
    }
    peers_.push_back(std::move(p));
    alive_.push_back(true);
}

void peer_table::set_alive(const peer_id& id, bool alive)
{
    for (std::size_t i = 0; i < peers_.size(); ++i) {
        if (peers_[i].id == id) {
            alive_[i] = alive;
        }
    }
}

void peer_table::remove(const peer_id& id)
{
    for (std::size_t i = 0; i < peers_.size(); ++i) {
        if (peers_[i].id == id) {
            peers_.erase(peers_.begin() + static_cast<std::ptrdiff_t>(i));
            alive_.erase(alive_.begin() + static_cast<std::ptrdiff_t>(i));
            return;
        }
    }
}

void peer_table::set_own(std::uint32_t endpoint_bit, std::vector<peer_id> peers)
{
    own_[static_cast<std::size_t>(bit_index(endpoint_bit))] = std::move(peers);
}

const std::vector<peer_id>& peer_table::own(std::uint32_t endpoint_bit) const
{
    return own_[static_cast<std::size_t>(bit_index(endpoint_bit))];
}

bool peer_table::own_has(std::uint32_t bit, const peer_id& p) const
{
    const auto& v = own_[static_cast<std::size_t>(bit_index(bit))];
    return std::find(v.begin(), v.end(), p) != v.end();
}

const presence* peer_table::find(const peer_id& id) const
{
    for (const auto& p : peers_) {
        if (p.id == id) {
            return &p;
        }
    }
    return nullptr;
}

std::optional<bool> peer_table::alive_of(const peer_id& id) const
{
    for (std::size_t i = 0; i < peers_.size(); ++i) {
        if (peers_[i].id == id) {
            return alive_[i];
        }
    }
    return std::nullopt;
}

bool peer_table::link(const peer_id& writer, std::uint32_t writer_bit, const peer_id& reader,
    std::uint32_t reader_bit) const
{
    const auto side = [&](const peer_id& who, std::uint32_t bit, const peer_id& other) {
        if (who == self_) {
            return own_has(bit, other);
        }
        const presence* p = find(who);
        return p != nullptr && (p->matched_with(other) & bit) != 0;
    };
    return side(writer, writer_bit, reader) && side(reader, reader_bit, writer);
}

std::vector<peer_match> peer_table::own_matches() const
{
    std::vector<peer_match> out;
    for (int b = 0; b < endpoint::count; ++b) {
        for (const auto& p : own_[static_cast<std::size_t>(b)]) {
            auto it = std::find_if(
                out.begin(), out.end(), [&](const peer_match& m) { return m.peer == p; });
            if (it == out.end()) {
                out.push_back(peer_match{p, 0});
                it = out.end() - 1;
            }
            it->endpoints |= 1u << b;
        }
    }
    return out;
}

liveness peer_table::status(const peer_id& id) const
{
    bool matched = false;
    for (const auto& v : own_) {
        matched = matched || std::find(v.begin(), v.end(), id) != v.end();
    }
    if (!matched) {
        return liveness::gone;
    }
    const auto alive = alive_of(id);
    return alive.value_or(true) ? liveness::alive : liveness::not_alive;
}

liveness peer_table::presence_status(const peer_id& id) const
{
    const auto alive = alive_of(id);
    if (!alive) {
        return liveness::gone;
    }
    return *alive ? liveness::alive : liveness::not_alive;
}

std::vector<peer_id> peer_table::stalled() const
{
    std::vector<peer_id> out;
    for (std::size_t i = 0; i < peers_.size(); ++i) {
        if (!alive_[i] && peers_[i].roles != role_bit(role::monitor)
            && status(peers_[i].id) == liveness::not_alive) {
            out.push_back(peers_[i].id);
        }
    }
    return out;
}

std::optional<peer_id> peer_table::stalled_of(role r, std::string_view vessel) const
{
    for (const auto& id : stalled()) {
        const presence* p = find(id);
        if (p != nullptr && p->has(r) && p->serves(vessel)) {
            return id;
        }
    }
    return std::nullopt;
}

std::string peer_table::describe(const peer_id& id) const
{
    if (const presence* p = find(id)) {
        return std::string(name_of(main_role(p->roles))) + " '" + p->name + "'";
    }
    return "participant " + to_string(id);
}

readiness peer_table::check_plant_run(const run_needs& needs) const
{
    readiness r;
    namespace ep = endpoint;
    const auto candidates = [&](role want, std::string_view name) {
        std::vector<const presence*> out;
        for (std::size_t i = 0; i < peers_.size(); ++i) {
            const auto& p = peers_[i];
            if (p.has(want) && alive_[i] && p.serves(needs.vessel)
                && (name.empty() || p.name == name)) {
                out.push_back(&p);
            }
        }
        return out;
    };
    const auto quoted = [](std::string_view n) {
        return n.empty() ? std::string("any") : "'" + std::string(n) + "'";
    };

    // The commander: ShipState plant → commander, ShipCommand commander → plant.
    const presence* commander = nullptr;
    std::string commander_missing;
    for (const presence* c : candidates(role::commander, needs.commander)) {
        const bool hears = link(self_, ep::state_writer, c->id, ep::state_reader);
        const bool answers = link(c->id, ep::command_writer, self_, ep::command_reader);
        if (hears && answers) {
            commander = c;
            break;
        }
        commander_missing = "commander '" + c->name + "' (its "
            + (hears ? "ShipCommand writer" : "ShipState reader") + " not matched both ways yet)";
    }
    if (commander == nullptr) {
        r.missing = commander_missing.empty() ? "commander " + quoted(needs.commander)
                + " for vessel '" + needs.vessel + "' (none announced)"
                                              : commander_missing;
        return r;
    }
    r.answerers.push_back(commander->id);

    const presence* wave = nullptr;
    if (needs.waves) {
        std::string wave_missing;
        for (const presence* w : candidates(role::wave, {})) {
            const bool hears = link(self_, ep::state_writer, w->id, ep::state_reader);
            const bool answers = link(w->id, ep::wave_writer, self_, ep::wave_reader);
            if (hears && answers) {
                wave = w;
                break;
            }
            wave_missing = "wave provider '" + w->name + "' (its "
                + (hears ? "WaveForce writer" : "ShipState reader") + " not matched both ways yet)";
        }
        if (wave == nullptr) {
            r.missing = wave_missing.empty()
                ? "a wave provider for vessel '" + needs.vessel + "' (none announced)"
                : wave_missing;
            return r;
        }
        r.answerers.push_back(wave->id);
    }

    // Every process of a waited-for role must hear the whole run: the states, the commander's
    // commands and the wave provider's forces.
    for (const role want : needs.wait_for) {
        const presence* found = nullptr;
        std::string missing;
        for (const presence* x : candidates(want, {})) {
            if (!link(self_, ep::state_writer, x->id, ep::state_reader)) {
                missing = "its ShipState reader";
            } else if (!link(commander->id, ep::command_writer, x->id, ep::command_reader)) {
                missing = "its ShipCommand reader and '" + commander->name + "'";
            } else if (wave != nullptr
                && !link(wave->id, ep::wave_writer, x->id, ep::wave_reader)) {
                missing = "its WaveForce reader and '" + wave->name + "'";
            } else {
                found = x;
                break;
            }
            missing = std::string(name_of(want)) + " '" + x->name + "' (" + missing
                + " not matched both ways yet)";
        }
        if (found == nullptr) {
            r.missing = missing.empty() ? "a " + std::string(name_of(want)) + " for vessel '"
                    + needs.vessel + "' (none announced)"
                                        : missing;
            return r;
        }
        r.recorders.push_back(found->id);
    }

    std::uint32_t readers = 0;
    for (std::size_t i = 0; i < peers_.size(); ++i) {
        if (alive_[i] && link(self_, ep::state_writer, peers_[i].id, ep::state_reader)) {
            ++readers;
        }
    }
    if (readers < needs.min_state_readers) {
        r.missing = std::to_string(needs.min_state_readers) + " ShipState readers ("
            + std::to_string(readers) + " announced and matched both ways)";
        return r;
    }
    r.ready = true;
    return r;
}

} // namespace harbour::protocol
