// Every byte source against a peer the test plays on loopback: what arrives, in which lines,
// with which status reports, and how fast stop() returns.

#include "harbour/common/error.hpp"
#include "harbour/nav_io/source.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <string>
#include <sys/socket.h>
#include <termios.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace nav_io = harbour::nav_io;
using namespace std::chrono_literals;

namespace {

// What a source delivered, with a wait for a condition on it (no polling loop).
class collector {
public:
    struct line {
        std::string text;
        harbour::nav::wall_time at;
    };

    nav_io::line_callback lines()
    {
        return [this](std::string_view text, harbour::nav::wall_time at) {
            std::lock_guard lock(mutex_);
            lines_.push_back({std::string(text), at});
            changed_.notify_all();
        };
    }
    nav_io::status_callback statuses()
    {
        return [this](const nav_io::source_status& s) {
            std::lock_guard lock(mutex_);
            statuses_.push_back(s);
            changed_.notify_all();
        };
    }

    bool wait_for(
        const std::function<bool(const collector&)>& done, std::chrono::milliseconds timeout = 5s)
    {
        std::unique_lock lock(mutex_);
        return changed_.wait_for(lock, timeout, [&] { return done(*this); });
    }
    bool wait_lines(std::size_t n, std::chrono::milliseconds timeout = 5s)
    {
        return wait_for([n](const collector& c) { return c.lines_.size() >= n; }, timeout);
    }
    bool wait_event(
        nav_io::source_event e, std::size_t n = 1, std::chrono::milliseconds timeout = 5s)
    {
        return wait_for([&](const collector& c) { return c.count_unlocked(e) >= n; }, timeout);
    }

    std::vector<line> all_lines() const
    {
        std::lock_guard lock(mutex_);
        return lines_;
    }
    std::vector<std::string> texts() const
    {
        std::lock_guard lock(mutex_);
        std::vector<std::string> t;
        for (const auto& l : lines_) {
            t.push_back(l.text);
        }
        return t;
    }
    std::vector<nav_io::source_status> all_statuses() const
    {
        std::lock_guard lock(mutex_);
        return statuses_;
    }
    std::size_t count(nav_io::source_event e) const
    {
        std::lock_guard lock(mutex_);
        return count_unlocked(e);
    }

private:
    std::size_t count_unlocked(nav_io::source_event e) const
    {
        std::size_t n = 0;
        for (const auto& s : statuses_) {
            n += s.event == e ? 1 : 0;
        }
        return n;
    }

    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::vector<line> lines_;
    std::vector<nav_io::source_status> statuses_;
};

std::string describe(const std::vector<nav_io::source_status>& ss)
{
    std::string out;
    for (const auto& s : ss) {
        out += std::string(nav_io::to_string(s.event)) + " | " + s.message + "\n";
    }
    return out;
}

sockaddr_in loopback(unsigned port)
{
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
}

// A listening TCP socket on 127.0.0.1 (port 0: any free one).
int listen_on(unsigned port)
{
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int on = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
    auto a = loopback(port);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 4) != 0) {
        ::close(fd);
        return -1;
    }
    return fd;
}

unsigned port_of(int fd)
{
    sockaddr_in a{};
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    return ntohs(a.sin_port);
}

int accept_within(int listener, std::chrono::milliseconds timeout)
{
    pollfd p{listener, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) != 1) {
        return -1;
    }
    return ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
}

void send_all(int fd, std::string_view text)
{
    while (!text.empty()) {
        const ssize_t n = ::send(fd, text.data(), text.size(), MSG_NOSIGNAL);
        ASSERT_GT(n, 0);
        text.remove_prefix(static_cast<std::size_t>(n));
    }
}

nav_io::source_options fast_retry()
{
    nav_io::source_options o;
    o.backoff_initial = 100ms;
    o.backoff_max = 400ms;
    return o;
}

std::chrono::milliseconds time_to_stop(nav_io::source& s)
{
    const auto t0 = std::chrono::steady_clock::now();
    s.stop();
    return std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::steady_clock::now() - t0);
}

} // namespace

TEST(TcpSource, ReconnectsAfterTheServerDropsAndReportsTheOutageOnce)
{
    int listener = listen_on(0);
    ASSERT_GE(listener, 0);
    const unsigned port = port_of(listener);
    collector got;
    auto src = nav_io::make_source(
        nav_io::tcp_url{"127.0.0.1", port}, got.lines(), got.statuses(), fast_retry());
    src->start();

    int conn = accept_within(listener, 5s);
    ASSERT_GE(conn, 0);
    send_all(conn, "$GPRMC,first*00\r\n$GPGGA,sec");
    send_all(conn, "ond*00\r\n$GPVTG,lost-with-the-connection");
    ASSERT_TRUE(got.wait_lines(2));
    ASSERT_TRUE(got.wait_event(nav_io::source_event::connected));

    // The server goes away altogether: the connection closes and reconnections are refused
    // for a while, which is several retries at 100–400 ms.
    ::close(conn);
    ::close(listener);
    ASSERT_TRUE(got.wait_event(nav_io::source_event::lost));
    std::this_thread::sleep_for(1200ms); // the outage the test stages, not a wait for data

    listener = listen_on(port);
    ASSERT_GE(listener, 0) << "port " << port << " taken meanwhile";
    conn = accept_within(listener, 5s);
    ASSERT_GE(conn, 0);
    send_all(conn, "$HEHDT,after*00\r\n");
    ASSERT_TRUE(got.wait_lines(3));
    ASSERT_TRUE(got.wait_event(nav_io::source_event::reconnected));

    EXPECT_LT(time_to_stop(*src), 500ms);
    ::close(conn);
    ::close(listener);

    const auto statuses = got.all_statuses();
    EXPECT_EQ(got.count(nav_io::source_event::connected), 1u) << describe(statuses);
    EXPECT_EQ(got.count(nav_io::source_event::lost), 1u) << describe(statuses);
    EXPECT_EQ(got.count(nav_io::source_event::reconnected), 1u) << describe(statuses);
    EXPECT_EQ(src->counters().outages.load(), 1u);
    for (const auto& s : statuses) {
        if (s.event == nav_io::source_event::reconnected) {
            EXPECT_NE(s.message.find("reconnected after 1."), std::string::npos) << s.message;
        }
    }
    const auto texts = got.texts();
    ASSERT_EQ(texts.size(), 3u);
    EXPECT_EQ(texts[0], "$GPRMC,first*00");
    EXPECT_EQ(texts[1], "$GPGGA,second*00");
    EXPECT_EQ(texts[2], "$HEHDT,after*00"); // the partial line before the drop is not glued on
}

TEST(TcpSource, ARefusedPortIsOneOutageAndStopIsPromptDuringTheBackOff)
{
    const int probe = listen_on(0);
    ASSERT_GE(probe, 0);
    const unsigned port = port_of(probe);
    ::close(probe); // nobody listens there now
    collector got;
    nav_io::source_options o;
    o.backoff_initial = 50ms;
    o.backoff_max = 5s;
    auto src
        = nav_io::make_source(nav_io::tcp_url{"127.0.0.1", port}, got.lines(), got.statuses(), o);
    src->start();
    ASSERT_TRUE(got.wait_event(nav_io::source_event::lost));
    std::this_thread::sleep_for(500ms); // retries at 50, 100, 200 ms, then in a 400 ms back-off
    EXPECT_LT(time_to_stop(*src), 200ms);
    EXPECT_EQ(got.count(nav_io::source_event::lost), 1u) << describe(got.all_statuses());
    EXPECT_EQ(got.count(nav_io::source_event::connected), 0u);
    EXPECT_NE(got.all_statuses().at(0).message.find("refused"), std::string::npos)
        << got.all_statuses().at(0).message;
}

TEST(UdpSource, DatagramsWithSeveralLinesAndAnOverlongOne)
{
    // A free port: bound once by the test, then released for the source.
    const int probe = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    auto a = loopback(0);
    ASSERT_EQ(::bind(probe, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    const unsigned port = port_of(probe);
    ::close(probe);

    collector got;
    nav_io::source_options o;
    o.max_line_bytes = 100;
    auto src
        = nav_io::make_source(nav_io::parse_source_url("udp://127.0.0.1:" + std::to_string(port)),
            got.lines(), got.statuses(), o);
    src->start();
    ASSERT_TRUE(got.wait_event(nav_io::source_event::connected));

    const int tx = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    auto to = loopback(port);
    const auto send = [&](const std::string& d) {
        ASSERT_EQ(::sendto(tx, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
            static_cast<ssize_t>(d.size()));
    };
    send("$GPRMC,1*00\r\n$GPGGA,2*00\r\n$GPVTG,3*00"); // the last line ends with the datagram
    send("$HEHDT,4*00\r\n");
    send(std::string(5000, 'x') + "\r\n$HEROT,5*00\r\n");
    ASSERT_TRUE(got.wait_lines(5));
    EXPECT_LT(time_to_stop(*src), 500ms);
    ::close(tx);

    const auto texts = got.texts();
    ASSERT_EQ(texts.size(), 5u);
    EXPECT_EQ(texts[0], "$GPRMC,1*00");
    EXPECT_EQ(texts[1], "$GPGGA,2*00");
    EXPECT_EQ(texts[2], "$GPVTG,3*00");
    EXPECT_EQ(texts[3], "$HEHDT,4*00");
    EXPECT_EQ(texts[4], "$HEROT,5*00");
    EXPECT_EQ(src->counters().overlong_dropped.load(), 1u);
    // The lines of one datagram share its receive time.
    const auto lines = got.all_lines();
    EXPECT_EQ(lines[0].at, lines[2].at);
}

TEST(SerialSource, ReadsAPseudoTerminalInRawModeAtTheAskedBaud)
{
    int master = -1;
    int slave = -1;
    char name[256] = {};
    ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
    // Canonical mode on the slave: a source that left it so would see lines only at LF and
    // with CR mapped; raw mode must take effect.
    collector got;
    auto src = nav_io::make_source(
        nav_io::parse_source_url(std::string("serial:") + name + "?baud=9600"), got.lines(),
        got.statuses(), fast_retry());
    src->start();
    ASSERT_TRUE(got.wait_event(nav_io::source_event::connected));

    termios tio{};
    ASSERT_EQ(::tcgetattr(slave, &tio), 0);
    EXPECT_EQ(tio.c_lflag & ICANON, 0u);
    EXPECT_EQ(tio.c_lflag & ECHO, 0u);
    EXPECT_EQ(tio.c_iflag & ICRNL, 0u);
    EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B9600));

    const std::string text = "$GPRMC,a*00\r\n$GPGGA,b*00\r\n$HEHDT,c";
    ASSERT_EQ(::write(master, text.data(), text.size()), static_cast<ssize_t>(text.size()));
    ASSERT_TRUE(got.wait_lines(2));
    ASSERT_EQ(::write(master, "*00\r\n", 5), 5);
    ASSERT_TRUE(got.wait_lines(3));
    const auto texts = got.texts();
    EXPECT_EQ(texts[0], "$GPRMC,a*00");
    EXPECT_EQ(texts[1], "$GPGGA,b*00");
    EXPECT_EQ(texts[2], "$HEHDT,c*00");

    // The device goes away (a USB adapter unplugged): one outage, retried quietly.
    ::close(slave);
    ::close(master);
    ASSERT_TRUE(got.wait_event(nav_io::source_event::lost));
    std::this_thread::sleep_for(600ms); // several reopen attempts
    EXPECT_LT(time_to_stop(*src), 500ms);
    EXPECT_EQ(got.count(nav_io::source_event::lost), 1u) << describe(got.all_statuses());
}

TEST(SerialSource, AMissingDeviceIsAnOutageNotAnError)
{
    collector got;
    auto src = nav_io::make_source(nav_io::parse_source_url("serial:/dev/harbour-no-such-tty"),
        got.lines(), got.statuses(), fast_retry());
    src->start();
    ASSERT_TRUE(got.wait_event(nav_io::source_event::lost));
    EXPECT_NE(got.all_statuses().at(0).message.find("No such file"), std::string::npos)
        << got.all_statuses().at(0).message;
    EXPECT_LT(time_to_stop(*src), 500ms);
}

// ---- file replay, on the real logs ----

namespace {

const std::string logs = HARBOUR_NAV_LOGS;

// hhmmss[.ss] as seconds of the day, or nullopt.
std::optional<double> hms(std::string_view f)
{
    if (f.size() < 6) {
        return std::nullopt;
    }
    for (int i = 0; i < 6; ++i) {
        if (f[static_cast<std::size_t>(i)] < '0' || f[static_cast<std::size_t>(i)] > '9') {
            return std::nullopt;
        }
    }
    const auto d = [&](std::size_t i) { return (f[i] - '0') * 10 + (f[i + 1] - '0'); };
    double s = d(0) * 3600.0 + d(2) * 60.0 + d(4);
    if (f.size() > 7 && f[6] == '.') {
        s += std::stod(std::string(f.substr(6)));
    }
    return s;
}

// The test's own sentence clock: the UTC field of RMC, GGA, ZDA (field 1) and GLL (field 5).
std::optional<double> test_time_of_day(std::string_view line)
{
    if (line.size() < 7 || line[0] != '$') {
        return std::nullopt;
    }
    const auto type = line.substr(3, 3);
    std::size_t field = 0;
    if (type == "RMC" || type == "GGA" || type == "ZDA") {
        field = 1;
    } else if (type == "GLL") {
        field = 5;
    } else {
        return std::nullopt;
    }
    std::size_t start = 0;
    for (std::size_t i = 0; i < field; ++i) {
        start = line.find(',', start);
        if (start == std::string_view::npos) {
            return std::nullopt;
        }
        ++start;
    }
    const auto end = line.find_first_of(",*", start);
    return hms(line.substr(start, end == std::string_view::npos ? end : end - start));
}

// The file's non-empty lines, CR dropped: what a replay must deliver.
std::vector<std::string> lines_of(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::vector<std::string> out;
    std::string l;
    while (std::getline(in, l)) {
        if (!l.empty() && l.back() == '\r') {
            l.pop_back();
        }
        if (!l.empty()) {
            out.push_back(l);
        }
    }
    return out;
}

// The span a replay at rate 1 takes: the sum of the forward steps between timed sentences
// that are not over the 10 s gap (backward steps and gaps go out at once).
double paced_span_s(const std::vector<std::string>& lines)
{
    std::optional<double> prev;
    double span = 0.0;
    for (const auto& l : lines) {
        const auto t = test_time_of_day(l);
        if (!t) {
            continue;
        }
        if (prev && *t >= *prev && *t - *prev <= 10.0) {
            span += *t - *prev;
        }
        prev = t;
    }
    return span;
}

#define SKIP_WITHOUT_LOGS()                                                                        \
    if (!std::filesystem::exists(logs)) {                                                          \
        GTEST_SKIP() << "the receiver logs are not at " << logs;                                   \
    }

double replay_wall_span_s(
    const std::string& name, double rate, std::size_t chunk, std::vector<std::string>* texts)
{
    collector got;
    nav_io::source_options o;
    o.read_chunk_bytes = chunk;
    o.seconds_of_day = test_time_of_day;
    auto src = nav_io::make_source(
        nav_io::file_url{logs + "/" + name, rate}, got.lines(), got.statuses(), o);
    src->start();
    EXPECT_TRUE(got.wait_event(nav_io::source_event::end_of_source, 1, 60s));
    src->stop();
    EXPECT_EQ(got.count(nav_io::source_event::lost), 0u);
    const auto lines = got.all_lines();
    std::optional<harbour::nav::wall_time> first;
    harbour::nav::wall_time last{};
    for (const auto& l : lines) {
        if (test_time_of_day(l.text)) {
            if (!first) {
                first = l.at;
            }
            last = l.at;
        }
    }
    if (texts) {
        *texts = got.texts();
    }
    return first ? std::chrono::duration<double>(last - *first).count() : 0.0;
}

} // namespace

TEST(FileSource, RateZeroDeliversEveryLineOfTheLogIntactAcrossSplitReads)
{
    SKIP_WITHOUT_LOGS();
    for (const char* name : {"gpsd_bundg_zeus_9.log", "gpsd_rst39.log"}) {
        std::vector<std::string> texts;
        const double span = replay_wall_span_s(name, 0.0, 7, &texts);
        EXPECT_EQ(texts, lines_of(logs + "/" + name)) << name;
        EXPECT_LT(span, 1.0) << name << ": rate 0 must not pace";
    }
}

TEST(FileSource, RateTenTakesATenthOfTheRecordedSpan)
{
    SKIP_WITHOUT_LOGS();
    for (const char* name : {"gpsd_saab-r4.log", "gpsd_humminbird-M37.log"}) {
        const auto expected = lines_of(logs + "/" + name);
        const double recorded = paced_span_s(expected);
        ASSERT_GT(recorded, 3.0) << name;
        std::vector<std::string> texts;
        const double wall = replay_wall_span_s(name, 10.0, 64, &texts);
        EXPECT_EQ(texts, expected) << name;
        EXPECT_NEAR(wall, recorded / 10.0, 0.3 * recorded / 10.0)
            << name << ": recorded " << recorded << " s";
    }
}

TEST(FileSource, StopIsPromptInTheMiddleOfASlowReplay)
{
    SKIP_WITHOUT_LOGS();
    collector got;
    nav_io::source_options o;
    o.seconds_of_day = test_time_of_day;
    auto src = nav_io::make_source(
        nav_io::file_url{logs + "/gpsd_saab-r4.log", 0.01}, got.lines(), got.statuses(), o);
    src->start();
    ASSERT_TRUE(got.wait_lines(8)); // past the first timed sentence, now waiting 100 s
    EXPECT_LT(time_to_stop(*src), 200ms);
    EXPECT_EQ(got.count(nav_io::source_event::end_of_source), 0u);
}

TEST(FileSource, UserErrorsAreInputErrors)
{
    EXPECT_THROW(nav_io::make_source(nav_io::file_url{"/nonexistent/harbour.log", 0.0}, {}, {}),
        harbour::common::input_error);
    // A paced replay without a sentence clock cannot be paced.
    EXPECT_THROW(nav_io::make_source(nav_io::file_url{"/dev/null", 1.0}, {}, {}),
        harbour::common::input_error);
}
