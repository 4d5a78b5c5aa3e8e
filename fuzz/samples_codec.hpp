#pragma once
// The wire form of the harbour topics for samples_fuzz and its seed generator: every sample kind
// a service accepts, encoded and decoded by Cyclone's own default serdata (the code a reader runs
// on bytes from the network), and the record framing of a fuzz input.
//
// A fuzz input is a sequence of records, each
//   selector (1 byte) | length (2 bytes, little endian) | that many bytes of serialized sample
// where the serialized sample is what ddsi_serdata_to_ser gives: a 4-byte encapsulation header
// (00 01 00 00: XCDR1, little endian) and the body. A length beyond the end of the input takes
// what is left. The selector's bits:
//   0–2  the sample kind (sample_kind below);
//   3–4  its instance state: 0 and 3 alive data; 1 the writer lost liveliness (a ShipCommand:
//        after the sample; a Presence: instead of it, only its key counts); 2 for a Presence: the
//        announcer's endpoints unmatched from ours (the peer is gone), only its key counts;
//   5–7  wall time that passes before the sample (advance_of: 0 to 10 s).

#include "harbour/dds/entity.hpp"
#include "harbour/dds/messages.hpp"

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

struct ddsi_sertype;

namespace harbour::fuzz {

enum class sample_kind : std::uint8_t {
    state, // harbour_msg_ShipState
    command, // harbour_msg_ShipCommand
    wave, // harbour_msg_WaveForce
    control, // harbour_msg_RunControl
    goal, // harbour_msg_DockingGoal
    event, // harbour_msg_RunEvent
    model, // harbour_msg_ModelUpdate
    presence, // harbour_msg_Presence
};
inline constexpr std::size_t sample_kinds = 8;

const char* name_of(sample_kind k); // "ShipState", ...

enum class instance_state : std::uint8_t { alive, not_alive, gone };

// The DDS domain of the fuzzer and the seed generator. Its configuration (pinned to lo, no peers,
// no multicast) lets out only the participant's discovery announcements to 127.0.0.1: the domain
// only hosts the topics whose types decode the bytes.
inline constexpr dds_domainid_t fuzz_domain = 229;

// One participant on fuzz_domain with a topic of every kind and each topic's type as Cyclone
// serializes it. Create one per process (the domain cannot exist twice). Throws dds::error.
class cdr_codec {
public:
    cdr_codec();
    ~cdr_codec();
    cdr_codec(const cdr_codec&) = delete;
    cdr_codec& operator=(const cdr_codec&) = delete;

    // The serialized form of `sample` (a C sample of kind k): header and body, as a writer sends
    // it. Throws std::runtime_error if Cyclone cannot serialize it.
    std::vector<std::uint8_t> encode(sample_kind k, const void* sample) const;
    // Decodes `bytes` as a reader of kind k does (validation and normalization of
    // ddsi_serdata_from_ser_iov, then ddsi_serdata_to_sample) into `sample`, which must be a
    // zeroed C sample of kind k. False when Cyclone refuses the bytes (nothing to free then);
    // when true, free the sample's contents with release().
    bool decode(sample_kind k, std::span<const std::uint8_t> bytes, void* sample) const;
    // Frees what decode() allocated inside `sample` (strings, sequences), not the sample itself.
    static void release(sample_kind k, void* sample);
    // The decoded sample in Cyclone's own text form (for traces), or "refused".
    std::string print(sample_kind k, std::span<const std::uint8_t> bytes) const;

private:
    std::optional<dds::domain> domain_;
    std::optional<dds::participant> pp_;
    std::vector<dds::entity> topics_;
    std::array<const ddsi_sertype*, sample_kinds> types_{};
};

// The wall time that passes before a record (selector bits 5–7).
std::chrono::milliseconds advance_of(std::uint8_t selector);

// One record of a fuzz input, as parsed.
struct record {
    sample_kind kind = sample_kind::state;
    instance_state instance = instance_state::alive;
    std::chrono::milliseconds advance{0};
    std::span<const std::uint8_t> bytes;
};

// The next record of `input` starting at `at` (which it moves past it); nullopt at the end.
std::optional<record> next_record(std::span<const std::uint8_t> input, std::size_t& at);

// Appends one record to `out`. `advance_index` is 0–7 (advance_of); `bytes` at most 65535 long.
void append_record(std::vector<std::uint8_t>& out, sample_kind k, instance_state instance,
    unsigned advance_index, std::span<const std::uint8_t> bytes);

} // namespace harbour::fuzz
