// serial:DEVICE[?baud=B]: a serial port in raw mode (8N1, no flow control), reopened when it
// fails (a USB adapter unplugged and plugged back).

#include "sources_impl.hpp"

#include <cerrno>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

namespace harbour::nav_io::detail {

namespace {

speed_t speed_of(unsigned baud)
{
    switch (baud) {
    case 4800:
        return B4800;
    case 9600:
        return B9600;
    case 19200:
        return B19200;
    case 38400:
        return B38400;
    case 57600:
        return B57600;
    case 115200:
        return B115200;
    default:
        return B0; // parse_source_url accepts only the rates above
    }
}

class serial_source final : public stream_source {
public:
    serial_source(
        const serial_url& url, line_callback on_line, status_callback on_status, source_options o)
        : stream_source(
            to_string(source_url{url}), std::move(on_line), std::move(on_status), std::move(o))
        , url_(url)
    {
    }
    ~serial_source() override { stop(); }

private:
    unique_fd open_once(std::string& reason) override
    {
        // O_NOCTTY: a receiver's port must never become this process's controlling terminal.
        unique_fd fd(::open(url_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
        if (!fd) {
            reason = "cannot open: " + error_text(errno);
            return {};
        }
        termios tio{};
        if (::tcgetattr(fd.get(), &tio) != 0) {
            reason = "not a terminal: " + error_text(errno);
            return {};
        }
        ::cfmakeraw(&tio);
        tio.c_cflag |= CLOCAL | CREAD;
        tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
        tio.c_cflag = (tio.c_cflag & ~CSIZE) | CS8;
        tio.c_cc[VMIN] = 1;
        tio.c_cc[VTIME] = 0;
        const speed_t speed = speed_of(url_.baud);
        if (speed == B0 || ::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0) {
            reason = "cannot set " + std::to_string(url_.baud) + " baud";
            return {};
        }
        if (::tcsetattr(fd.get(), TCSANOW, &tio) != 0) {
            reason = "cannot configure the port: " + error_text(errno);
            return {};
        }
        // Whatever sat in the driver's buffer was sent before the port was set up.
        ::tcflush(fd.get(), TCIFLUSH);
        return fd;
    }

    const char* end_of_stream() const override { return "device hung up"; }

    serial_url url_;
};

} // namespace

std::unique_ptr<source> make_serial_source(
    const serial_url& url, line_callback on_line, status_callback on_status, source_options o)
{
    return std::make_unique<serial_source>(
        url, std::move(on_line), std::move(on_status), std::move(o));
}

} // namespace harbour::nav_io::detail
