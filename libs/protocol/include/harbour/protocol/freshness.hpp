#pragma once
// The freshness guard: whether the latest input of a loop that runs on the wall clock is recent
// enough to act on. The real-time plant guards its commands with it (a command older than the
// step timeout, or whose writer lost liveliness, gives rpm 0 with the rudder held), the ANN
// controller its states (a state older than --stale-after is not steered on), and the navigation
// bridge its fixes. It tells each change between fresh and stale once, so a loop can say so once
// per outage rather than at every step.

#include "harbour/protocol/types.hpp"

namespace harbour::protocol {

class freshness_guard {
public:
    enum class change { none, became_fresh, became_stale };

    explicit freshness_guard(wall_duration max_age)
        : max_age_(max_age)
    {
    }

    wall_duration max_age() const { return max_age_; }
    void set_max_age(wall_duration d) { max_age_ = d; }

    // Forgets everything: stale until the next sample (a new run).
    void reset()
    {
        have_ = false;
        source_alive_ = false;
        fresh_ = false;
    }
    // A sample arrived at `at` from a live source.
    void on_sample(wall_time at)
    {
        have_ = true;
        last_ = at;
        source_alive_ = true;
    }
    // The source's writer is gone (liveliness): stale at once, until its next sample.
    void on_source_lost() { source_alive_ = false; }

    // Whether the latest sample is fresh at `now` (younger than max_age and its source alive);
    // remembers the answer so that last_change() says whether it changed.
    bool check(wall_time now) { return record(have_ && source_alive_ && now - last_ <= max_age_); }
    // For inputs that carry their own age (a state's source timestamp): fresh when age ≤ max_age.
    bool check_age(wall_duration age) { return record(age <= max_age_); }

    change last_change() const { return change_; }
    bool fresh() const { return fresh_; }
    bool ever() const { return have_; }
    bool source_alive() const { return source_alive_; }
    wall_time last_sample() const { return last_; }

private:
    bool record(bool fresh)
    {
        change_ = fresh == fresh_ ? change::none
            : fresh               ? change::became_fresh
                                  : change::became_stale;
        fresh_ = fresh;
        return fresh;
    }

    wall_duration max_age_;
    bool have_ = false;
    bool source_alive_ = false;
    bool fresh_ = false;
    change change_ = change::none;
    wall_time last_{};
};

} // namespace harbour::protocol
