#pragma once
// Reading NMEA 0183 from an untrusted byte stream (docs/navigation.md, "NMEA sentences"): lines
// split at CR, LF or CR LF wherever the chunks end, each sentence checked (length, characters,
// checksum, address, every field's syntax and range) and decoded into a nmea::sentence, or
// rejected with a reason that is counted. Bad input never throws and never crashes; the only
// exceptions are std::bad_alloc and those a caller's handler throws.

#include "harbour/nmea/sentences.hpp"

#include <array>
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <variant>

namespace harbour::nmea {

// Why a piece of input is not an accepted sentence. Every reason but `unsupported` is an error
// in the input; `unsupported` is a valid sentence (checksum and address good) of a type harbour
// does not decode (GSV, VHW, AIVDM, ...).
enum class reject_reason {
    empty, // a line with nothing on it
    no_start, // text that does not begin with '$' or '!' (comments, noise before a sentence)
    too_long, // more than max_length characters from the start character on
    spliced, // a sentence cut off by the start of another one on the same line
    bad_character, // a byte outside printable ASCII (NUL, binary, control characters)
    no_checksum, // no "*HH" (unless reader_options::allow_missing_checksum)
    bad_checksum, // "*HH" malformed or not the XOR of the characters between start and '*'
    bad_address, // not a two-character talker and three-letter type, nor a proprietary 'P...'
    truncated, // fewer fields than the type needs
    bad_field, // a field's syntax or range is wrong (a latitude of 91, minutes of 60, ...)
    unsupported, // valid, but not a type harbour decodes
};
inline constexpr std::size_t reject_reason_count = 11;

// The stable snake_case name of a reason ("bad_checksum"), used in counts and reports.
std::string_view to_string(reject_reason r);

// True for every reason but `unsupported`.
constexpr bool is_error(reject_reason r)
{
    return r != reject_reason::unsupported;
}

struct rejection {
    reject_reason reason = reject_reason::empty;
    std::string address; // the address when it was read ("GPGSV"), else empty
    std::size_t field = 0; // bad_field: the 1-based field after the address, else 0
};

struct reader_options {
    // Accept a sentence without "*HH" (some old talkers send none); otherwise no_checksum.
    bool allow_missing_checksum = false;
    // Longest sentence, in characters from the start character to the checksum's last digit:
    // NMEA's 82 with CR LF is 80 without.
    std::size_t max_length = 80;
};

using parse_result = std::variant<sentence, rejection>;

// Checks and decodes one sentence, `text` without its line terminator.
parse_result parse_sentence(std::string_view text, const reader_options& options = {});

// What a reader has seen so far.
struct reader_counts {
    std::map<std::string, std::size_t> accepted; // by type ("RMC", "PASHR"), talker ignored
    std::array<std::size_t, reject_reason_count> rejected{}; // by reason, indexed by the enum
    std::size_t rejected_for(reject_reason r) const
    {
        return rejected[static_cast<std::size_t>(r)];
    }
    std::size_t accepted_total() const;
    std::size_t errors() const; // every rejection but `unsupported`
};

// The splitter and decoder of a byte stream. Feed it chunks as they come; every line (and every
// piece of a line that another start character cut off) gives exactly one result to `on`.
class reader {
public:
    struct result {
        std::size_t line = 0; // 1-based line of the input the text is on
        std::string_view text; // the sentence's text as received (at most max_length + 1 bytes)
        const parse_result& outcome;
    };
    using handler = std::function<void(const result&)>;

    explicit reader(reader_options options = {});

    // Splits `bytes` (any content, any chunk boundary) and hands every finished line to `on`.
    void feed(std::string_view bytes, const handler& on);
    // The input's end: a last line without a terminator is read as a line.
    void finish(const handler& on);

    const reader_counts& counts() const { return counts_; }
    // The 1-based line the next byte belongs to.
    std::size_t line() const { return line_; }
    const reader_options& options() const { return options_; }

private:
    void end_segment(bool interrupted, const handler& on);
    void emit(const parse_result& outcome, const handler& on);

    reader_options options_;
    reader_counts counts_;
    std::string segment_; // the current piece of a line, at most max_length + 1 bytes
    bool overflow_ = false; // the current piece was longer than max_length
    bool line_has_segment_ = false; // something of the current line was already reported
    bool after_cr_ = false; // the last byte was CR: an LF right after it ends nothing
    std::size_t line_ = 1;
};

} // namespace harbour::nmea
