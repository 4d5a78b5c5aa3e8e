#pragma once
// The dashboard's HTTP + WebSocket edge, kept behind this small interface so that Boost.Beast
// (slow to compile) lives in one translation unit. GET serves static files from a directory;
// an upgrade request on /ws opens a page session. Every page message and every page open or
// close is handed to the callbacks on the server's own thread; send and broadcast may be called
// from any thread and never block (they queue the frame for that thread).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::dashboard {

using page_id = std::uint64_t;

struct http_callbacks {
    // A page connected; returns the frames to send to it first (e.g. hello).
    std::function<std::vector<std::string>(page_id)> on_open;
    // A text frame from a page, at most max_frame_bytes long. Longer frames go to on_oversized.
    std::function<void(page_id, std::string_view)> on_message;
    std::function<void(page_id, std::size_t bytes)> on_oversized;
    std::function<void(page_id)> on_close;
};

struct http_options {
    std::string address = "127.0.0.1"; // loopback unless asked otherwise
    unsigned short port = 8080; // 0: the kernel picks a free one (see http_server::port)
    std::string www_dir; // static files
    // A page frame longer than this is refused (on_oversized) without closing the page (bytes).
    std::size_t max_frame_bytes = 4096;
    // A frame longer than this closes the page: it is not even read into memory (bytes).
    std::size_t max_read_bytes = 65536;
};

class http_server {
public:
    // Binds and listens, then serves on a thread of its own. Throws std::runtime_error when the
    // address cannot be bound.
    http_server(http_options options, http_callbacks callbacks);
    ~http_server();
    http_server(const http_server&) = delete;
    http_server& operator=(const http_server&) = delete;

    unsigned short port() const;
    void send(page_id page, std::string frame);
    void broadcast(std::string frame);
    std::size_t pages() const;
    // Stops accepting, closes every page and joins the thread.
    void stop();

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::dashboard
