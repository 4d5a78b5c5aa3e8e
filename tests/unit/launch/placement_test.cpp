// launch::place_cosim: which child shares a core with the plant, and when nothing is pinned.

#include "harbour/common/error.hpp"
#include "harbour/launch/placement.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace hl = harbour::launch;
using cpus = std::vector<int>;

TEST(placement, two_cpus_calm_pairs_plant_with_commander)
{
    const auto p = hl::place_cosim("auto", false, {3, 1});
    ASSERT_TRUE(p.pinned());
    EXPECT_EQ(p.plant, cpus{1});
    EXPECT_EQ(p.commander, cpus{1});
    EXPECT_EQ(p.logger, cpus{3});
    EXPECT_TRUE(p.wave.empty());
}

TEST(placement, two_cpus_waves_pairs_plant_with_wave_provider)
{
    const auto p = hl::place_cosim("auto", true, {0, 1});
    EXPECT_EQ(p.plant, cpus{0});
    EXPECT_EQ(p.wave, cpus{0});
    EXPECT_EQ(p.commander, cpus{1});
    EXPECT_EQ(p.logger, cpus{1});
}

TEST(placement, off_one_cpu_or_many_cpus_pin_nothing)
{
    for (const bool waves : {false, true}) {
        EXPECT_FALSE(hl::place_cosim("off", waves, {0, 1}).pinned());
        EXPECT_FALSE(hl::place_cosim("auto", waves, {0}).pinned());
        EXPECT_FALSE(hl::place_cosim("auto", waves, {}).pinned());
        EXPECT_FALSE(hl::place_cosim("auto", waves, {0, 1, 2, 3}).pinned());
        // A duplicated entry is still one CPU.
        EXPECT_FALSE(hl::place_cosim("auto", waves, {2, 2}).pinned());
    }
}

TEST(placement, a_bad_policy_names_the_flag)
{
    try {
        (void)hl::place_cosim("always", false, {0, 1});
        FAIL() << "accepted 'always'";
    } catch (const harbour::common::input_error& e) {
        EXPECT_STREQ(e.what(), "--pin: expected auto or off, got 'always'");
    }
}

// The kernel's own account of our affinity, "0-1" or "0,2-3", from /proc/self/status.
std::vector<int> cpus_allowed_list()
{
    std::ifstream in("/proc/self/status");
    std::vector<int> out;
    for (std::string line; std::getline(in, line);) {
        const std::string key = "Cpus_allowed_list:";
        if (line.rfind(key, 0) != 0) {
            continue;
        }
        std::istringstream list(line.substr(key.size()));
        for (std::string range; std::getline(list, range, ',');) {
            const auto dash = range.find('-');
            const int first = std::stoi(range.substr(0, dash));
            const int last = dash == std::string::npos ? first : std::stoi(range.substr(dash + 1));
            for (int c = first; c <= last; ++c) {
                out.push_back(c);
            }
        }
    }
    return out;
}

TEST(placement, allowed_cpus_are_what_the_kernel_lists)
{
    const auto ours = hl::allowed_cpus();
    ASSERT_FALSE(ours.empty());
    EXPECT_EQ(ours, cpus_allowed_list());
}

} // namespace
