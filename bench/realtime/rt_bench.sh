#!/usr/bin/env bash
# Real time at warp 1: does the plant publish ShipState every dt, as a separate subscriber sees it?
#
#   bench/realtime/rt_bench.sh [BUILD_DIR] [DURATION_S]
#
# Starts harbour-pilot and harbour-plant on a private domain (RT_DOMAIN, default 181) on the
# loopback Cyclone config (deploy/dds/cyclonedds-loopback.xml), runs harbour-bench-rt for one
# real-time run of DURATION_S (default 60) sim seconds at dt RT_DT (default 0.1 s) with reader QoS
# RT_QOS (monitor, the default: best effort; or reliable), prints its distribution and the
# plant's warnings, and exits 1 when the bar is missed: p99
# timing error > 1 ms, or any gap between states > dt + 5 ms (or fewer states than the run has).
# The observer runs at SCHED_FIFO RT_OBSERVER_PRIO (default 20; 0: time-shared) on CPU
# RT_OBSERVER_CPU (default: the first CPU this script may use, where the plant's first real-time
# thread writes the states; "any": not pinned), so that it measures the plant rather than its own
# wait for a CPU or a cross-CPU wake-up. Every child is killed and reaped on exit, whatever
# happens.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
duration=${2:-60}
domain=${RT_DOMAIN:-181}
dt=${RT_DT:-0.1}
qos=${RT_QOS:-monitor}
observer_prio=${RT_OBSERVER_PRIO:-20}
first_cpu=$(taskset -pc $$ | sed 's/.*: *//; s/[-,].*//')
observer_cpu=${RT_OBSERVER_CPU:-$first_cpu}
pin=()
[[ $observer_cpu == any ]] || pin=(taskset -c "$observer_cpu")
bin=$build/bin
for exe in harbour-plant harbour-pilot harbour-bench-rt; do
  [[ -x $bin/$exe ]] || { echo "rt_bench: $bin/$exe missing (build it first)" >&2; exit 2; }
done

export CYCLONEDDS_URI=file://$root/deploy/dds/cyclonedds-loopback.xml
tmp=$(mktemp -d)
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    # A child that does not leave within 3 s of SIGTERM is killed.
    for _ in $(seq 30); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

echo "rt_bench: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), domain $domain, ${duration} s at dt $dt s, reader $qos, observer priority $observer_prio on CPU $observer_cpu"
"$bin/harbour-pilot" --domain "$domain" --log-level warn >"$tmp/pilot.log" 2>&1 &
pids+=($!)
"$bin/harbour-plant" --domain "$domain" --log-level "${RT_PLANT_LOG:-info}" >"$tmp/plant.log" 2>&1 &
pids+=($!)

rc=0
"${pin[@]}" "$bin/harbour-bench-rt" --domain "$domain" --duration "$duration" --dt "$dt" --qos "$qos" \
  --rt-priority "$observer_prio" --json >"$tmp/rt.json" || rc=$?
echo "rt_bench: load after $(cut -d' ' -f1-3 /proc/loadavg)"
grep -h -E "warn|error" "$tmp/plant.log" | sed 's/^/plant: /' || true
if [[ $rc != 0 ]]; then
  echo "rt_bench: harbour-bench-rt failed (exit $rc)" >&2
  sed 's/^/pilot: /' "$tmp/pilot.log" | tail -5 >&2
  sed 's/^/plant: /' "$tmp/plant.log" | tail -5 >&2
  exit "$rc"
fi
cat "$tmp/rt.json"

field() { grep -o "\"$1\":[-0-9.e+naif]*" "$tmp/rt.json" | cut -d: -f2; }
p99=$(field error_p99_ms)
gaps=$(field gaps)
received=$(field received)
expected=$(field expected)
fail=0
awk -v p="$p99" 'BEGIN { exit !(p <= 1.0) }' || { echo "rt_bench: FAIL p99 timing error $p99 ms > 1 ms"; fail=1; }
[[ $gaps == 0 ]] || { echo "rt_bench: FAIL $gaps gaps > dt + 5 ms"; fail=1; }
((received >= expected)) || { echo "rt_bench: FAIL $received of $expected states"; fail=1; }
((fail == 0)) && echo "rt_bench: PASS (p99 timing error $p99 ms <= 1 ms, no gap > dt + 5 ms, $received of $expected states)"
exit "$fail"
