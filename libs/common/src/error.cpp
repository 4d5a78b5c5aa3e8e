#include "harbour/common/error.hpp"

namespace harbour::common {

namespace {
std::string format_config_error(const std::string& file, int line, const std::string& key,
                                const std::string& problem)
{
    // Built with append() only: GCC 12 warns falsely (-Wrestrict) on "literal" + string&&.
    std::string where = file;
    if (line > 0) {
        where.append(":").append(std::to_string(line));
    }
    if (!key.empty()) {
        where.append(": ").append(key);
    }
    where.append(": ").append(problem);
    return where;
}
} // namespace

config_error::config_error(const std::string& file, int line, const std::string& key,
                           const std::string& problem)
    : input_error(format_config_error(file, line, key, problem)), file_(file), line_(line),
      key_(key)
{
}

} // namespace harbour::common
