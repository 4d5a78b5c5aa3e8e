// libFuzzer target for the NMEA reader (scripts/fuzz.sh). The first byte chooses the options and
// how the rest is cut into chunks; every input must be taken without a crash, an exception or a
// sanitizer report, and the reader's counts must add up to the results it handed out.

#include "harbour/nmea/reader.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size == 0) {
        return 0;
    }
    namespace nmea = harbour::nmea;
    const std::uint8_t control = data[0];
    const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);

    nmea::reader_options options;
    options.allow_missing_checksum = (control & 0x80) != 0;
    nmea::reader reader(options);
    std::size_t results = 0;
    const auto on = [&](const nmea::reader::result& r) {
        ++results;
        // The text handed out is bounded whatever the input.
        if (r.text.size() > options.max_length + 1) {
            std::abort();
        }
        if (const auto* s = std::get_if<nmea::sentence>(&r.outcome)) {
            // An accepted sentence reads back the same from its own text.
            const auto again = nmea::parse_sentence(r.text, options);
            const auto* t = std::get_if<nmea::sentence>(&again);
            if (t == nullptr || t->address() != s->address()) {
                std::abort();
            }
            (void)nmea::time_of_day(*s);
            (void)nmea::date_of(*s);
        }
    };
    // Chunks of 1 to 64 bytes, a size chosen by the control byte.
    const std::size_t chunk = (control & 0x3f) + 1;
    for (std::size_t at = 0; at < bytes.size(); at += chunk) {
        reader.feed(bytes.substr(at, chunk), on);
    }
    reader.finish(on);

    std::size_t counted = reader.counts().accepted_total();
    for (const auto n : reader.counts().rejected) {
        counted += n;
    }
    if (counted != results) {
        std::abort();
    }
    // The whole input as one sentence, too.
    (void)nmea::parse_sentence(bytes, options);
    return 0;
}
