#include "samples_codec.hpp"

#include "harbour/dds/error.hpp"
#include "harbour/dds/qos.hpp"
#include "harbour/dds/topic.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>

namespace harbour::fuzz {

namespace {

// Pinned to the loopback interface, no multicast, no peers and one participant index: all that
// goes out is the participant's own discovery announcement, now and then, to 127.0.0.1 on the
// domain's first port (without multicast Cyclone announces a participant to localhost's
// participant-index ports; MaxAutoParticipantIndex 0 leaves one).
constexpr const char* domain_config
    = "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
      "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
      "<ParticipantIndex>none</ParticipantIndex><MaxAutoParticipantIndex>0"
      "</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>";

template <class T> T empty_sample()
{
    T s{};
    if constexpr (std::is_same_v<T, harbour_msg_ModelUpdate>) {
        s.model_json = const_cast<char*>(""); // the unbounded string must point somewhere
    }
    return s;
}

// Cyclone 0.10 has no public call giving a topic's sertype, but every serialized sample a
// reader hands out (dds_takecdr) points at it: write one sample to a local reader and take it
// serialized. The sertype belongs to the topic, which the codec keeps.
template <class T>
const ddsi_sertype* sertype_of(const dds::participant& pp, std::vector<dds::entity>& topics)
{
    dds::topic<T> t(pp);
    const auto q = dds::qos_profile().reliable().keep_all();
    dds::writer<T> w(pp, t, q);
    dds::reader<T> r(pp, t, q);
    w.write(empty_sample<T>());
    ddsi_serdata* d = nullptr;
    dds_sample_info_t info;
    // Local delivery happens inside dds_write; the retries only guard against a slow machine.
    for (int i = 0; i < 200; ++i) {
        const dds_return_t n = dds::check(dds_takecdr(r.handle(), &d, 1, &info, 0), "dds_takecdr");
        if (n == 1) {
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (d == nullptr) {
        throw std::runtime_error(std::string("samples codec: no local sample of ")
            + dds::topic_traits<T>::name + " within 2 s");
    }
    const ddsi_sertype* type = d->type;
    ddsi_serdata_unref(d);
    topics.emplace_back(std::move(t));
    return type;
}

const dds_topic_descriptor_t* descriptor_of(sample_kind k)
{
    switch (k) {
    case sample_kind::state:
        return dds::topic_traits<harbour_msg_ShipState>::descriptor();
    case sample_kind::command:
        return dds::topic_traits<harbour_msg_ShipCommand>::descriptor();
    case sample_kind::wave:
        return dds::topic_traits<harbour_msg_WaveForce>::descriptor();
    case sample_kind::control:
        return dds::topic_traits<harbour_msg_RunControl>::descriptor();
    case sample_kind::goal:
        return dds::topic_traits<harbour_msg_DockingGoal>::descriptor();
    case sample_kind::event:
        return dds::topic_traits<harbour_msg_RunEvent>::descriptor();
    case sample_kind::model:
        return dds::topic_traits<harbour_msg_ModelUpdate>::descriptor();
    case sample_kind::presence:
        return dds::topic_traits<harbour_msg_Presence>::descriptor();
    }
    throw std::logic_error("samples codec: unknown sample kind");
}

} // namespace

const char* name_of(sample_kind k)
{
    switch (k) {
    case sample_kind::state:
        return "ShipState";
    case sample_kind::command:
        return "ShipCommand";
    case sample_kind::wave:
        return "WaveForce";
    case sample_kind::control:
        return "RunControl";
    case sample_kind::goal:
        return "DockingGoal";
    case sample_kind::event:
        return "RunEvent";
    case sample_kind::model:
        return "ModelUpdate";
    case sample_kind::presence:
        return "Presence";
    }
    return "?";
}

cdr_codec::cdr_codec()
{
    domain_.emplace(fuzz_domain, domain_config);
    pp_.emplace(fuzz_domain);
    const auto& pp = *pp_;
    types_[static_cast<std::size_t>(sample_kind::state)]
        = sertype_of<harbour_msg_ShipState>(pp, topics_);
    types_[static_cast<std::size_t>(sample_kind::command)]
        = sertype_of<harbour_msg_ShipCommand>(pp, topics_);
    types_[static_cast<std::size_t>(sample_kind::wave)]
        = sertype_of<harbour_msg_WaveForce>(pp, topics_);
    types_[static_cast<std::size_t>(sample_kind::control)]
        = sertype_of<harbour_msg_RunControl>(pp, topics_);
    types_[static_cast<std::size_t>(sample_kind::goal)]
        = sertype_of<harbour_msg_DockingGoal>(pp, topics_);
    types_[static_cast<std::size_t>(sample_kind::event)]
        = sertype_of<harbour_msg_RunEvent>(pp, topics_);
    types_[static_cast<std::size_t>(sample_kind::model)]
        = sertype_of<harbour_msg_ModelUpdate>(pp, topics_);
    types_[static_cast<std::size_t>(sample_kind::presence)]
        = sertype_of<harbour_msg_Presence>(pp, topics_);
}

cdr_codec::~cdr_codec()
{
    // The topics before their participant, the participant before its domain.
    topics_.clear();
    pp_.reset();
    domain_.reset();
}

std::vector<std::uint8_t> cdr_codec::encode(sample_kind k, const void* sample) const
{
    ddsi_serdata* d
        = ddsi_serdata_from_sample(types_[static_cast<std::size_t>(k)], SDK_DATA, sample);
    if (d == nullptr) {
        throw std::runtime_error(std::string("samples codec: cannot serialize a ") + name_of(k));
    }
    std::vector<std::uint8_t> out(ddsi_serdata_size(d));
    ddsi_serdata_to_ser(d, 0, out.size(), out.data());
    ddsi_serdata_unref(d);
    return out;
}

bool cdr_codec::decode(sample_kind k, std::span<const std::uint8_t> bytes, void* sample) const
{
    // The default serdata copies the 4-byte encapsulation header out of the first buffer without
    // looking at its length; the network layer never hands it less than a header.
    if (bytes.size() < 4) {
        return false;
    }
    ddsrt_iovec_t iov;
    iov.iov_base = const_cast<std::uint8_t*>(bytes.data());
    iov.iov_len = static_cast<ddsrt_iov_len_t>(bytes.size());
    ddsi_serdata* d = ddsi_serdata_from_ser_iov(
        types_[static_cast<std::size_t>(k)], SDK_DATA, 1, &iov, bytes.size());
    if (d == nullptr) {
        return false;
    }
    const bool ok = ddsi_serdata_to_sample(d, sample, nullptr, nullptr);
    ddsi_serdata_unref(d);
    if (!ok) {
        release(k, sample);
    }
    return ok;
}

std::string cdr_codec::print(sample_kind k, std::span<const std::uint8_t> bytes) const
{
    if (bytes.size() < 4) {
        return "refused";
    }
    ddsrt_iovec_t iov;
    iov.iov_base = const_cast<std::uint8_t*>(bytes.data());
    iov.iov_len = static_cast<ddsrt_iov_len_t>(bytes.size());
    ddsi_serdata* d = ddsi_serdata_from_ser_iov(
        types_[static_cast<std::size_t>(k)], SDK_DATA, 1, &iov, bytes.size());
    if (d == nullptr) {
        return "refused";
    }
    std::string text(bytes.size() * 8 + 256, '\0');
    ddsi_serdata_print(d, text.data(), text.size());
    ddsi_serdata_unref(d);
    text.resize(std::strlen(text.c_str()));
    return text;
}

void cdr_codec::release(sample_kind k, void* sample)
{
    dds_sample_free(sample, descriptor_of(k), DDS_FREE_CONTENTS);
}

std::chrono::milliseconds advance_of(std::uint8_t selector)
{
    // Roughly geometric, so that both a re-send interval (0.25 s) and a discovery timeout (5 s)
    // are a few records away.
    static constexpr std::array<int, 8> ms = {0, 10, 50, 100, 250, 1000, 2500, 10000};
    return std::chrono::milliseconds(ms[(selector >> 5) & 7u]);
}

std::optional<record> next_record(std::span<const std::uint8_t> input, std::size_t& at)
{
    if (at >= input.size()) {
        return std::nullopt;
    }
    const std::uint8_t selector = input[at++];
    std::size_t length = 0;
    for (int i = 0; i < 2 && at < input.size(); ++i) {
        length |= std::size_t{input[at++]} << (8 * i);
    }
    length = std::min(length, input.size() - at);
    record r;
    r.kind = static_cast<sample_kind>(selector & 7u);
    const unsigned inst = (selector >> 3) & 3u;
    r.instance = inst == 1 ? instance_state::not_alive
        : inst == 2        ? instance_state::gone
                           : instance_state::alive;
    r.advance = advance_of(selector);
    r.bytes = input.subspan(at, length);
    at += length;
    return r;
}

void append_record(std::vector<std::uint8_t>& out, sample_kind k, instance_state instance,
    unsigned advance_index, std::span<const std::uint8_t> bytes)
{
    if (bytes.size() > 0xffff || advance_index > 7) {
        throw std::invalid_argument("samples codec: a record holds at most 65535 bytes");
    }
    const unsigned inst = instance == instance_state::not_alive ? 1u
        : instance == instance_state::gone                      ? 2u
                                                                : 0u;
    out.push_back(
        static_cast<std::uint8_t>(static_cast<unsigned>(k) | (inst << 3) | (advance_index << 5)));
    out.push_back(static_cast<std::uint8_t>(bytes.size() & 0xff));
    out.push_back(static_cast<std::uint8_t>(bytes.size() >> 8));
    out.insert(out.end(), bytes.begin(), bytes.end());
}

} // namespace harbour::fuzz
