#include "harbour/common/error.hpp"
#include "harbour/nav_io/source_url.hpp"

#include <gtest/gtest.h>

#include <string>

namespace nav_io = harbour::nav_io;
using harbour::common::input_error;

namespace {

std::string message_of(const std::string& url)
{
    try {
        nav_io::parse_source_url(url);
    } catch (const input_error& e) {
        return e.what();
    }
    return "(no error)";
}

} // namespace

TEST(SourceUrl, ParsesEveryScheme)
{
    const auto tcp = std::get<nav_io::tcp_url>(nav_io::parse_source_url("tcp://10.0.0.5:10110"));
    EXPECT_EQ(tcp.host, "10.0.0.5");
    EXPECT_EQ(tcp.port, 10110u);
    const auto v6 = std::get<nav_io::tcp_url>(nav_io::parse_source_url("tcp://[::1]:2947"));
    EXPECT_EQ(v6.host, "::1");

    const auto any = std::get<nav_io::udp_url>(nav_io::parse_source_url("udp://:10110"));
    EXPECT_EQ(any.bind_address, "0.0.0.0");
    EXPECT_EQ(any.port, 10110u);
    const auto lo = std::get<nav_io::udp_url>(nav_io::parse_source_url("udp://127.0.0.1:2000"));
    EXPECT_EQ(lo.bind_address, "127.0.0.1");

    const auto s = std::get<nav_io::serial_url>(nav_io::parse_source_url("serial:/dev/ttyUSB0"));
    EXPECT_EQ(s.device, "/dev/ttyUSB0");
    EXPECT_EQ(s.baud, 4800u);
    const auto s2
        = std::get<nav_io::serial_url>(nav_io::parse_source_url("serial:/dev/ttyS1?baud=38400"));
    EXPECT_EQ(s2.baud, 38400u);

    const auto f = std::get<nav_io::file_url>(nav_io::parse_source_url("file:/tmp/a.log"));
    EXPECT_EQ(f.path, "/tmp/a.log");
    EXPECT_DOUBLE_EQ(f.rate, 1.0);
    const auto f0 = std::get<nav_io::file_url>(nav_io::parse_source_url("file:x.nmea?rate=0"));
    EXPECT_DOUBLE_EQ(f0.rate, 0.0);
    const auto f10 = std::get<nav_io::file_url>(nav_io::parse_source_url("file:x?rate=2.5"));
    EXPECT_DOUBLE_EQ(f10.rate, 2.5);

    EXPECT_EQ(nav_io::to_string(nav_io::parse_source_url("file:x?rate=2.5")), "file:x?rate=2.5");
    EXPECT_EQ(nav_io::to_string(nav_io::parse_source_url("tcp://[::1]:5")), "tcp://[::1]:5");

    const auto g = nav_io::parse_host_port("localhost:2947");
    EXPECT_EQ(g.host, "localhost");
    EXPECT_EQ(g.port, 2947u);
}

TEST(SourceUrl, ErrorsNameTheFlagTheTextAndTheChoices)
{
    EXPECT_EQ(message_of("foo://x"),
        "--nmea: unknown scheme 'foo' in 'foo://x' (tcp://, udp://, serial:, file:)");
    EXPECT_NE(message_of("/dev/ttyUSB0").find("no scheme"), std::string::npos);
    EXPECT_NE(message_of("serial:/dev/ttyUSB0?baud=4801").find("unsupported baud rate 4801"),
        std::string::npos);
    EXPECT_NE(message_of("serial:/dev/ttyUSB0?speed=4800").find("unknown option 'speed'"),
        std::string::npos);
    EXPECT_NE(message_of("tcp://host").find("HOST:PORT"), std::string::npos);
    EXPECT_NE(message_of("tcp://:10110").find("no host"), std::string::npos);
    EXPECT_NE(message_of("tcp://h:70000").find("port"), std::string::npos);
    EXPECT_NE(message_of("tcp://h:abc").find("port"), std::string::npos);
    EXPECT_NE(message_of("udp://:0").find("port"), std::string::npos);
    EXPECT_NE(message_of("file:a?rate=-1").find("rate must be"), std::string::npos);
    EXPECT_NE(message_of("file:a?rate=nan").find("rate"), std::string::npos);
    EXPECT_NE(message_of("file:").find("no path"), std::string::npos);
    EXPECT_NE(message_of("tcp://::1:5").find("brackets"), std::string::npos);
    EXPECT_THROW(nav_io::parse_host_port("2947", "--gpsd"), input_error);
    try {
        nav_io::parse_host_port("gpsd", "--gpsd");
    } catch (const input_error& e) {
        EXPECT_EQ(std::string(e.what()).rfind("--gpsd: ", 0), 0u) << e.what();
    }
}
