#include "draw.hpp"

#include "harbour/common/error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

namespace harbour::scenario::detail {

bool parse_unsigned(std::string_view text, std::uint64_t& out)
{
    if (text.empty()) {
        return false;
    }
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
    return ec == std::errc() && end == text.data() + text.size();
}

double unit_interval(std::mt19937_64& g)
{
    return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

// Centre and half-width are taken from the halves so that no finite range overflows; every
// product by 0.5 or 2 is exact, so a compiler that fuses a multiply-add gets the same bits, and
// std::fma rounds once on every platform. The clamp keeps that one rounding inside the range.
double in_range(const range& g, double r)
{
    const double centre = 0.5 * g.min + 0.5 * g.max;
    const double half = 0.5 * g.max - 0.5 * g.min;
    return std::clamp(std::fma(2.0 * r - 1.0, half, centre), g.min, g.max);
}

void check_range(const range& g, const char* box, const char* what)
{
    if (!std::isfinite(g.min) || !std::isfinite(g.max) || g.min > g.max) {
        throw common::domain_error(std::string(box) + ": " + what
            + ": expected finite min <= max, got [" + std::to_string(g.min) + ", "
            + std::to_string(g.max) + "]");
    }
}

} // namespace harbour::scenario::detail
