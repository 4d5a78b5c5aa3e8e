// harbour-bench-cosim: drives a calm campaign through running plant + pilot (+ logger) processes
// with the shared run client and prints the lockstep rate. Only RunEvents are read here, so the
// driver adds no load per step.
//
//   harbour-bench-cosim --domain D [--readers N] [--repeat R] [--from -90 --to 90 --every 15]
//
// Prints one line per run and a final "cosim: ..." line with runs, steps, wall s, steps/s.

#include "harbour/client/client_node.hpp"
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
        bool logged = false; // a logger takes part: a run is over once it has logged it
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
                // ShipState readers besides the pilot: 2 means a logger takes part.
                logged = harbour::common::parse_integer(next(), a, 1, 10) > 1;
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
        harbour::client::client_options co;
        co.domain = domain;
        co.name = "bench";
        harbour::client::client_node client(co);
        client.start();
        std::vector<harbour::protocol::planned_run> plan;
        std::vector<double> headings;
        std::uint32_t run_id = 0;
        for (int rep = 0; rep < repeat; ++rep) {
            for (double h = from; h <= to + 1e-9; h += every) {
                harbour::protocol::planned_run p;
                p.control.run_id = ++run_id;
                p.control.initial.psi = h * std::numbers::pi / 180;
                p.control.time_limit_s = 400;
                p.control.step_timeout_s = 2;
                p.control.commander = "pilot";
                p.goal = harbour::guidance::docking_goal{75, 35, 15 * std::numbers::pi / 180, 0.05};
                p.run_timeout_s = 30;
                plan.push_back(p);
                headings.push_back(h);
            }
        }
        harbour::protocol::client_settings cs;
        cs.vessels = {"boat1"};
        cs.expect_logged = logged;
        long long total_steps = 0;
        int docked = 0;
        const auto t0 = steady::now();
        const auto results = client.run_plan(
            cs, plan, [&](std::size_t i, const harbour::protocol::run_result& r) {
                // A docked run integrates steps 0..k (state k+1 is the last).
                const long long steps = r.step + (r.outcome == "DOCKED" ? 1 : 0);
                total_steps += steps > 0 ? steps : 0;
                docked += r.outcome == "DOCKED";
                if (!quiet) {
                    std::printf("run %3u heading %6.1f° %-8s t %6.1f s  %5lld steps  %.3f s wall  "
                                "%.0f steps/s\n",
                        r.run_id, headings[i], r.outcome.c_str(), r.t_s, steps, r.wall_s,
                        static_cast<double>(steps) / r.wall_s);
                }
            });
        const double wall = std::chrono::duration<double>(steady::now() - t0).count();
        const int runs = static_cast<int>(results.size());
        std::printf("cosim: runs %d docked %d steps %lld wall %.3f s steps/s %.0f\n", runs, docked,
            total_steps, wall, static_cast<double>(total_steps) / wall);
        if (!client.stop_reason().empty()) {
            std::fprintf(stderr, "harbour-bench-cosim: %s\n", client.stop_reason().c_str());
        }
        return docked == runs ? 0 : 3;
    } catch (const harbour::common::input_error& e) {
        std::fprintf(stderr, "harbour-bench-cosim: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "harbour-bench-cosim: %s\n", e.what());
        return 1;
    }
}
