#pragma once
// The run client's side (cli_harness) plus every ShipCommand, with the wall time each state and
// command arrived: for suites that measure how soon the commanders reacted (rpm 0 after a fault).
// Each wait for samples is cut at 20 ms.

#include "cli_harness.hpp"

#include <chrono>
#include <vector>

namespace harbour::test {

class recording_harness : public cli_harness {
public:
    explicit recording_harness(int domain)
        : cli_harness(domain, std::chrono::milliseconds(20))
        , t_command_(participant())
        , r_command_(participant(), t_command_, dds::qos::state_stream())
        , c_command_(r_command_)
    {
        watch(c_command_, 3);
    }

    struct stamped_command {
        harbour_msg_ShipCommand c;
        std::chrono::steady_clock::time_point at;
    };
    const std::vector<stamped_command>& commands() const { return commands_; }
    // Arrival time of all_states()[i].
    const std::vector<std::chrono::steady_clock::time_point>& state_times() const
    {
        return state_times_;
    }

protected:
    void drain() override
    {
        cli_harness::drain();
        const auto now = std::chrono::steady_clock::now();
        state_times_.resize(all_states().size(), now);
        std::vector<harbour_msg_ShipCommand> cs;
        r_command_.take(cs);
        for (const auto& c : cs) {
            commands_.push_back({c, now});
        }
    }

private:
    dds::topic<harbour_msg_ShipCommand> t_command_;
    dds::reader<harbour_msg_ShipCommand> r_command_;
    dds::read_condition c_command_;
    std::vector<stamped_command> commands_;
    std::vector<std::chrono::steady_clock::time_point> state_times_;
};

} // namespace harbour::test
