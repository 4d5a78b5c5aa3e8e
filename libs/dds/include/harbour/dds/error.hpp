#pragma once
// Exceptions inside, codes at the C edge: every Cyclone call that returns a dds_return_t or a
// dds_entity_t goes through check(), which turns a negative value into a dds::error that names the
// call and carries Cyclone's own text for the code (dds_strretcode).

#include <dds/dds.h>

#include <stdexcept>
#include <string>

namespace harbour::dds {

// A failed Cyclone call. what() is "<call>: <dds_strretcode(code)>" plus an optional detail.
class error : public std::runtime_error {
public:
    error(const char* call, dds_return_t code, const std::string& detail = {});
    const std::string& call() const { return call_; }
    dds_return_t code() const { return code_; } // negative DDS_RETCODE_* value

private:
    std::string call_;
    dds_return_t code_;
};

// Returns rc unchanged when it is ≥ 0 (entities and counts are positive); throws dds::error
// naming `call` otherwise. `call` must be a string literal (it is not copied until thrown).
inline dds_return_t check(dds_return_t rc, const char* call)
{
    if (rc < 0) {
        throw error(call, rc);
    }
    return rc;
}

} // namespace harbour::dds
