#include "harbour/scenario/starts.hpp"

#include "draw.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"

#include <random>
#include <string>

namespace harbour::scenario {

namespace {

constexpr std::size_t max_starts = 1'000'000;
constexpr std::string_view usage = "expected random:N[:SEED] (N starts from the scenario's "
                                   "[starts] box, SEED default the scenario's seed), got '";

[[noreturn]] void refuse(const std::string& problem)
{
    throw common::input_error("--starts: " + problem);
}

} // namespace

start_spec parse_start_spec(std::string_view text)
{
    const std::string_view t = common::trim(text);
    const auto parts = common::split(t, ':');
    if (parts.size() < 2 || parts.size() > 3 || parts[0] != "random") {
        refuse(std::string(usage).append(t).append("'"));
    }
    start_spec spec;
    std::uint64_t n = 0;
    if (!detail::parse_unsigned(parts[1], n) || n < 1 || n > max_starts) {
        refuse("N must be an integer in [1, " + std::to_string(max_starts) + "], got '"
            + std::string(parts[1]) + "'");
    }
    spec.count = static_cast<std::size_t>(n);
    if (parts.size() == 3) {
        if (!detail::parse_unsigned(parts[2], spec.seed)) {
            refuse("SEED must be an integer in [0, 18446744073709551615], got '"
                + std::string(parts[2]) + "'");
        }
        spec.seed_given = true;
    }
    return spec;
}

std::vector<dynamics::state> draw_starts(const start_box& box, std::size_t n, std::uint64_t seed)
{
    detail::check_range(box.x_m, "start box", "x");
    detail::check_range(box.y_m, "start box", "y");
    detail::check_range(box.psi_rad, "start box", "psi");
    detail::check_range(box.u_mps, "start box", "u");
    std::mt19937_64 g(seed);
    std::vector<dynamics::state> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        // Four draws per start in this fixed order, whatever the ranges (see the header).
        dynamics::state s;
        s.x = detail::in_range(box.x_m, detail::unit_interval(g));
        s.y = detail::in_range(box.y_m, detail::unit_interval(g));
        s.psi = detail::in_range(box.psi_rad, detail::unit_interval(g));
        s.u = detail::in_range(box.u_mps, detail::unit_interval(g));
        out.push_back(s);
    }
    return out;
}

} // namespace harbour::scenario
