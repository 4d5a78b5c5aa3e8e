#include "harbour/scenario/starts.hpp"

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <random>
#include <string>
#include <system_error>

namespace harbour::scenario {

namespace {

constexpr std::size_t max_starts = 1'000'000;
constexpr std::string_view usage = "expected random:N[:SEED] (N starts from the scenario's "
                                   "[starts] box, SEED default the scenario's seed), got '";

// The unsigned integer spelt by all of `text` (digits only: no sign, no blanks), if any.
bool parse_unsigned(std::string_view text, std::uint64_t& out)
{
    if (text.empty()) {
        return false;
    }
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
    return ec == std::errc() && end == text.data() + text.size();
}

[[noreturn]] void refuse(const std::string& problem)
{
    throw common::input_error("--starts: " + problem);
}

// The top 53 bits of one 64-bit draw as k · 2^−53, k in [0, 2^53): every double in [0, 1) on
// that grid, exactly, with no library distribution (whose algorithm each library chooses).
double unit_interval(std::mt19937_64& g)
{
    return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

// r in [0, 1) onto [min, max]. Centre and half-width are taken from the halves so that no
// finite range overflows; every product by 0.5 or 2 is exact, so a compiler that fuses a
// multiply-add gets the same bits, and std::fma rounds once on every platform. The clamp keeps
// that one rounding inside the range.
double in_range(const range& g, double r)
{
    const double centre = 0.5 * g.min + 0.5 * g.max;
    const double half = 0.5 * g.max - 0.5 * g.min;
    return std::clamp(std::fma(2.0 * r - 1.0, half, centre), g.min, g.max);
}

void check(const range& g, const char* what)
{
    if (!std::isfinite(g.min) || !std::isfinite(g.max) || g.min > g.max) {
        throw common::domain_error(std::string("start box: ") + what
            + ": expected finite min <= max, got [" + std::to_string(g.min) + ", "
            + std::to_string(g.max) + "]");
    }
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
    if (!parse_unsigned(parts[1], n) || n < 1 || n > max_starts) {
        refuse("N must be an integer in [1, " + std::to_string(max_starts) + "], got '"
            + std::string(parts[1]) + "'");
    }
    spec.count = static_cast<std::size_t>(n);
    if (parts.size() == 3) {
        if (!parse_unsigned(parts[2], spec.seed)) {
            refuse("SEED must be an integer in [0, 18446744073709551615], got '"
                + std::string(parts[2]) + "'");
        }
        spec.seed_given = true;
    }
    return spec;
}

std::vector<dynamics::state> draw_starts(const start_box& box, std::size_t n, std::uint64_t seed)
{
    check(box.x_m, "x");
    check(box.y_m, "y");
    check(box.psi_rad, "psi");
    check(box.u_mps, "u");
    std::mt19937_64 g(seed);
    std::vector<dynamics::state> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        // Four draws per start in this fixed order, whatever the ranges (see the header).
        dynamics::state s;
        s.x = in_range(box.x_m, unit_interval(g));
        s.y = in_range(box.y_m, unit_interval(g));
        s.psi = in_range(box.psi_rad, unit_interval(g));
        s.u = in_range(box.u_mps, unit_interval(g));
        out.push_back(s);
    }
    return out;
}

} // namespace harbour::scenario
