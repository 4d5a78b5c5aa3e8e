#include "harbour/scenario/berths.hpp"

#include "draw.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"

#include <cmath>
#include <random>
#include <string>

namespace harbour::scenario {

namespace {

// The berths' generator seed: SEED through SplitMix64's finaliser after a fixed tag, a
// bijection of 64-bit integers (integer arithmetic only: the same on every platform). The start
// draw seeds its generator with SEED itself, so a berth and the start of the same index come
// from unrelated streams even when both were given the same SEED.
std::uint64_t berth_stream_seed(std::uint64_t seed)
{
    std::uint64_t z = seed ^ 0x6265727468730000ULL; // "berths\0\0"
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

} // namespace

berth_spec parse_berth_spec(std::string_view text)
{
    const std::string_view t = common::trim(text);
    const auto parts = common::split(t, ':');
    if (parts.empty() || parts.size() > 2 || parts[0] != "random") {
        throw common::input_error("--berths: expected random[:SEED] (berths from the scenario's "
                                  "[berths] box), got '"
            + std::string(t) + "'");
    }
    berth_spec spec;
    if (parts.size() == 2) {
        if (!detail::parse_unsigned(parts[1], spec.seed)) {
            throw common::input_error(
                "--berths: SEED must be an integer in [0, 18446744073709551615], got '"
                + std::string(parts[1]) + "'");
        }
        spec.seed_given = true;
    }
    return spec;
}

std::vector<berth> draw_berths(const berth_box& box, std::size_t n, std::uint64_t seed)
{
    detail::check_range(box.x_m, "berth box", "x");
    detail::check_range(box.y_m, "berth box", "y");
    detail::check_range(box.psi_rad, "berth box", "psi");
    std::mt19937_64 g(berth_stream_seed(seed));
    std::vector<berth> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        // Three draws per berth in this fixed order, whatever the ranges (see the header).
        berth b;
        b.x_m = detail::in_range(box.x_m, detail::unit_interval(g));
        b.y_m = detail::in_range(box.y_m, detail::unit_interval(g));
        b.psi_rad = detail::in_range(box.psi_rad, detail::unit_interval(g));
        out.push_back(b);
    }
    return out;
}

absolute_tolerance fraction_of(const berth& reference, double fraction)
{
    return {fraction * std::abs(reference.x_m), fraction * std::abs(reference.y_m),
        fraction * std::abs(reference.psi_rad)};
}

} // namespace harbour::scenario
