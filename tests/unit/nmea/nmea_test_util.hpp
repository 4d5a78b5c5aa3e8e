#pragma once
// Test-side helpers, written apart from the reader so that they check it: the checksum of a
// sentence body and the sentence built from it.

#include "harbour/nmea/reader.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <optional>
#include <string>

namespace harbour::nmea::test {

// "$" + body + "*HH" with HH the XOR of the body's bytes in upper-case hex.
inline std::string with_checksum(const std::string& body, char start = '$')
{
    unsigned char x = 0;
    for (unsigned char c : body) {
        x = static_cast<unsigned char>(x ^ c);
    }
    char hex[3];
    std::snprintf(hex, sizeof hex, "%02X", x);
    return std::string(1, start) + body + "*" + hex;
}

// A copy of what `text` decoded to, failing the test (and returning nullopt) when it was
// rejected or is of another type.
template <typename T> std::optional<T> decoded(const parse_result& r, const std::string& text)
{
    if (const auto* rej = std::get_if<rejection>(&r)) {
        ADD_FAILURE() << text << " rejected: " << to_string(rej->reason) << " field " << rej->field;
        return std::nullopt;
    }
    const auto* d = std::get_if<T>(&std::get<sentence>(r).data);
    if (d == nullptr) {
        ADD_FAILURE() << text << " decoded to another type";
        return std::nullopt;
    }
    return *d;
}

// The reason `text` is rejected for, or "accepted".
inline std::string reason_of(const parse_result& r)
{
    if (const auto* rej = std::get_if<rejection>(&r)) {
        return std::string(to_string(rej->reason));
    }
    return "accepted";
}

} // namespace harbour::nmea::test
