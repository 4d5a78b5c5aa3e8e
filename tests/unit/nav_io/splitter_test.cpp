#include "harbour/nav_io/line_splitter.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using harbour::nav_io::line_splitter;

namespace {

std::vector<std::string> split_in_chunks(
    line_splitter& s, const std::string& text, std::size_t chunk)
{
    std::vector<std::string> out;
    for (std::size_t i = 0; i < text.size(); i += chunk) {
        s.feed(std::string_view(text).substr(i, chunk),
            [&](std::string_view l) { out.emplace_back(l); });
    }
    return out;
}

} // namespace

TEST(LineSplitter, CutsAtLfAndCrLfWhateverTheChunks)
{
    const std::string text = "$GPRMC,1*00\r\n$GPGGA,2*00\n\r\n\n$HEHDT,3*00\r\n";
    for (std::size_t chunk = 1; chunk <= text.size(); ++chunk) {
        line_splitter s(80);
        const auto lines = split_in_chunks(s, text, chunk);
        ASSERT_EQ(lines.size(), 3u) << "chunk " << chunk;
        EXPECT_EQ(lines[0], "$GPRMC,1*00");
        EXPECT_EQ(lines[1], "$GPGGA,2*00");
        EXPECT_EQ(lines[2], "$HEHDT,3*00");
        EXPECT_EQ(s.lines(), 3u);
    }
}

TEST(LineSplitter, DropsAndCountsLinesOverTheBound)
{
    const std::string ok(10, 'a');
    const std::string crlf_ok = std::string(10, 'b') + "\r"; // the CR does not count
    const std::string too_long(11, 'c');
    const std::string garbage(100000, 'x');
    const std::string text
        = ok + "\n" + crlf_ok + "\n" + too_long + "\n" + garbage + "\n" + ok + "\n" + garbage;
    line_splitter s(10);
    const auto lines = split_in_chunks(s, text, 333);
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[0], ok);
    EXPECT_EQ(lines[1], std::string(10, 'b'));
    EXPECT_EQ(lines[2], ok);
    EXPECT_EQ(s.overlong_dropped(), 2u);
    std::vector<std::string> tail;
    s.flush([&](std::string_view l) { tail.emplace_back(l); });
    EXPECT_TRUE(tail.empty());
    EXPECT_EQ(s.overlong_dropped(), 3u); // the unterminated garbage at the end
}

TEST(LineSplitter, FlushEndsAPartialLineAndResetForgetsIt)
{
    line_splitter s(80);
    std::vector<std::string> out;
    const auto take = [&](std::string_view l) { out.emplace_back(l); };
    s.feed("abc", take);
    s.flush(take);
    s.feed("partial", take);
    s.reset();
    s.feed("def\n", take);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0], "abc");
    EXPECT_EQ(out[1], "def");
}
