#!/usr/bin/env bash
# Lockstep co-simulation rate against the DDS round-trip limit, in one go (issue 3, bench).
#
#   bench/cosim/cosim_bench.sh [BUILD_DIR] [ROUNDS]
#
# Per round, on the loopback Cyclone config (deploy/dds/cyclonedds-loopback.xml):
#   1. ddsperf ping/pong (domain 100) for 5 s: round trips per second, in ddsperf's default
#      listener mode (the reference: answers on the receive thread, as harbour's nodes do by
#      default) and, for information, in waitset mode;
#   2. harbour-logger + harbour-plant + harbour-pilot (domain 101) and the bench driver
#      harbour-bench-cosim running the 13-heading calm campaign: lockstep steps per second and
#      the campaign's wall time (runs only, and with process start and stop).
# Rounds are interleaved so machine load hits both alike; the medians and their ratio are
# printed. Every child is killed and reaped on exit, whatever happens.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
rounds=${2:-3}
bin=$build/bin
for exe in harbour-plant harbour-pilot harbour-bench-cosim; do
  [[ -x $bin/$exe ]] || { echo "cosim_bench: $bin/$exe missing (build it first)" >&2; exit 2; }
done
command -v ddsperf >/dev/null || { echo "cosim_bench: ddsperf missing (cyclonedds-tools)" >&2; exit 2; }
have_logger=0
[[ -x $bin/harbour-logger ]] && have_logger=1

export CYCLONEDDS_URI=file://$root/deploy/dds/cyclonedds-loopback.xml
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

# $1: listener (ddsperf's default) or waitset
ddsperf_rate() {
  ddsperf -i 100 -D 7 pong "$1" >/dev/null 2>&1 &
  local pong=$!
  pids+=("$pong")
  ddsperf -i 100 -D 6 ping "$1" >"$tmp/ping.txt" 2>&1 || true
  kill -TERM "$pong" 2>/dev/null || true
  wait "$pong" 2>/dev/null || true
  # One "cnt N" per second of round trips; the first second includes discovery: skip it.
  grep -o 'cnt [0-9]*' "$tmp/ping.txt" | awk 'NR>1 {s+=$2; n++} END {if (n) printf "%.0f\n", s/n; else print 0}'
}

cosim_run() {
  local t0 t1 readers=1 procs=()
  t0=$(date +%s.%N)
  if [[ $have_logger == 1 ]]; then
    rm -f "$tmp"/log.db*
    "$bin/harbour-logger" --domain 101 --db "$tmp/log.db" --log-level warn >"$tmp/logger.log" 2>&1 &
    procs+=($!); readers=2
  fi
  "$bin/harbour-plant" --domain 101 --log-level warn --min-state-readers $readers >"$tmp/plant.log" 2>&1 &
  procs+=($!)
  "$bin/harbour-pilot" --domain 101 --log-level warn >"$tmp/pilot.log" 2>&1 &
  procs+=($!)
  pids+=("${procs[@]}")
  "$bin/harbour-bench-cosim" --domain 101 --readers $readers --quiet >"$tmp/cosim.txt"
  kill -TERM "${procs[@]}"
  for p in "${procs[@]}"; do wait "$p"; done
  t1=$(date +%s.%N)
  # cosim: runs 13 docked 13 steps N wall W s steps/s R
  awk -v all="$(echo "$t1 - $t0" | bc)" '/^cosim:/ {print $12, $9, all, $5}' "$tmp/cosim.txt"
}

echo "cosim_bench: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), logger $([[ $have_logger == 1 ]] && echo yes || echo no), $rounds rounds"
for f in rt rtw steps wall all; do : >"$tmp/$f"; done
for ((i = 1; i <= rounds; i++)); do
  rt=$(ddsperf_rate listener)
  rtw=$(ddsperf_rate waitset)
  read -r sps wall all docked < <(cosim_run)
  printf 'round %d: ddsperf %6d round trips/s (waitset mode %6d) | lockstep %6.0f steps/s, campaign %.2f s (%.2f s with process start/stop), %s/13 docked\n' \
    "$i" "$rt" "$rtw" "$sps" "$wall" "$all" "$docked"
  echo "$rt" >>"$tmp/rt"; echo "$rtw" >>"$tmp/rtw"; echo "$sps" >>"$tmp/steps"
  echo "$wall" >>"$tmp/wall"; echo "$all" >>"$tmp/all"
done
rt=$(median <"$tmp/rt"); rtw=$(median <"$tmp/rtw"); sps=$(median <"$tmp/steps")
wall=$(median <"$tmp/wall"); all=$(median <"$tmp/all")
ratio=$(echo "scale=3; $sps / $rt" | bc)
printf 'median: ddsperf %.0f round trips/s (waitset mode %.0f), lockstep %.0f steps/s, ratio %.2f (bar 0.50); 13-run calm campaign %.2f s wall, %.2f s with process start/stop (bar 5 s)\n' \
  "$rt" "$rtw" "$sps" "$ratio" "$wall" "$all"
