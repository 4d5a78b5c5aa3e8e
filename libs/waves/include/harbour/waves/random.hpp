#pragma once
// A portable, seeded random source (std distributions differ between standard libraries, so a
// seed would not give the same sea on every machine). xoshiro256** seeded through splitmix64;
// both are small public-domain algorithms (Blackman & Vigna), written out here.

#include <array>
#include <cstdint>

namespace harbour::waves {

class random_source {
public:
    explicit random_source(std::uint64_t seed);
    std::uint64_t next_u64();
    // Uniform in [0, 1) from the top 53 bits.
    double uniform01();
    // Uniform in [lo, hi).
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

private:
    std::array<std::uint64_t, 4> s_{};
};

} // namespace harbour::waves
