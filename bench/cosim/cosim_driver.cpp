// harbour-bench-cosim: drives a calm campaign through running plant + pilot (+ logger) processes
// and prints the lockstep rate. Only RunEvents are read here, so the driver adds no load per step.
//
//   harbour-bench-cosim --domain D [--readers N] [--repeat R] [--from -90 --to 90 --every 15]
//
// Prints one line per run and a final "cosim: ..." line with runs, steps, wall s, steps/s.

#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/dds/dds.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

namespace dds = harbour::dds;
using steady = std::chrono::steady_clock;

int main(int argc, char** argv)
{
    try {
        int domain = 100;
        unsigned readers = 1; // ShipState readers the plant waits for: pilot (+ logger)
        int repeat = 1;
        double from = -90, to = 90, every = 15;
        bool quiet = false;
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            const auto next = [&]() -> std::string {
                if (i + 1 >= argc) {
                    throw harbour::common::input_error(a + ": missing value");
                }
                return argv[++i];
            };
            if (a == "--domain") {
                domain = static_cast<int>(harbour::common::parse_integer(next(), a, 0, 232));
            } else if (a == "--readers") {
                readers = static_cast<unsigned>(harbour::common::parse_integer(next(), a, 1, 10));
            } else if (a == "--repeat") {
                repeat = static_cast<int>(harbour::common::parse_integer(next(), a, 1, 1000));
            } else if (a == "--from") {
                from = harbour::common::parse_number(next(), a);
            } else if (a == "--to") {
                to = harbour::common::parse_number(next(), a);
            } else if (a == "--every") {
                every = harbour::common::parse_number(next(), a);
            } else if (a == "--quiet") {
                quiet = true;
            } else {
                throw harbour::common::input_error("unknown argument '" + a + "'");
            }
        }
        dds::participant pp(domain);
        dds::topic<harbour_msg_DockingGoal> t_goal(pp);
        dds::topic<harbour_msg_RunControl> t_control(pp);
        dds::topic<harbour_msg_RunEvent> t_event(pp);
        dds::writer<harbour_msg_DockingGoal> w_goal(pp, t_goal, dds::qos::latched());
        dds::writer<harbour_msg_RunControl> w_control(pp, t_control, dds::qos::latched());
        dds::reader<harbour_msg_RunEvent> r_event(pp, t_event, dds::qos::events());
        dds::read_condition c_event(r_event);
        dds::waitset ws(pp);
        ws.attach(c_event, 1);
        // The plant reads RunControl; the pilot (and a logger) read DockingGoal.
        if (!w_control.wait_for_readers(readers, std::chrono::seconds(20))
            || !w_goal.wait_for_readers(readers, std::chrono::seconds(20))) {
            std::fprintf(stderr, "harbour-bench-cosim: plant/pilot not discovered in 20 s\n");
            return 1;
        }
        std::uint32_t run_id = 0;
        long long total_steps = 0;
        int docked = 0, runs = 0;
        const auto t0 = steady::now();
        for (int rep = 0; rep < repeat; ++rep) {
            for (double h = from; h <= to + 1e-9; h += every) {
                ++run_id;
                ++runs;
                harbour_msg_DockingGoal g{};
                dds::set_string(g.vessel_id, "boat1");
                g.run_id = run_id;
                g.x = 75;
                g.y = 35;
                g.psi = 15 * std::numbers::pi / 180;
                g.tolerance = 0.05;
                w_goal.write(g);
                harbour_msg_RunControl c{};
                dds::set_string(c.vessel_id, "boat1");
                c.run_id = run_id;
                c.action = harbour_msg_ACTION_START;
                c.psi0 = h * std::numbers::pi / 180;
                c.condition = harbour_msg_CONDITION_CALM;
                dds::set_string(c.waves.model, "calm");
                c.dt = 0.1;
                c.substeps = 10;
                c.mode = harbour_msg_MODE_LOCKSTEP;
                c.warp = 1;
                c.time_limit_s = 400;
                c.step_timeout_s = 2;
                dds::set_string(c.commander, "pilot");
                w_control.write(c);
                const auto tr = steady::now();
                bool done = false;
                while (!done) {
                    if (ws.wait(std::chrono::seconds(30)).empty()) {
                        std::fprintf(
                            stderr, "harbour-bench-cosim: run %u: no event in 30 s\n", run_id);
                        return 1;
                    }
                    r_event.take_each([&](const harbour_msg_RunEvent& e, const dds_sample_info_t&) {
                        if (e.run_id != run_id || e.kind == harbour_msg_EVENT_STARTED || done) {
                            return;
                        }
                        done = true;
                        // A docked run integrates steps 0..k (state k+1 is the last).
                        const long long steps = e.step + (e.kind == harbour_msg_EVENT_DOCKED);
                        total_steps += steps;
                        docked += e.kind == harbour_msg_EVENT_DOCKED;
                        const double s = std::chrono::duration<double>(steady::now() - tr).count();
                        if (!quiet) {
                            std::printf("run %3u heading %6.1f° %-8s t %6.1f s  %5lld steps  "
                                        "%.3f s wall  %.0f steps/s\n",
                                run_id, h, dds::event_kind_name(e.kind), e.t, steps, s,
                                static_cast<double>(steps) / s);
                        }
                    });
                }
            }
        }
        const double wall = std::chrono::duration<double>(steady::now() - t0).count();
        std::printf("cosim: runs %d docked %d steps %lld wall %.3f s steps/s %.0f\n", runs, docked,
            total_steps, wall, static_cast<double>(total_steps) / wall);
        return docked == runs ? 0 : 3;
    } catch (const harbour::common::input_error& e) {
        std::fprintf(stderr, "harbour-bench-cosim: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "harbour-bench-cosim: %s\n", e.what());
        return 1;
    }
}
