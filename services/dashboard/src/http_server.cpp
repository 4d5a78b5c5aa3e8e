// Every Boost.Beast line of the dashboard (one translation unit: Beast is slow to compile). One
// io_context on one thread: the acceptor, every HTTP request and every WebSocket page. Frames to
// pages are queued per page and written one at a time, so a slow page never blocks the others or
// the DDS side; a page whose queue grows past a bound is closed.

#include "harbour/dashboard/http_server.hpp"

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility>: it comes first.
// clang-format off
#include <utility>
// clang-format on

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <thread>

namespace harbour::dashboard {

namespace {
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

// Frames a page may have waiting before it is judged too slow and closed.
constexpr std::size_t max_queued_frames = 2048;

const char* mime_type(const std::filesystem::path& p)
{
    const std::string ext = p.extension().string();
    if (ext == ".html" || ext == ".htm") {
        return "text/html; charset=utf-8";
    }
    if (ext == ".js" || ext == ".mjs") {
        return "text/javascript; charset=utf-8";
    }
    if (ext == ".css") {
        return "text/css; charset=utf-8";
    }
    if (ext == ".json") {
        return "application/json";
    }
    if (ext == ".svg") {
        return "image/svg+xml";
    }
    if (ext == ".png") {
        return "image/png";
    }
    if (ext == ".ico") {
        return "image/x-icon";
    }
    return "application/octet-stream";
}

// The file under `root` a request target names, or empty when it names none (outside root, a
// directory without index.html, missing).
std::filesystem::path resolve(const std::filesystem::path& root, std::string_view target)
{
    namespace fs = std::filesystem;
    std::string path(target.substr(0, target.find_first_of("?#")));
    if (path.empty() || path[0] != '/' || path.find("..") != std::string::npos
        || path.find('\0') != std::string::npos) {
        return {};
    }
    fs::path p = root / fs::path(path.substr(1));
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
        p /= "index.html";
    }
    if (!fs::is_regular_file(p, ec)) {
        return {};
    }
    return p;
}

} // namespace

struct http_server::impl {
    http_options opt;
    http_callbacks cb;
    asio::io_context io;
    tcp::acceptor acceptor{io};
    std::thread thread;
    std::atomic<std::size_t> page_count{0};
    std::atomic<page_id> next_id{1};
    bool stopped = false;

    struct page : std::enable_shared_from_this<page> {
        impl& srv;
        page_id id;
        websocket::stream<beast::tcp_stream> ws;
        beast::flat_buffer buffer;
        std::deque<std::shared_ptr<const std::string>> queue;
        bool open = false;

        page(impl& s, page_id i, tcp::socket sock)
            : srv(s)
            , id(i)
            , ws(std::move(sock))
        {
        }

        void start(http::request<http::string_body> req)
        {
            ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
            ws.read_message_max(srv.opt.max_read_bytes);
            ws.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
                if (ec) {
                    return;
                }
                self->open = true;
                self->srv.pages.emplace(self->id, self);
                self->srv.page_count = self->srv.pages.size();
                if (self->srv.cb.on_open) {
                    for (auto& f : self->srv.cb.on_open(self->id)) {
                        self->push(std::make_shared<const std::string>(std::move(f)));
                    }
                }
                self->read();
            });
        }

        void read()
        {
            ws.async_read(buffer, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                if (ec) {
                    self->closed();
                    return;
                }
                std::string text = beast::buffers_to_string(self->buffer.data());
                self->buffer.consume(self->buffer.size());
                if (n > self->srv.opt.max_frame_bytes) {
                    if (self->srv.cb.on_oversized) {
                        self->srv.cb.on_oversized(self->id, n);
                    }
                } else if (self->srv.cb.on_message) {
                    self->srv.cb.on_message(self->id, text);
                }
                self->read();
            });
        }

        void push(std::shared_ptr<const std::string> frame)
        {
            if (!open) {
                return;
            }
            if (queue.size() >= max_queued_frames) {
                beast::get_lowest_layer(ws).close();
                return;
            }
            queue.push_back(std::move(frame));
            if (queue.size() == 1) {
                write();
            }
        }

        void write()
        {
            ws.text(true);
            ws.async_write(asio::buffer(*queue.front()),
                [self = shared_from_this()](beast::error_code ec, std::size_t) {
                    if (ec) {
                        self->closed();
                        return;
                    }
                    self->queue.pop_front();
                    if (!self->queue.empty()) {
                        self->write();
                    }
                });
        }

        void closed()
        {
            if (!open) {
                return;
            }
            open = false;
            queue.clear();
            srv.pages.erase(id);
            srv.page_count = srv.pages.size();
            if (srv.cb.on_close) {
                srv.cb.on_close(id);
            }
        }
    };

    // Touched on the io thread only.
    std::map<page_id, std::shared_ptr<page>> pages;

    struct request : std::enable_shared_from_this<request> {
        impl& srv;
        beast::tcp_stream stream;
        beast::flat_buffer buffer;
        http::request<http::string_body> req;
        std::shared_ptr<void> keep; // the response being written

        request(impl& s, tcp::socket sock)
            : srv(s)
            , stream(std::move(sock))
        {
        }

        void read()
        {
            stream.expires_after(std::chrono::seconds(30));
            req = {};
            http::async_read(stream, buffer, req,
                [self = shared_from_this()](beast::error_code ec, std::size_t) {
                    if (ec) {
                        return;
                    }
                    self->handle();
                });
        }

        template <class Body> void reply(http::response<Body>&& res)
        {
            auto sp = std::make_shared<http::response<Body>>(std::move(res));
            keep = sp;
            http::async_write(stream, *sp,
                [self = shared_from_this(), close = sp->need_eof()](
                    beast::error_code ec, std::size_t) {
                    self->keep.reset();
                    if (ec || close) {
                        beast::error_code ignored;
                        self->stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
                        return;
                    }
                    self->read();
                });
        }

        void error(http::status st, std::string_view what)
        {
            http::response<http::string_body> res{st, req.version()};
            res.set(http::field::content_type, "text/plain; charset=utf-8");
            res.keep_alive(req.keep_alive());
            res.body() = std::string(what) + "\n";
            res.prepare_payload();
            reply(std::move(res));
        }

        void handle()
        {
            if (websocket::is_upgrade(req)) {
                if (req.target() != "/ws") {
                    error(http::status::not_found, "WebSocket endpoint is /ws");
                    return;
                }
                stream.expires_never();
                const page_id id = srv.next_id++;
                std::make_shared<page>(srv, id, stream.release_socket())->start(std::move(req));
                return;
            }
            if (req.method() != http::verb::get && req.method() != http::verb::head) {
                error(http::status::method_not_allowed, "only GET");
                return;
            }
            const auto file = resolve(
                srv.opt.www_dir, std::string_view(req.target().data(), req.target().size()));
            if (file.empty()) {
                error(http::status::not_found, "not found");
                return;
            }
            http::file_body::value_type body;
            beast::error_code ec;
            body.open(file.c_str(), beast::file_mode::scan, ec);
            if (ec) {
                error(http::status::not_found, "not found");
                return;
            }
            const auto size = body.size();
            if (req.method() == http::verb::head) {
                http::response<http::empty_body> res{http::status::ok, req.version()};
                res.set(http::field::content_type, mime_type(file));
                res.content_length(size);
                res.keep_alive(req.keep_alive());
                reply(std::move(res));
                return;
            }
            http::response<http::file_body> res{std::piecewise_construct,
                std::make_tuple(std::move(body)), std::make_tuple(http::status::ok, req.version())};
            res.set(http::field::content_type, mime_type(file));
            res.set(http::field::cache_control, "no-cache");
            res.content_length(size);
            res.keep_alive(req.keep_alive());
            reply(std::move(res));
        }
    };

    void accept()
    {
        acceptor.async_accept([this](beast::error_code ec, tcp::socket sock) {
            if (ec) {
                return; // closed by stop()
            }
            std::make_shared<request>(*this, std::move(sock))->read();
            accept();
        });
    }
};

http_server::http_server(http_options options, http_callbacks callbacks)
    : impl_(std::make_unique<impl>())
{
    auto& m = *impl_;
    m.opt = std::move(options);
    m.cb = std::move(callbacks);
    boost::system::error_code ec;
    const auto addr = asio::ip::make_address(m.opt.address, ec);
    if (ec) {
        throw std::runtime_error("--http: '" + m.opt.address + "' is not an IP address");
    }
    const tcp::endpoint ep(addr, m.opt.port);
    m.acceptor.open(ep.protocol(), ec);
    if (!ec) {
        m.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
        m.acceptor.bind(ep, ec);
    }
    if (!ec) {
        m.acceptor.listen(asio::socket_base::max_listen_connections, ec);
    }
    if (ec) {
        throw std::runtime_error("cannot listen on " + m.opt.address + ":"
            + std::to_string(m.opt.port) + ": " + ec.message());
    }
    m.accept();
    m.thread = std::thread([&m] { m.io.run(); });
}

http_server::~http_server()
{
    stop();
}

unsigned short http_server::port() const
{
    boost::system::error_code ec;
    const auto ep = impl_->acceptor.local_endpoint(ec);
    return ec ? impl_->opt.port : ep.port();
}

void http_server::send(page_id page, std::string frame)
{
    auto f = std::make_shared<const std::string>(std::move(frame));
    asio::post(impl_->io, [m = impl_.get(), page, f] {
        if (auto it = m->pages.find(page); it != m->pages.end()) {
            it->second->push(f);
        }
    });
}

void http_server::broadcast(std::string frame)
{
    auto f = std::make_shared<const std::string>(std::move(frame));
    asio::post(impl_->io, [m = impl_.get(), f] {
        for (auto& [id, p] : m->pages) {
            p->push(f);
        }
    });
}

std::size_t http_server::pages() const
{
    return impl_->page_count.load();
}

void http_server::stop()
{
    auto& m = *impl_;
    if (m.stopped) {
        return;
    }
    m.stopped = true;
    asio::post(m.io, [&m] {
        boost::system::error_code ec;
        m.acceptor.close(ec);
        for (auto& [id, p] : m.pages) {
            beast::get_lowest_layer(p->ws).close();
        }
    });
    // Give open sockets a moment to close, then stop whatever is still pending.
    std::thread stopper([&m] {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        m.io.stop();
    });
    if (m.thread.joinable()) {
        m.thread.join();
    }
    stopper.join();
}

} // namespace harbour::dashboard
