#include "harbour/ann/random.hpp"

#include <utility>

namespace harbour::ann {

double rng::uniform01()
{
    return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double rng::uniform(double lo, double hi)
{
    return lo + (hi - lo) * uniform01();
}

namespace {

// High and low 64 bits of the 128-bit product a·b, in portable arithmetic on 32-bit halves.
void multiply_128(std::uint64_t a, std::uint64_t b, std::uint64_t& hi, std::uint64_t& lo)
{
    const std::uint64_t a_lo = a & 0xffffffffu, a_hi = a >> 32;
    const std::uint64_t b_lo = b & 0xffffffffu, b_hi = b >> 32;
    const std::uint64_t p0 = a_lo * b_lo;
    const std::uint64_t p1 = a_lo * b_hi;
    const std::uint64_t p2 = a_hi * b_lo;
    const std::uint64_t p3 = a_hi * b_hi;
    const std::uint64_t mid = (p0 >> 32) + (p1 & 0xffffffffu) + (p2 & 0xffffffffu);
    lo = (mid << 32) | (p0 & 0xffffffffu);
    hi = p3 + (p1 >> 32) + (p2 >> 32) + (mid >> 32);
}

} // namespace

std::uint64_t rng::below(std::uint64_t n)
{
    // Lemire's multiply-and-shift ("Fast random integer generation in an interval", 2019): the
    // high word of x·n is uniform on [0, n) once the low words below 2⁶⁴ mod n are rejected; the
    // modulo is only computed in the rare case that the low word is small. Exact, no bias, and
    // no division per draw (the shuffle of every epoch draws one per sample).
    std::uint64_t hi = 0, lo = 0;
    multiply_128(engine_(), n, hi, lo);
    if (lo < n) {
        const std::uint64_t threshold = (0 - n) % n;
        while (lo < threshold) {
            multiply_128(engine_(), n, hi, lo);
        }
    }
    return hi;
}

void rng::shuffle(std::vector<std::size_t>& v)
{
    for (std::size_t i = v.size(); i > 1; --i) {
        const auto j = static_cast<std::size_t>(below(i));
        std::swap(v[i - 1], v[j]);
    }
}

} // namespace harbour::ann
