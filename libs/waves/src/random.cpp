#include "harbour/waves/random.hpp"

namespace harbour::waves {

namespace {

std::uint64_t splitmix64(std::uint64_t& x)
{
    x += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = x;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

constexpr std::uint64_t rotl(std::uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

} // namespace

random_source::random_source(std::uint64_t seed)
{
    // splitmix64 spreads any seed (0 included) over the 256-bit state, never all zeros.
    for (auto& word : s_) {
        word = splitmix64(seed);
    }
}

std::uint64_t random_source::next_u64()
{
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
}

double random_source::uniform01()
{
    return static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
}

} // namespace harbour::waves
