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

std::uint64_t rng::below(std::uint64_t n)
{
    // 2⁶⁴ mod n values would make the low residues more likely; reject the lowest `skip`
    // outputs so that the accepted range holds a whole number of copies of [0, n).
    const std::uint64_t skip = (0 - n) % n;
    std::uint64_t x = engine_();
    while (x < skip) {
        x = engine_();
    }
    return x % n;
}

void rng::shuffle(std::vector<std::size_t>& v)
{
    for (std::size_t i = v.size(); i > 1; --i) {
        const auto j = static_cast<std::size_t>(below(i));
        std::swap(v[i - 1], v[j]);
    }
}

} // namespace harbour::ann
