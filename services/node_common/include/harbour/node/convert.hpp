#pragma once
// The DDS edge: the generated C types of idl/harbour.idl ⇄ the run protocol's types
// (libs/protocol/types.hpp). Every service converts here and nowhere else, so no C IDL struct is
// held as domain state. to_wire throws std::length_error for a key (vessel id, name) too long
// for its bounded IDL string; human-readable reasons are cut to fit.

#include "harbour/dds/messages.hpp"
#include "harbour/protocol/peers.hpp"
#include "harbour/protocol/types.hpp"

namespace harbour::node {

protocol::run_control to_domain(const harbour_msg_RunControl& m);
protocol::goal_sample to_domain(const harbour_msg_DockingGoal& m);
protocol::state_sample to_domain(const harbour_msg_ShipState& m);
protocol::command_sample to_domain(const harbour_msg_ShipCommand& m);
protocol::wave_sample to_domain(const harbour_msg_WaveForce& m);
protocol::run_event to_domain(const harbour_msg_RunEvent& m);
protocol::presence to_domain(const harbour_msg_Presence& m);

// Wave parameters on the wire (λ in metres; 0 = the provider's default λ/L).
waves::wave_params to_domain(const harbour_msg_WaveParams& m, std::uint64_t seed);

void to_wire(const protocol::run_control& d, harbour_msg_RunControl& m);
void to_wire(const protocol::goal_sample& d, harbour_msg_DockingGoal& m);
void to_wire(const protocol::state_sample& d, harbour_msg_ShipState& m);
void to_wire(const protocol::command_sample& d, harbour_msg_ShipCommand& m);
void to_wire(const protocol::wave_sample& d, harbour_msg_WaveForce& m);
void to_wire(const protocol::run_event& d, harbour_msg_RunEvent& m);
void to_wire(const waves::wave_params& d, harbour_msg_WaveParams& m);

// A Presence sample for `p`; `buffer` owns the matches the sample points to (keep it alive until
// the sample is written).
void to_wire(const protocol::presence& p, std::vector<harbour_msg_PeerMatch>& buffer,
    harbour_msg_Presence& m);

protocol::peer_id to_peer(const dds_guid_t& g);
std::vector<protocol::peer_id> to_peers(const std::vector<dds_guid_t>& g);

} // namespace harbour::node
