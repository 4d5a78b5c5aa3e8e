#pragma once
// Cuts a byte stream into text lines at LF (a CR before it is dropped), whatever the chunks it
// arrives in. A line longer than the bound is dropped whole, up to its LF, and counted: garbage on
// a serial line (a wrong baud rate, binary data) then costs at most `max_line_bytes` of memory.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace harbour::nav_io {

class line_splitter {
public:
    using line_handler = std::function<void(std::string_view line)>;

    // max_line_bytes: the longest line kept, without its CR LF (≥ 1). NMEA 0183 allows 82 bytes
    // with CR LF; receivers' proprietary sentences run longer, so callers pass some slack.
    explicit line_splitter(std::size_t max_line_bytes);

    // Hands every line completed by `bytes` to `on_line` (empty lines are skipped). The view is
    // valid during the call only.
    void feed(std::string_view bytes, const line_handler& on_line);

    // Ends the current line as if an LF had come (a datagram's end, the end of a file).
    void flush(const line_handler& on_line);

    // Forgets a partial line (after a reconnection the rest of it never comes).
    void reset();

    std::uint64_t lines() const { return lines_; }
    std::uint64_t overlong_dropped() const { return overlong_; }
    std::size_t max_line_bytes() const { return max_; }

private:
    void emit(const line_handler& on_line);

    std::size_t max_;
    std::string partial_;
    bool discarding_ = false; // inside a line already over the bound: drop up to its LF
    std::uint64_t lines_ = 0;
    std::uint64_t overlong_ = 0;
};

} // namespace harbour::nav_io
