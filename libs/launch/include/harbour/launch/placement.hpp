#pragma once
// CPU placement of a lockstep co-simulation's processes.
//
// In lockstep the plant publishes ShipState(k) and sleeps until the commander (and in waves the
// wave provider) answers; the logger only listens. On a machine with two CPUs three or four busy
// processes share two cores, and the scheduler's choices cost: a hand-over to a process on the
// other CPU is a cross-CPU wake-up (an inter-processor interrupt, dear in a virtual machine),
// and the wave provider often lands on the commander's core while the plant's sits idle. The
// plant and the process it waits on never run at the same time, so pinning that pair to one core
// loses no parallelism and makes their hand-over a local wake-up (docs/benchmarks.md, "Waves
// campaign against calm campaign", `--pin off` against the default: waves 73.8 -> 62.6 us per
// step, calm 55.0 -> 50.1 us).

#include <string>
#include <vector>

namespace harbour::launch {

// Which CPUs each child is pinned to (empty: not pinned).
struct cpu_placement {
    std::vector<int> plant, commander, wave, logger;
    bool pinned() const { return !plant.empty(); }
};

// The placement for `policy` ("auto" or "off"; anything else throws common::input_error naming
// --pin) on the CPUs in `allowed`. Auto, on exactly two CPUs a < b: with a wave provider, plant
// and wave provider on a, commander and logger on b; without, plant and commander on a, logger
// on b. With one CPU there is nothing to place; with three or more each busy process can have a
// core to itself and the scheduler does well: no pinning.
cpu_placement place_cosim(const std::string& policy, bool with_waves, std::vector<int> allowed);

// The CPUs this process may run on (sched_getaffinity); empty if that fails.
std::vector<int> allowed_cpus();

} // namespace harbour::launch
