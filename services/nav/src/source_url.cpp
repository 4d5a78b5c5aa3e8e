#include "harbour/nav_io/source_url.hpp"

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"

#include <algorithm>
#include <iterator>

namespace harbour::nav_io {

namespace {

constexpr std::string_view schemes = "(tcp://, udp://, serial:, file:)";

[[noreturn]] void fail(std::string_view what, std::string_view text, std::string_view problem)
{
    std::string msg(what);
    msg.append(": ").append(problem).append(" in '").append(text).append("'");
    throw common::input_error(msg);
}

bool starts_with(std::string_view text, std::string_view prefix)
{
    return text.substr(0, prefix.size()) == prefix;
}

// "HOST:PORT" with HOST possibly empty (allow_empty_host) or "[v6]".
tcp_url split_host_port(
    std::string_view hp, std::string_view text, std::string_view what, bool allow_empty_host)
{
    tcp_url out;
    std::string_view host;
    std::string_view port;
    if (starts_with(hp, "[")) {
        const auto close = hp.find(']');
        if (close == std::string_view::npos || close + 1 >= hp.size() || hp[close + 1] != ':') {
            fail(what, text, "expected [ADDRESS]:PORT");
        }
        host = hp.substr(1, close - 1);
        port = hp.substr(close + 2);
    } else {
        const auto colon = hp.rfind(':');
        if (colon == std::string_view::npos) {
            fail(what, text, "expected HOST:PORT (no ':PORT')");
        }
        host = hp.substr(0, colon);
        port = hp.substr(colon + 1);
        if (host.find(':') != std::string_view::npos) {
            fail(what, text, "an IPv6 address needs brackets, [ADDRESS]:PORT");
        }
    }
    if (host.empty() && !allow_empty_host) {
        fail(what, text, "no host before ':PORT'");
    }
    if (port.empty()) {
        fail(what, text, "no port after ':'");
    }
    out.host = std::string(host);
    out.port = static_cast<unsigned>(common::parse_integer(
        port, std::string(what) + " '" + std::string(text) + "': port", 1, 65535));
    return out;
}

// Splits "PATH?key=value" into the path and the one option it may carry.
struct path_query {
    std::string_view path;
    std::string_view key;
    std::string_view value;
    bool has_query = false;
};

path_query split_query(std::string_view rest, std::string_view text, std::string_view what,
    std::string_view allowed_key)
{
    path_query q;
    const auto mark = rest.find('?');
    q.path = rest.substr(0, mark);
    if (mark == std::string_view::npos) {
        return q;
    }
    const auto query = rest.substr(mark + 1);
    const auto eq = query.find('=');
    if (eq == std::string_view::npos) {
        fail(what, text, "expected ?" + std::string(allowed_key) + "=VALUE");
    }
    q.key = query.substr(0, eq);
    q.value = query.substr(eq + 1);
    q.has_query = true;
    if (q.key != allowed_key) {
        fail(what, text,
            "unknown option '" + std::string(q.key) + "' (only '" + std::string(allowed_key)
                + "')");
    }
    if (q.value.find_first_of("&?") != std::string_view::npos) {
        fail(what, text, "only one option, ?" + std::string(allowed_key) + "=VALUE");
    }
    return q;
}

} // namespace

source_url parse_source_url(std::string_view text, std::string_view what)
{
    const std::string where = std::string(what) + " '" + std::string(text) + "'";
    if (starts_with(text, "tcp://")) {
        return split_host_port(text.substr(6), text, what, false);
    }
    if (starts_with(text, "udp://")) {
        const auto hp = split_host_port(text.substr(6), text, what, true);
        return udp_url{hp.host.empty() ? std::string("0.0.0.0") : hp.host, hp.port};
    }
    if (starts_with(text, "serial:")) {
        const auto q = split_query(text.substr(7), text, what, "baud");
        if (q.path.empty()) {
            fail(what, text, "no device after 'serial:'");
        }
        serial_url s{std::string(q.path), 4800};
        if (q.has_query) {
            const auto baud = common::parse_integer(q.value, where + ": baud", 1, 10'000'000);
            const auto* it = std::find(std::begin(serial_bauds), std::end(serial_bauds), baud);
            if (it == std::end(serial_bauds)) {
                fail(what, text,
                    "unsupported baud rate " + std::to_string(baud)
                        + " (4800, 9600, 19200, 38400, 57600, 115200)");
            }
            s.baud = *it;
        }
        return s;
    }
    if (starts_with(text, "file:")) {
        const auto q = split_query(text.substr(5), text, what, "rate");
        if (q.path.empty()) {
            fail(what, text, "no path after 'file:'");
        }
        file_url f{std::string(q.path), 1.0};
        if (q.has_query) {
            f.rate = common::parse_number(q.value, where + ": rate");
            if (f.rate < 0.0) {
                fail(what, text, "rate must be ≥ 0 (0: as fast as possible)");
            }
        }
        return f;
    }
    const auto sep = text.find(':');
    if (sep == std::string_view::npos || sep == 0) {
        std::string msg(what);
        msg.append(": no scheme in '").append(text).append("' ").append(schemes);
        throw common::input_error(msg);
    }
    std::string msg(what);
    msg.append(": unknown scheme '")
        .append(text.substr(0, sep))
        .append("' in '")
        .append(text)
        .append("' ")
        .append(schemes);
    throw common::input_error(msg);
}

tcp_url parse_host_port(std::string_view text, std::string_view what)
{
    return split_host_port(text, text, what, false);
}

std::string to_string(const source_url& url)
{
    struct visitor {
        static std::string host(const std::string& h)
        {
            return h.find(':') != std::string::npos ? "[" + h + "]" : h;
        }
        std::string operator()(const tcp_url& u) const
        {
            return "tcp://" + host(u.host) + ":" + std::to_string(u.port);
        }
        std::string operator()(const udp_url& u) const
        {
            return "udp://" + host(u.bind_address) + ":" + std::to_string(u.port);
        }
        std::string operator()(const serial_url& u) const
        {
            return "serial:" + u.device + "?baud=" + std::to_string(u.baud);
        }
        std::string operator()(const file_url& u) const
        {
            std::string r = std::to_string(u.rate);
            r.erase(r.find_last_not_of('0') + 1);
            if (!r.empty() && r.back() == '.') {
                r.pop_back();
            }
            return "file:" + u.path + "?rate=" + r;
        }
    };
    return std::visit(visitor{}, url);
}

} // namespace harbour::nav_io
