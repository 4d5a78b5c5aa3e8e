#pragma once
// A check shared by the campaign tests: what a complete docked run looks like in the log.

#include "harbour/logstore/reader.hpp"

#include <gtest/gtest.h>

#include <string>

namespace harbour_test {

// Every run in the log ended DOCKED with states 0..k+1 and commands 0..k, nothing missing.
inline void expect_complete_docked_runs(const std::string& db, std::size_t n_runs)
{
    const harbour::logstore::reader log(db);
    EXPECT_EQ(log.integrity_check(), "ok");
    const auto runs = log.runs();
    ASSERT_EQ(runs.size(), n_runs);
    for (const auto& r : runs) {
        SCOPED_TRACE("run " + std::to_string(r.run_id));
        EXPECT_EQ(r.outcome.value_or("none"), "DOCKED");
        EXPECT_EQ(r.gaps, 0);
        EXPECT_TRUE(log.gaps(r.run_id).empty());
        const auto events = log.events(r.run_id);
        std::int64_t docked_step = -1;
        for (const auto& e : events) {
            if (e.kind == "DOCKED") {
                docked_step = e.step;
            }
        }
        ASSERT_GE(docked_step, 0);
        const auto steps = log.steps(r.run_id);
        ASSERT_EQ(steps.size(), static_cast<std::size_t>(docked_step + 2));
        for (std::size_t k = 0; k < steps.size(); ++k) {
            ASSERT_EQ(steps[k].state.step, static_cast<std::int64_t>(k));
            ASSERT_EQ(steps[k].command.has_value(), k + 1 < steps.size()) << "step " << k;
        }
        EXPECT_EQ(steps[static_cast<std::size_t>(docked_step)].command->rpm, 0.0);
        EXPECT_EQ(r.steps.value_or(-1), docked_step + 1);
    }
}

} // namespace harbour_test
