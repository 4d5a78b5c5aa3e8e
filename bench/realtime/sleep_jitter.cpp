// harbour-bench-sleep: how late this machine wakes a thread from an absolute sleep, with nothing
// else in the way (no DDS, no plant): the floor under bench/realtime/rt_bench.sh's numbers.
//
//   harbour-bench-sleep [DEADLINES] [PERIOD_MS]     (default 300 deadlines 100 ms apart)
//
// Sleeps on absolute CLOCK_MONOTONIC deadlines, at SCHED_FIFO 20 when permitted, and prints the
// lateness distribution (ms) and how many deadlines were missed by more than 1 ms.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sched.h>
#include <vector>

int main(int argc, char** argv)
{
    const int n = argc > 1 ? std::atoi(argv[1]) : 300;
    const long period_ns = (argc > 2 ? std::atol(argv[2]) : 100) * 1'000'000L;
    if (n <= 0 || period_ns <= 0) {
        std::fprintf(stderr, "harbour-bench-sleep: DEADLINES and PERIOD_MS must be > 0\n");
        return 2;
    }
    sched_param sp{};
    sp.sched_priority = 20;
    const bool fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
    timespec due{};
    clock_gettime(CLOCK_MONOTONIC, &due);
    std::vector<double> late_ms;
    late_ms.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        due.tv_nsec += period_ns;
        while (due.tv_nsec >= 1'000'000'000L) {
            due.tv_nsec -= 1'000'000'000L;
            ++due.tv_sec;
        }
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, nullptr) != 0) { }
        timespec now{};
        clock_gettime(CLOCK_MONOTONIC, &now);
        late_ms.push_back(static_cast<double>(now.tv_sec - due.tv_sec) * 1e3
            + static_cast<double>(now.tv_nsec - due.tv_nsec) * 1e-6);
    }
    std::sort(late_ms.begin(), late_ms.end());
    const auto q = [&](double p) {
        return late_ms[std::min(late_ms.size() - 1, static_cast<std::size_t>(p * late_ms.size()))];
    };
    const auto over
        = std::count_if(late_ms.begin(), late_ms.end(), [](double l) { return l > 1.0; });
    std::printf("sleep: %d deadlines %ld ms apart, %s; late p50 %.3f ms, p99 %.3f ms, max %.3f ms; "
                "%ld over 1 ms\n",
        n, period_ns / 1'000'000L, fifo ? "SCHED_FIFO 20" : "time-shared", q(0.5), q(0.99),
        late_ms.back(), static_cast<long>(over));
    return 0;
}
