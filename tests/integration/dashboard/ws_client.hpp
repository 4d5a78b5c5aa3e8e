#pragma once
// A page stand-in for the dashboard tests: one WebSocket connection on a thread of its own that
// keeps every text frame it receives. Beast lives in ws_client.cpp only.

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace harbour::test {

class ws_client {
public:
    // Connects to ws://127.0.0.1:<port>/ws. Throws std::runtime_error when it cannot.
    explicit ws_client(unsigned short port);
    ~ws_client();
    ws_client(const ws_client&) = delete;
    ws_client& operator=(const ws_client&) = delete;

    void send(std::string frame);
    // Every frame received so far, in order.
    std::vector<std::string> received() const;
    // Waits until a frame received after index `from` satisfies `pred`; that frame, or nullopt.
    std::optional<std::string> wait_for(const std::function<bool(const std::string&)>& pred,
        std::chrono::milliseconds timeout, std::size_t from = 0) const;
    bool open() const;

private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace harbour::test
