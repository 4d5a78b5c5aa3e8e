#pragma once
// The one random-number source of the trainer. The engine is std::mt19937_64, whose output
// sequence the C++ standard fixes bit for bit; the distributions on top of it are written here
// (std::uniform_real_distribution and std::shuffle are implementation-defined), so one seed
// gives the same initial weights and the same batch order with any compiler or standard library.

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace harbour::ann {

class rng {
public:
    explicit rng(std::uint64_t seed)
        : engine_(seed)
    {
    }

    // Raw 64-bit output of the engine.
    std::uint64_t next() { return engine_(); }

    // Uniform double in [0, 1): the top 53 bits of one engine output times 2⁻⁵³, so every
    // value is a multiple of 2⁻⁵³ and the mapping has no rounding that could differ by platform.
    double uniform01();

    // Uniform double in [lo, hi): lo + (hi − lo)·uniform01().
    double uniform(double lo, double hi);

    // Uniform integer in [0, n), exactly (Lemire's multiply-shift with rejection). n must be > 0.
    std::uint64_t below(std::uint64_t n);

    // Fisher–Yates shuffle, from the last element down, with below(i + 1) for element i.
    void shuffle(std::vector<std::size_t>& v);

private:
    std::mt19937_64 engine_;
};

} // namespace harbour::ann
