// The reusable strict TOML reader (for scenario files and others): arrays of tables, number
// arrays, optional keys, unknown keys inside arrays of tables, and lines in every message.

#include "harbour/common/error.hpp"
#include "harbour/config/toml_reader.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using harbour::common::config_error;
using harbour::config::bound;
using harbour::config::toml_document;

const char* scenario_text = R"(title = "calm docking"
[goal]
pose = [10.0, -5, 90.0]
tolerance_m = 0.5

[[run]]
initial = [0, 0, 0]
label = "north"

[[run]]
initial = [0, 0, 45, 1.0, 0, 0]
label = "north-east"
)";

TEST(TomlReader, ReadsTablesArraysAndOptionals)
{
    auto doc = toml_document::from_string(scenario_text, "scenario.toml");
    const auto root = doc.root();
    EXPECT_EQ(root.string("title"), "calm docking");
    const auto goal = root.table("goal");
    const auto pose = goal.number_array("pose", 3, 3);
    ASSERT_EQ(pose.size(), 3u);
    EXPECT_EQ(pose[1], -5.0);
    EXPECT_EQ(goal.number("tolerance_m", bound::positive), 0.5);
    EXPECT_FALSE(goal.optional_number("heading_tolerance_deg").has_value());
    const auto runs = root.table_array("run");
    ASSERT_EQ(runs.size(), 2u);
    EXPECT_EQ(runs[1].number_array("initial", 3, 6).size(), 6u);
    EXPECT_EQ(runs[1].string("label"), "north-east");
    EXPECT_EQ(runs[1].path(), "run[1]");
    EXPECT_EQ(runs[0].number_array("initial", 3, 6).size(), 3u);
    EXPECT_EQ(runs[0].string("label"), "north");
    EXPECT_NO_THROW(doc.finish());
}

TEST(TomlReader, UnreadKeyInArrayOfTablesIsUnknown)
{
    auto doc = toml_document::from_string(scenario_text, "scenario.toml");
    const auto root = doc.root();
    root.string("title");
    root.table("goal").number_array("pose", 3, 3);
    root.table("goal").number("tolerance_m");
    for (const auto& run : root.table_array("run")) {
        run.number_array("initial", 3, 6); // "label" is never read
    }
    try {
        doc.finish();
        FAIL() << "unknown key not reported";
    } catch (const config_error& e) {
        EXPECT_EQ(e.key(), "run[0].label"); // the first in file order
        EXPECT_EQ(e.line(), 8);
        EXPECT_EQ(std::string(e.what()).rfind("scenario.toml:8: run[0].label: unknown key", 0), 0u)
            << e.what();
    }
}

TEST(TomlReader, ArrayErrorsNameKeyAndLine)
{
    auto doc = toml_document::from_string("a = [1, \"x\"]\nb = [1, 2]\nc = 7\n", "f.toml");
    const auto root = doc.root();
    try {
        root.number_array("a", 1, 3);
        FAIL();
    } catch (const config_error& e) {
        EXPECT_EQ(e.line(), 1);
        EXPECT_NE(std::string(e.what()).find("element 2"), std::string::npos) << e.what();
    }
    try {
        root.number_array("b", 3, 6);
        FAIL();
    } catch (const config_error& e) {
        EXPECT_EQ(e.line(), 2);
        EXPECT_EQ(e.key(), "b");
    }
    try {
        root.integer("c", 0, 5);
        FAIL();
    } catch (const config_error& e) {
        EXPECT_EQ(e.line(), 3);
        EXPECT_NE(std::string(e.what()).find("[0, 5]"), std::string::npos) << e.what();
    }
    EXPECT_THROW(root.boolean("c"), config_error);
    EXPECT_THROW(root.table_array("c"), config_error);
}

TEST(TomlReader, DocumentSurvivesMoves)
{
    auto doc = toml_document::from_string("[t]\nk = 1.5\n", "m.toml");
    const auto t = doc.root().table("t");
    toml_document moved = std::move(doc);
    EXPECT_EQ(t.number("k"), 1.5);
    EXPECT_NO_THROW(moved.finish());
}

} // namespace
