#include "harbour/launch/placement.hpp"

#include "harbour/common/error.hpp"

#include <algorithm>
#include <sched.h>

namespace harbour::launch {

cpu_placement place_cosim(const std::string& policy, bool with_waves, std::vector<int> allowed)
{
    if (policy != "auto" && policy != "off") {
        throw common::input_error("--pin: expected auto or off, got '" + policy + "'");
    }
    cpu_placement p;
    std::sort(allowed.begin(), allowed.end());
    allowed.erase(std::unique(allowed.begin(), allowed.end()), allowed.end());
    if (policy == "off" || allowed.size() != 2) {
        return p;
    }
    const int a = allowed[0], b = allowed[1];
    p.plant = {a};
    p.logger = {b};
    if (with_waves) {
        p.wave = {a};
        p.commander = {b};
    } else {
        p.commander = {a};
    }
    return p;
}

std::vector<int> allowed_cpus()
{
    cpu_set_t set;
    CPU_ZERO(&set);
    std::vector<int> out;
    if (::sched_getaffinity(0, sizeof set, &set) != 0) {
        return out;
    }
    for (int c = 0; c < CPU_SETSIZE; ++c) {
        if (CPU_ISSET(c, &set)) {
            out.push_back(c);
        }
    }
    return out;
}

} // namespace harbour::launch
