// harbour-bench-rt: how precisely the plant keeps the wall clock in real time, as a separate
// subscriber sees it. Drives one real-time run (warp 1) through running plant + pilot processes
// with the shared run client, stamps the arrival of every ShipState of that run with the steady
// clock on Cyclone's receive thread (a data-available listener, no hop to another thread), and
// prints the distribution of the inter-arrival interval and of the timing error
// |arrival_k - (arrival_0 + k*dt)|.
//
//   harbour-bench-rt --domain D [--duration 60] [--dt 0.1] [--qos monitor|reliable]
//                    [--rt-priority P] [--json]
//
// The reader is dds::qos::monitor() by default: best effort, so the plant's writer never waits
// for it and the observer cannot change what it observes; `--qos reliable` reads with
// state_stream() instead (a logger's view). --rt-priority P runs the whole process (Cyclone's
// threads inherit it from the main thread, which sets it before the participant exists) at
// SCHED_FIFO P, so that on a busy machine the stamps measure the plant and not how long the
// observer's receive thread waited for a CPU; 0 (the default) leaves it time-shared. With --json
// the one JSON line goes to stdout and the table to stderr.

#include "harbour/client/client_node.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/dds/dds.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <mutex>
#include <pthread.h>
#include <sched.h>
#include <string>
#include <vector>

namespace dds = harbour::dds;
namespace protocol = harbour::protocol;
using steady = std::chrono::steady_clock;

namespace {

struct arrival {
    std::int64_t step;
    steady::time_point at;
};

// Nearest-rank percentile of a sorted sample (ms).
double percentile(const std::vector<double>& sorted, double p)
{
    if (sorted.empty()) {
        return 0.0 / 0.0;
    }
    const auto rank
        = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(sorted.size())));
    return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

struct distribution {
    double p50, p90, p99, p999, max;
};

distribution summarise(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return {percentile(v, 50), percentile(v, 90), percentile(v, 99), percentile(v, 99.9),
        v.empty() ? 0.0 / 0.0 : v.back()};
}

std::string table_row(const char* what, const distribution& d)
{
    char buf[200];
    std::snprintf(buf, sizeof buf, "%-18s p50 %8.3f  p90 %8.3f  p99 %8.3f  p99.9 %8.3f  max %8.3f",
        what, d.p50, d.p90, d.p99, d.p999, d.max);
    return buf;
}

std::string json_fields(const char* prefix, const distribution& d)
{
    char buf[300];
    std::snprintf(buf, sizeof buf,
        "\"%s_p50_ms\":%.4f,\"%s_p90_ms\":%.4f,\"%s_p99_ms\":%.4f,\"%s_p999_ms\":%.4f,"
        "\"%s_max_ms\":%.4f",
        prefix, d.p50, prefix, d.p90, prefix, d.p99, prefix, d.p999, prefix, d.max);
    return buf;
}

// Both ends of every link of a real-time run are up: the pilot hears the plant's states and the
// plant its commands, and the plant's ShipState writer has matched our reader (so ShipState(0),
// written the moment START arrives, reaches us).
bool ready(const harbour::node::presence_link& presence,
    const dds::reader<harbour_msg_ShipState>& rd, const std::string& commander,
    std::string& missing)
{
    namespace ep = protocol::endpoint;
    const auto& table = presence.peers();
    const protocol::presence* plant = nullptr;
    const protocol::presence* pilot = nullptr;
    for (const auto& p : table.peers()) {
        if (p.has(protocol::role::plant)) {
            plant = &p;
        } else if (p.name == commander) {
            pilot = &p;
        }
    }
    if (plant == nullptr) {
        missing = "no plant";
        return false;
    }
    if (pilot == nullptr) {
        missing = "no commander '" + commander + "'";
        return false;
    }
    constexpr std::uint32_t pilot_side = ep::state_reader | ep::command_writer;
    constexpr std::uint32_t plant_side = ep::state_writer | ep::command_reader;
    if ((pilot->matched_with(plant->id) & pilot_side) != pilot_side
        || (plant->matched_with(pilot->id) & plant_side) != plant_side) {
        missing = "plant and '" + commander + "' not matched both ways";
        return false;
    }
    if ((plant->matched_with(presence.self()) & ep::state_writer) == 0) {
        missing = "the plant's ShipState writer has not matched our reader";
        return false;
    }
    for (const auto& g : rd.matched_writer_participants()) {
        if (std::equal(plant->id.begin(), plant->id.end(), g.v)) {
            return true;
        }
    }
    missing = "our reader has not matched the plant's ShipState writer";
    return false;
}

} // namespace

int main(int argc, char** argv)
{
    try {
        int domain = 180;
        double duration_s = 60.0;
        double dt_s = 0.1;
        bool json = false;
        bool reliable = false;
        double ready_timeout_s = 30.0;
        int rt_priority = 0;
        std::string commander = "pilot";
        std::string vessel = "boat1";
        // A run id of its own per invocation: the plant ignores a START of a run id it has
        // finished, so a second bench against the same plant must not reuse one.
        auto run_id = static_cast<std::uint32_t>(std::time(nullptr) % 1000000000) + 1;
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
            } else if (a == "--duration") {
                duration_s = harbour::common::parse_number(next(), a);
            } else if (a == "--dt") {
                dt_s = harbour::common::parse_number(next(), a);
            } else if (a == "--qos") {
                const std::string q = next();
                if (q != "monitor" && q != "reliable") {
                    throw harbour::common::input_error(
                        "--qos: monitor or reliable, got '" + q + "'");
                }
                reliable = q == "reliable";
            } else if (a == "--rt-priority") {
                rt_priority = static_cast<int>(harbour::common::parse_integer(next(), a, 0, 99));
            } else if (a == "--ready-timeout") {
                ready_timeout_s = harbour::common::parse_number(next(), a);
            } else if (a == "--commander") {
                commander = next();
            } else if (a == "--run-id") {
                run_id = static_cast<std::uint32_t>(
                    harbour::common::parse_integer(next(), a, 1, 4000000000LL));
            } else if (a == "--json") {
                json = true;
            } else if (a == "-h" || a == "--help") {
                std::printf("harbour-bench-rt --domain D [--duration S] [--dt S] "
                            "[--qos monitor|reliable] [--rt-priority P] [--commander NAME] "
                            "[--run-id N] [--ready-timeout S] [--json]\n");
                return 0;
            } else {
                throw harbour::common::input_error("unknown argument '" + a + "'");
            }
        }
        if (!(duration_s > 0 && dt_s > 0 && dt_s <= 10 && ready_timeout_s > 0)) {
            throw harbour::common::input_error("--duration, --dt, --ready-timeout must be > 0");
        }

        if (rt_priority > 0) {
            sched_param sp{};
            sp.sched_priority = rt_priority;
            const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
            if (rc != 0) {
                std::fprintf(stderr,
                    "harbour-bench-rt: SCHED_FIFO %d: %s; the observer stays "
                    "time-shared\n",
                    rt_priority, std::strerror(rc));
                rt_priority = 0;
            }
        }

        harbour::client::client_options co;
        co.domain = domain;
        co.name = "bench-rt";
        harbour::client::client_node client(co);
        auto& n = client.node();
        dds::topic<harbour_msg_ShipState> t_state(n.pp());
        dds::reader<harbour_msg_ShipState> rd(
            n.pp(), t_state, reliable ? dds::qos::state_stream() : dds::qos::monitor(64));

        // Stamped on the receive thread, outside the node's lock (the client's loop never
        // delays a stamp); this mutex is only ever contended at the end.
        std::mutex got_mutex;
        std::vector<arrival> got;
        got.reserve(static_cast<std::size_t>(duration_s / dt_s) + 16);
        rd.on_data_available([&] {
            const auto at = steady::now();
            std::lock_guard l(got_mutex);
            rd.take_each([&](const harbour_msg_ShipState& s, const dds_sample_info_t&) {
                if (s.run_id == run_id && dds::get_string(s.vessel_id) == vessel) {
                    got.push_back({s.step, at});
                }
            });
        });
        // Our reader's matches must wake the loop that checks readiness.
        n.on_status(rd, DDS_SUBSCRIPTION_MATCHED_STATUS, [&] { (void)rd.subscription_matched(); });
        client.start();

        std::string missing = "nothing seen yet";
        if (!client.pump_until([&] { return ready(client.presence(), rd, commander, missing); },
                std::chrono::duration_cast<std::chrono::nanoseconds>(
                    std::chrono::duration<double>(ready_timeout_s)))) {
            auto lock = n.lock();
            std::fprintf(stderr, "harbour-bench-rt: not ready after %.0f s: %s\n", ready_timeout_s,
                missing.c_str());
            return 3;
        }

        protocol::planned_run p;
        p.control.run_id = run_id;
        p.control.mode = protocol::step_mode::realtime;
        p.control.warp = 1.0;
        p.control.dt_s = dt_s;
        p.control.time_limit_s = duration_s;
        p.control.commander = commander;
        // A berth far out of reach: the pilot steers all the time and never docks, so the run
        // lasts its time limit and ends TIMEOUT.
        p.goal = harbour::guidance::docking_goal{5000, 5000, 0, 0.05};
        p.run_timeout_s = duration_s + 30;
        protocol::client_settings cs;
        cs.vessels = {vessel};
        cs.expect_logged = false;
        cs.origin = "bench-rt";
        const auto results = client.run_plan(cs, {p}, {});
        const auto& r = results.at(0);
        if (!client.stop_reason().empty()) {
            std::fprintf(stderr, "harbour-bench-rt: %s\n", client.stop_reason().c_str());
        }

        std::vector<arrival> a;
        {
            std::lock_guard l(got_mutex);
            a = got;
        }
        // One stamp per step (a reliable reader could see a state twice after a re-send: no
        // state is re-sent in real time, but keep the first if it ever happens).
        std::stable_sort(
            a.begin(), a.end(), [](const arrival& x, const arrival& y) { return x.step < y.step; });
        a.erase(std::unique(a.begin(), a.end(),
                    [](const arrival& x, const arrival& y) { return x.step == y.step; }),
            a.end());
        // States 0..N of a run that lasted its time limit: N = time_limit / dt.
        const auto last_step = static_cast<std::int64_t>(std::floor(duration_s / dt_s + 1e-9));
        const std::int64_t expected = last_step + 1;
        const auto received = static_cast<std::int64_t>(a.size());

        const double gap_limit_ms = dt_s * 1e3 + 5.0;
        std::vector<double> interval_ms, error_ms, signed_ms;
        std::int64_t gaps = 0;
        const bool have_zero = !a.empty() && a.front().step == 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            if (i > 0) {
                const double d
                    = std::chrono::duration<double, std::milli>(a[i].at - a[i - 1].at).count();
                interval_ms.push_back(d);
                gaps += d > gap_limit_ms;
            }
            if (have_zero) {
                const auto ideal = a.front().at
                    + std::chrono::duration_cast<steady::duration>(
                        std::chrono::duration<double>(dt_s * static_cast<double>(a[i].step)));
                signed_ms.push_back(
                    std::chrono::duration<double, std::milli>(a[i].at - ideal).count());
                error_ms.push_back(std::abs(signed_ms.back()));
            }
        }
        // The states furthest off (largest timing error), to see when the misses happened.
        std::vector<std::size_t> worst(error_ms.size());
        for (std::size_t i = 0; i < worst.size(); ++i) {
            worst[i] = i;
        }
        const auto shown = std::min<std::size_t>(worst.size(), 5);
        std::partial_sort(worst.begin(), worst.begin() + static_cast<std::ptrdiff_t>(shown),
            worst.end(), [&](std::size_t x, std::size_t y) { return error_ms[x] > error_ms[y]; });
        worst.resize(shown);
        const auto iv = summarise(interval_ms);
        const auto er = summarise(error_ms);

        FILE* table = json ? stderr : stdout;
        std::fprintf(table,
            "rt: run %u %s, warp 1, dt %.0f ms, %.0f s, reader %s, observer %s; states %lld of "
            "%lld%s\n",
            r.run_id, r.outcome.c_str(), dt_s * 1e3, duration_s,
            reliable ? "state_stream (reliable)" : "monitor (best effort)",
            rt_priority > 0 ? ("SCHED_FIFO " + std::to_string(rt_priority)).c_str() : "time-shared",
            static_cast<long long>(received), static_cast<long long>(expected),
            have_zero ? "" : " (no state 0: no timing error)");
        std::fprintf(table, "rt: %s\n", table_row("interval (ms)", iv).c_str());
        std::fprintf(table, "rt: %s\n", table_row("timing error (ms)", er).c_str());
        std::fprintf(
            table, "rt: gaps > %.0f ms: %lld\n", gap_limit_ms, static_cast<long long>(gaps));
        std::string latest;
        for (const auto i : worst) {
            char buf[64];
            std::snprintf(buf, sizeof buf, " step %lld %.3f ms", static_cast<long long>(a[i].step),
                error_ms[i]);
            latest += buf;
        }
        std::fprintf(table, "rt: worst states:%s\n", latest.c_str());
        // Signed: how the error splits into a constant offset (state 0 takes another path than
        // the timed steps) and jitter.
        {
            auto sorted = signed_ms;
            std::sort(sorted.begin(), sorted.end());
            std::fprintf(table, "rt: signed error (ms): p1 %+.3f p50 %+.3f p99 %+.3f; first:",
                percentile(sorted, 1), percentile(sorted, 50), percentile(sorted, 99));
            for (std::size_t i = 0; i < std::min<std::size_t>(signed_ms.size(), 6); ++i) {
                std::fprintf(table, " %+.3f", signed_ms[i]);
            }
            std::fprintf(table, "\n");
        }
        if (json) {
            std::printf("{\"run_id\":%u,\"outcome\":\"%s\",\"qos\":\"%s\","
                        "\"observer_rt_priority\":%d,\"dt_s\":%g,"
                        "\"duration_s\":%g,\"received\":%lld,\"expected\":%lld,%s,%s,"
                        "\"gap_limit_ms\":%g,\"gaps\":%lld}\n",
                r.run_id, r.outcome.c_str(), reliable ? "reliable" : "monitor", rt_priority, dt_s,
                duration_s, static_cast<long long>(received), static_cast<long long>(expected),
                json_fields("interval", iv).c_str(), json_fields("error", er).c_str(), gap_limit_ms,
                static_cast<long long>(gaps));
        }
        std::fflush(stdout);
        return received > 1 && have_zero ? 0 : 4;
    } catch (const harbour::common::input_error& e) {
        std::fprintf(stderr, "harbour-bench-rt: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "harbour-bench-rt: %s\n", e.what());
        return 1;
    }
}
