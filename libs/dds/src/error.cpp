#include "harbour/dds/error.hpp"

namespace harbour::dds {

namespace {
std::string describe(const char* call, dds_return_t code, const std::string& detail)
{
    std::string s = std::string(call) + ": " + dds_strretcode(code);
    if (!detail.empty()) {
        s += " (" + detail + ")";
    }
    return s;
}
} // namespace

error::error(const char* call, dds_return_t code, const std::string& detail)
    : std::runtime_error(describe(call, code, detail))
    , call_(call)
    , code_(code)
{
}

} // namespace harbour::dds
