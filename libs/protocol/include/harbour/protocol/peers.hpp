#pragma once
// Who is there, and can they hear each other: the handshake behind "start a run only when its
// participants are there" (docs/protocol.md, "Readiness").
//
// A reliable DDS writer delivers a sample only to the readers matched when it writes, and a reader
// that matches the writer a moment later skips what was written before. Matching completes on the
// two sides at different moments, and each side sees only its own. So every harbour process
// announces a `presence`: its role, name, the vessel it serves, and — per peer participant — which
// of its own endpoints are matched with that peer. The plant combines the announcements with its
// own side: a link writer→reader is up when the writer's side has the reader's participant and the
// reader's side has the writer's. ShipState(0) goes out only when every link of the run is up.
//
// peer_table is plain data and pure logic (no DDS): the services feed it what their readers,
// writers and presence reader see.

#include "harbour/protocol/types.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::protocol {

// A participant's GUID (16 bytes), as DDS gives it.
using peer_id = std::array<std::uint8_t, 16>;
std::string to_string(const peer_id& id); // hex, for messages

// Endpoint bits: which endpoints of a participant are matched with a peer's.
namespace endpoint {
inline constexpr std::uint32_t state_reader = 1u << 0;
inline constexpr std::uint32_t state_writer = 1u << 1;
inline constexpr std::uint32_t command_reader = 1u << 2;
inline constexpr std::uint32_t command_writer = 1u << 3;
inline constexpr std::uint32_t wave_reader = 1u << 4;
inline constexpr std::uint32_t wave_writer = 1u << 5;
inline constexpr std::uint32_t event_reader = 1u << 6;
inline constexpr std::uint32_t event_writer = 1u << 7;
// RunControl and DockingGoal: latched, so a reader matched late gets only each vessel's latest;
// a client waits for these links to its logger before the first START.
inline constexpr std::uint32_t control_reader = 1u << 8;
inline constexpr std::uint32_t control_writer = 1u << 9;
inline constexpr std::uint32_t goal_reader = 1u << 10;
inline constexpr std::uint32_t goal_writer = 1u << 11;
inline constexpr int count = 12;
} // namespace endpoint

inline constexpr std::uint32_t role_bit(role r)
{
    return 1u << static_cast<unsigned>(r);
}
// The first role of a role set (for messages), client when empty.
role main_role(std::uint32_t roles);

// The announcer's endpoints (endpoint bits) that are matched with participant `peer`.
struct peer_match {
    peer_id peer{};
    std::uint32_t endpoints = 0;
};

struct presence {
    peer_id id{}; // the announcer's participant
    std::string name; // unique in a domain by convention ("plant", "pilot", "logger")
    std::uint32_t roles = 0; // role_bit() of every role it plays (a test harness may play several)
    std::string vessel; // the vessel it serves; empty: every vessel
    std::uint32_t endpoints = 0; // endpoint bits it has at all
    std::vector<peer_match> matches;
    // A commander with a network: the model in force (empty when none), so that whoever published
    // a model can see it taken.
    std::string model_id;
    std::uint32_t model_version = 0;

    bool serves(std::string_view v) const { return vessel.empty() || vessel == v; }
    bool has(role r) const { return (roles & role_bit(r)) != 0; }
    std::uint32_t matched_with(const peer_id& p) const;
};

// What a lockstep run needs before its first state: a commander (named, or any), a wave provider
// in waves, at least one process of each role in wait_for, and at least min_state_readers
// announced ShipState readers (counting all of the above).
struct run_needs {
    std::string vessel;
    std::string commander; // empty: any commander
    bool waves = false;
    std::vector<role> wait_for;
    std::uint32_t min_state_readers = 1;
};

// The answer to "can the run start?": ready, or what is missing in one line; and the participants
// the run relies on (watched during the run: see peer_table::status).
struct readiness {
    bool ready = false;
    std::string missing; // "commander 'pilot' (its ShipState reader has not matched the plant)"
    std::vector<peer_id> answerers; // the commander (and wave provider) chosen
    std::vector<peer_id> recorders; // the processes of wait_for chosen
};

enum class liveness { alive, not_alive, gone };

class peer_table {
public:
    explicit peer_table(peer_id self = {});
    void set_self(const peer_id& self) { self_ = self; }
    const peer_id& self() const { return self_; }

    // A presence announcement (inserts or replaces the one of p.id). Marks it alive.
    void announce(presence p);
    // Liveliness of a peer's presence writer (a stopped or dead process goes not alive after
    // the writer's lease; it comes back alive when it runs again).
    void set_alive(const peer_id& id, bool alive);
    // The participant left (its presence was disposed or every endpoint unmatched).
    void remove(const peer_id& id);
    // This process's own side: the participants its endpoints of one kind (one endpoint bit) are
    // matched with now.
    void set_own(std::uint32_t endpoint_bit, std::vector<peer_id> peers);
    const std::vector<peer_id>& own(std::uint32_t endpoint_bit) const;

    // Whether a run of a plant (this process) could start now.
    readiness check_plant_run(const run_needs& needs) const;

    // A participant a run relies on: alive, announced but not alive (stalled or dying), or gone
    // (no endpoint of ours is matched with it any more).
    liveness status(const peer_id& id) const;
    // The same from the peer's Presence alone: alive or not alive while it is announced, gone
    // once it left. For an observer that may share no data endpoint with the peer (`harbour
    // status` and a trainer, which only reads RunEvents and writes models).
    liveness presence_status(const peer_id& id) const;
    // Announced participants that are not alive but still matched with one of our endpoints
    // (stopped, hung, or dead and not yet timed out by DDS), leaving out monitors (best effort:
    // they never hold a writer back). Their reliable readers hold our writers' histories.
    std::vector<peer_id> stalled() const;
    // A participant of role `r` serving `vessel` that is stalled (see stalled()): the one a run
    // waiting for that role would get once it runs again. Empty when there is none.
    std::optional<peer_id> stalled_of(role r, std::string_view vessel) const;
    // "logger 'logger'" (role and name), or the id in hex for an unknown participant.
    std::string describe(const peer_id& id) const;

    const presence* find(const peer_id& id) const;
    const std::vector<presence>& peers() const { return peers_; }
    // Our own matches per peer, as announced in our presence.
    std::vector<peer_match> own_matches() const;
    // Whether the link writer→reader is up (both sides matched) for the given endpoint bits.
    bool link(const peer_id& writer, std::uint32_t writer_bit, const peer_id& reader,
        std::uint32_t reader_bit) const;

private:
    bool own_has(std::uint32_t bit, const peer_id& p) const;
    std::optional<bool> alive_of(const peer_id& id) const;

    peer_id self_{};
    std::vector<presence> peers_;
    std::vector<bool> alive_; // parallel to peers_
    std::array<std::vector<peer_id>, endpoint::count> own_{};
};

} // namespace harbour::protocol
