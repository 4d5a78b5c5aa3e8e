#pragma once
// Where harbour-nav reads NMEA 0183 text from, as the user writes it on the command line:
//   tcp://HOST:PORT            a TCP client (a multiplexer, a chartplotter's NMEA server)
//   udp://:PORT, udp://ADDR:PORT   datagrams received on PORT (all addresses, or ADDR only)
//   serial:/dev/ttyUSB0[?baud=4800]   a serial port in raw mode (4800 baud unless told)
//   file:PATH[?rate=R]          a recorded log replayed at R times its speed (1 unless told;
//                               0: as fast as it can be read)
// and gpsd's address (--gpsd HOST:PORT).

#include <string>
#include <string_view>
#include <variant>

namespace harbour::nav_io {

struct tcp_url {
    std::string host;
    unsigned port = 0;
};

struct udp_url {
    std::string bind_address; // numeric or a name; "0.0.0.0" (every interface) when omitted
    unsigned port = 0;
};

struct serial_url {
    std::string device;
    unsigned baud = 4800; // one of serial_bauds
};

struct file_url {
    std::string path;
    double rate = 1.0; // replay speed relative to the recording (-); 0: unpaced
};

using source_url = std::variant<tcp_url, udp_url, serial_url, file_url>;

// The baud rates a serial source accepts (bit/s): NMEA 0183 (4800), NMEA 0183-HS (38400) and
// the common settings of GNSS receivers.
inline constexpr unsigned serial_bauds[] = {4800, 9600, 19200, 38400, 57600, 115200};

// Parses `text`; `what` names the flag in the messages ("--nmea"). Throws common::input_error,
// e.g. "--nmea: unknown scheme 'foo' in 'foo://x' (tcp://, udp://, serial:, file:)".
source_url parse_source_url(std::string_view text, std::string_view what = "--nmea");

// HOST:PORT (gpsd's address; [v6]:PORT accepted). Throws common::input_error naming `what`.
tcp_url parse_host_port(std::string_view text, std::string_view what = "--gpsd");

// The URL written back ("tcp://10.0.0.5:10110"), for log lines.
std::string to_string(const source_url& url);

} // namespace harbour::nav_io
