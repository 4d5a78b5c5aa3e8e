// The test's WebSocket client (the only Beast translation unit of the suite).

#include "ws_client.hpp"

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility>: it comes first.
// clang-format off
#include <utility>
// clang-format on

#include <nlohmann/json.hpp>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <boost/beast/websocket.hpp>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace harbour::test {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;

struct ws_client::impl {
    asio::io_context io;
    websocket::stream<asio::ip::tcp::socket> ws{io};
    beast::flat_buffer buffer;
    mutable std::mutex m;
    mutable std::condition_variable cv;
    std::vector<std::string> frames;
    bool is_open = true;
    std::thread thread;

    // A batch (the server's push tick in one frame) is kept as its messages, one per frame, as
    // the page reads it. Under m.
    void add(std::string frame)
    {
        const auto j = nlohmann::json::parse(frame, nullptr, false);
        if (j.is_object() && j.value("type", "") == "batch" && j.contains("messages")
            && j["messages"].is_array()) {
            for (const auto& msg : j["messages"]) {
                frames.push_back(msg.dump());
            }
            return;
        }
        frames.push_back(std::move(frame));
    }

    void read()
    {
        ws.async_read(buffer, [this](beast::error_code ec, std::size_t) {
            std::lock_guard l(m);
            if (ec) {
                is_open = false;
                cv.notify_all();
                return;
            }
            add(beast::buffers_to_string(buffer.data()));
            buffer.consume(buffer.size());
            cv.notify_all();
            read();
        });
    }
};

ws_client::ws_client(unsigned short port)
    : impl_(std::make_unique<impl>())
{
    auto& m = *impl_;
    m.ws.next_layer().connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    m.ws.handshake("127.0.0.1:" + std::to_string(port), "/ws");
    m.ws.text(true);
    m.read();
    m.thread = std::thread([&m] { m.io.run(); });
}

ws_client::~ws_client()
{
    auto& m = *impl_;
    asio::post(m.io, [&m] {
        beast::error_code ec;
        m.ws.next_layer().close(ec);
    });
    m.thread.join();
}

void ws_client::send(std::string frame)
{
    auto& m = *impl_;
    // Written on the client's thread, so that it never overlaps the pending read's handler.
    asio::post(m.io, [&m, f = std::move(frame)] {
        beast::error_code ec;
        m.ws.write(asio::buffer(f), ec);
    });
}

std::vector<std::string> ws_client::received() const
{
    std::lock_guard l(impl_->m);
    return impl_->frames;
}

bool ws_client::open() const
{
    std::lock_guard l(impl_->m);
    return impl_->is_open;
}

std::optional<std::string> ws_client::wait_for(const std::function<bool(const std::string&)>& pred,
    std::chrono::milliseconds timeout, std::size_t from) const
{
    auto& m = *impl_;
    std::unique_lock l(m.m);
    std::size_t seen = from;
    std::optional<std::string> hit;
    m.cv.wait_for(l, timeout, [&] {
        for (; seen < m.frames.size(); ++seen) {
            if (pred(m.frames[seen])) {
                hit = m.frames[seen];
                return true;
            }
        }
        return !m.is_open;
    });
    return hit;
}

} // namespace harbour::test
