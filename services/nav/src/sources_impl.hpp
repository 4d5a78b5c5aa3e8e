#pragma once
// The concrete sources behind make_source(), and small descriptor helpers they share.

#include "harbour/nav_io/source.hpp"

#include <string>

namespace harbour::nav_io::detail {

// Closes a file descriptor when it goes out of scope.
class unique_fd {
public:
    unique_fd() = default;
    explicit unique_fd(int fd)
        : fd_(fd)
    {
    }
    ~unique_fd() { reset(); }
    unique_fd(unique_fd&& o) noexcept
        : fd_(o.release())
    {
    }
    unique_fd& operator=(unique_fd&& o) noexcept
    {
        if (this != &o) {
            reset(o.release());
        }
        return *this;
    }
    unique_fd(const unique_fd&) = delete;
    unique_fd& operator=(const unique_fd&) = delete;

    int get() const { return fd_; }
    explicit operator bool() const { return fd_ >= 0; }
    int release()
    {
        const int fd = fd_;
        fd_ = -1;
        return fd;
    }
    void reset(int fd = -1);

private:
    int fd_ = -1;
};

// strerror(err) as a std::string, thread-safely.
std::string error_text(int err);

// A byte stream that is opened, read until it fails, and opened again after a back-off (TCP, a
// serial port): the loop and the outage reports are here, how to open is the subclass's.
class stream_source : public source {
protected:
    using source::source;
    // Opens the stream, or returns none with `reason` said (the outage report).
    virtual unique_fd open_once(std::string& reason) = 0;
    // What a read of 0 bytes (end of stream) means here: "closed by the peer", ...
    virtual const char* end_of_stream() const = 0;

private:
    void run() final;
};

std::unique_ptr<source> make_tcp_source(
    const tcp_url& url, line_callback on_line, status_callback on_status, source_options o);
std::unique_ptr<source> make_udp_source(
    const udp_url& url, line_callback on_line, status_callback on_status, source_options o);
std::unique_ptr<source> make_serial_source(
    const serial_url& url, line_callback on_line, status_callback on_status, source_options o);
std::unique_ptr<source> make_file_source(
    const file_url& url, line_callback on_line, status_callback on_status, source_options o);

} // namespace harbour::nav_io::detail
