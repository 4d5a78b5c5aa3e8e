// common::parse_* and dynamics::parse_initial_state: the flag-named errors others reuse.

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/dynamics/parse_state.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <string>

namespace {

using harbour::common::input_error;

std::string message_of(auto&& f)
{
    try {
        f();
    } catch (const input_error& e) {
        return e.what();
    }
    return "(accepted)";
}

TEST(Parse, Numbers)
{
    EXPECT_EQ(harbour::common::parse_number(" 1.5e3 ", "--x"), 1500.0);
    EXPECT_EQ(harbour::common::parse_number("+20", "--x"), 20.0);
    EXPECT_EQ(harbour::common::parse_number("-0.25", "--x"), -0.25);
    EXPECT_EQ(message_of([] { harbour::common::parse_number("nan", "--rpm"); }),
        "--rpm: must be a finite number, got 'nan'");
    EXPECT_EQ(message_of([] { harbour::common::parse_number("inf", "--rpm"); }),
        "--rpm: must be a finite number, got 'inf'");
    EXPECT_EQ(message_of([] { harbour::common::parse_number("12abc", "--rpm"); }),
        "--rpm: expected a number, got '12abc'");
    EXPECT_EQ(message_of([] { harbour::common::parse_number("", "--rpm"); }),
        "--rpm: expected a number, got nothing");
    EXPECT_EQ(message_of([] { harbour::common::parse_number("1e999", "--rpm"); }),
        "--rpm: number out of range: '1e999'");
    EXPECT_EQ(harbour::common::parse_integer("10", "--substeps", 1, 1000), 10);
    EXPECT_EQ(message_of([] { harbour::common::parse_integer("0", "--substeps", 1, 1000); }),
        "--substeps: must be in [1, 1000], got '0'");
    EXPECT_EQ(message_of([] { harbour::common::parse_integer("2.5", "--substeps", 1, 1000); }),
        "--substeps: expected an integer, got '2.5'");
}

TEST(Parse, Lists)
{
    const auto v = harbour::common::parse_number_list("10, -5,45", "--initial", {3, 6}, "X,Y,PSI");
    ASSERT_EQ(v.size(), 3u);
    EXPECT_EQ(v[1], -5.0);
    EXPECT_EQ(message_of([] {
        harbour::common::parse_number_list("1,2", "--initial", {3, 6}, "X,Y,PSI[,U,V,R]");
    }),
        "--initial: expected 3 or 6 comma-separated numbers X,Y,PSI[,U,V,R], got 2 in '1,2'");
    EXPECT_EQ(
        message_of([] { harbour::common::parse_number_list("1,,3", "--initial", {3}, "X,Y,PSI"); }),
        "--initial field 2: expected a number, got nothing");
    EXPECT_EQ(message_of([] {
        harbour::common::parse_number_list("1,2,nan", "--initial", {3}, "X,Y,PSI");
    }),
        "--initial field 3: must be a finite number, got 'nan'");
}

TEST(Parse, InitialStateInDegrees)
{
    const auto s = harbour::dynamics::parse_initial_state("1,2,90,1.5,-0.5,3", "--initial");
    EXPECT_EQ(s.x, 1.0);
    EXPECT_EQ(s.y, 2.0);
    EXPECT_DOUBLE_EQ(s.psi, std::numbers::pi / 2);
    EXPECT_EQ(s.u, 1.5);
    EXPECT_EQ(s.v, -0.5);
    EXPECT_DOUBLE_EQ(s.r, 3.0 * std::numbers::pi / 180.0);
    const auto rest = harbour::dynamics::parse_initial_state("0,0,-30", "--initial");
    EXPECT_EQ(rest.u, 0.0);
    EXPECT_EQ(rest.r, 0.0);
    EXPECT_THROW(harbour::dynamics::parse_initial_state("0,0,0,1", "--initial"), input_error);
}

} // namespace
