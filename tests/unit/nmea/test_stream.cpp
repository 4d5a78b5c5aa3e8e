// The reader on a byte stream: line terminators, chunks split anywhere, garbage between
// sentences, over-long and spliced lines, and the counts by reason.

#include "harbour/nmea/reader.hpp"
#include "nmea_test_util.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace {

using namespace harbour::nmea;
using harbour::nmea::test::reason_of;
using harbour::nmea::test::with_checksum;

struct seen {
    std::size_t line;
    std::string text;
    std::string outcome; // "accepted TYPE" or the reason
};

std::string describe(const parse_result& r)
{
    if (const auto* s = std::get_if<sentence>(&r)) {
        return "accepted " + s->address();
    }
    return reason_of(r);
}

// Feeds `bytes` in chunks of the given sizes (cycled), then finishes.
std::vector<seen> feed_in_chunks(const std::string& bytes, const std::vector<std::size_t>& sizes,
    reader_counts* counts = nullptr)
{
    reader rd;
    std::vector<seen> out;
    const auto on = [&](const reader::result& r) {
        out.push_back({r.line, std::string(r.text), describe(r.outcome)});
    };
    std::size_t at = 0, k = 0;
    while (at < bytes.size()) {
        const std::size_t n = std::min(sizes[k++ % sizes.size()], bytes.size() - at);
        rd.feed(std::string_view(bytes).substr(at, n), on);
        at += n;
    }
    rd.finish(on);
    if (counts != nullptr) {
        *counts = rd.counts();
    }
    return out;
}

const std::string hdt = with_checksum("HEHDT,4.0,T");
const std::string rot_line = with_checksum("HEROT,-3.0,A");
const std::string gll = with_checksum("GPGLL,6005.071,N,02332.346,E,095559,A,D");

TEST(NmeaStream, TerminatorsCrLfCrLfAndTheLastLine)
{
    const std::string bytes = hdt + "\r\n" + rot_line + "\n" + gll + "\r" + hdt + "\n\n" + rot_line;
    const auto got = feed_in_chunks(bytes, {bytes.size()});
    ASSERT_EQ(got.size(), 6u);
    EXPECT_EQ(got[0].outcome, "accepted HEHDT");
    EXPECT_EQ(got[0].line, 1u);
    EXPECT_EQ(got[0].text, hdt);
    EXPECT_EQ(got[1].outcome, "accepted HEROT");
    EXPECT_EQ(got[1].line, 2u);
    EXPECT_EQ(got[2].outcome, "accepted GPGLL");
    EXPECT_EQ(got[3].outcome, "accepted HEHDT");
    EXPECT_EQ(got[3].line, 4u);
    EXPECT_EQ(got[4].outcome, "empty");
    EXPECT_EQ(got[5].outcome, "accepted HEROT"); // no terminator: read at finish()
    EXPECT_EQ(got[5].line, 6u);
}

TEST(NmeaStream, SplicedNoiseTooLongAndBinary)
{
    const std::string bytes = "$GPGGA,1234,56" + hdt + "\r\n" // cut off by another sentence
        + "DEBUG: fix lost" + rot_line + "\r\n" // noise before a sentence
        + std::string("\x00\x01\xff\xfe binary\x00", 13) + "\r\n" // binary noise
        + "$GPVTG," + std::string(200, '9') + "*00\r\n" // over-long
        + "$HEHDT,4" + std::string("\x00", 1) + ".0,T*2B\r\n" // NUL in a sentence
        + "$" + gll.substr(1, 20) + "!" + hdt.substr(1) + "\n" // '!' splices as well
        + "# comment\n" + gll + "\n";
    reader_counts counts;
    const auto got = feed_in_chunks(bytes, {bytes.size()}, &counts);
    std::vector<std::string> outcomes;
    for (const auto& s : got) {
        outcomes.push_back(s.outcome);
    }
    const std::vector<std::string> expected{"spliced", "accepted HEHDT", "no_start",
        "accepted HEROT", "no_start", "too_long", "bad_character", "spliced",
        "unsupported", // "!HEHDT...": '!' sentences are encapsulated data
        "no_start", "accepted GPGLL"};
    EXPECT_EQ(outcomes, expected);
    EXPECT_EQ(counts.accepted.at("HDT"), 1u);
    EXPECT_EQ(counts.accepted.at("ROT"), 1u);
    EXPECT_EQ(counts.accepted.at("GLL"), 1u);
    EXPECT_EQ(counts.accepted_total(), 3u);
    EXPECT_EQ(counts.rejected_for(reject_reason::spliced), 2u);
    EXPECT_EQ(counts.rejected_for(reject_reason::no_start), 3u);
    EXPECT_EQ(counts.rejected_for(reject_reason::too_long), 1u);
    EXPECT_EQ(counts.rejected_for(reject_reason::bad_character), 1u);
    EXPECT_EQ(counts.rejected_for(reject_reason::unsupported), 1u);
    EXPECT_EQ(counts.errors(), 7u);
    // The over-long text handed out is bounded.
    for (const auto& s : got) {
        EXPECT_LE(s.text.size(), 81u);
    }
}

TEST(NmeaStream, ByteAtATimeEqualsWholeEqualsRandomChunks)
{
    std::string bytes;
    std::mt19937 rng(7);
    for (int i = 0; i < 300; ++i) {
        switch (rng() % 6) {
        case 0:
            bytes += hdt + "\r\n";
            break;
        case 1:
            bytes += rot_line + "\n";
            break;
        case 2:
            bytes += gll + "\r";
            break;
        case 3:
            bytes += gll.substr(0, rng() % gll.size());
            break;
        case 4:
            for (int k = 0; k < 10; ++k) {
                bytes += static_cast<char>(rng() % 256);
            }
            break;
        default:
            bytes += "\r\n\n";
        }
    }
    const auto whole = feed_in_chunks(bytes, {bytes.size()});
    const auto bytewise = feed_in_chunks(bytes, {1});
    const auto random = feed_in_chunks(bytes, {3, 1, 17, 80, 2, 5, 200});
    ASSERT_EQ(whole.size(), bytewise.size());
    ASSERT_EQ(whole.size(), random.size());
    std::size_t accepted = 0;
    for (std::size_t i = 0; i < whole.size(); ++i) {
        EXPECT_EQ(whole[i].outcome, bytewise[i].outcome) << i;
        EXPECT_EQ(whole[i].text, bytewise[i].text) << i;
        EXPECT_EQ(whole[i].line, bytewise[i].line) << i;
        EXPECT_EQ(whole[i].outcome, random[i].outcome) << i;
        EXPECT_EQ(whole[i].text, random[i].text) << i;
        accepted += whole[i].outcome.rfind("accepted", 0) == 0;
    }
    EXPECT_GT(accepted, 100u);
}

TEST(NmeaStream, RandomBytesNeverThrow)
{
    std::mt19937 rng(11);
    for (int round = 0; round < 200; ++round) {
        std::string bytes;
        const std::string alphabet = "$!*,.-+0123456789ABCDEFGNPRSTVWMKEHDT\r\n\x00\xff";
        for (int k = 0; k < 2000; ++k) {
            bytes += rng() % 3 == 0 ? static_cast<char>(rng() % 256)
                                    : alphabet[rng() % alphabet.size()];
        }
        reader rd;
        std::size_t results = 0;
        EXPECT_NO_THROW(rd.feed(bytes, [&](const reader::result&) { ++results; }));
        EXPECT_NO_THROW(rd.finish([&](const reader::result&) { ++results; }));
        std::size_t counted = rd.counts().accepted_total();
        for (auto n : rd.counts().rejected) {
            counted += n;
        }
        EXPECT_EQ(counted, results);
    }
}

TEST(NmeaStream, MissingChecksumAllowedByOption)
{
    reader strict;
    reader lenient({.allow_missing_checksum = true});
    const std::string bytes = "$HEHDT,4.0,T\r\n" + hdt + "\r\n";
    strict.feed(bytes, {});
    lenient.feed(bytes, {});
    EXPECT_EQ(strict.counts().rejected_for(reject_reason::no_checksum), 1u);
    EXPECT_EQ(strict.counts().accepted.at("HDT"), 1u);
    EXPECT_EQ(lenient.counts().accepted.at("HDT"), 2u);
    EXPECT_EQ(lenient.counts().errors(), 0u);
}

} // namespace
