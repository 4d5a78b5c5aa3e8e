#!/usr/bin/env bash
# Lockstep co-simulation rate against the DDS round-trip limit, in one go (docs/benchmarks.md,
# "Co-simulation backbone").
#
#   bench/cosim/cosim_bench.sh [BUILD_DIR] [ROUNDS] [REPEAT]
#
# Per round, on the loopback Cyclone config (deploy/dds/cyclonedds-loopback.xml):
#   1. ddsperf ping/pong (domain 100) for 5 s: round trips per second, in ddsperf's default
#      listener mode (the reference: answers on the receive thread, as harbour's nodes do by
#      default) and, for information, in waitset mode;
#   2. harbour-logger + harbour-plant + harbour-pilot (domain 101) and the bench driver
#      harbour-bench-cosim running the 13-heading calm campaign: lockstep steps per second and
#      the campaign's wall time (runs only, and with process start and stop);
#   3. `harbour campaign --conditions calm --headings -90:90:15` (it starts its own logger, plant
#      and pilot): the wall time a user sees.
# Rounds are interleaved so machine load hits both alike; printed are the medians, and the median
# of the per-round ratios: lockstep steps/s over ddsperf round trips/s of the same round, for the
# runs alone (the driver) and for `harbour campaign` as a whole command (its integrated steps, read
# from its log, over its wall time from start to exit: start-up and shut-down included).
# Every child is killed and reaped on exit, whatever happens.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
rounds=${2:-3}
repeat=${3:-3} # campaigns per lockstep measurement (longer = less sensitive to load bursts)
bin=$build/bin
for exe in harbour-plant harbour-pilot harbour-bench-cosim; do
  [[ -x $bin/$exe ]] || { echo "cosim_bench: $bin/$exe missing (build it first)" >&2; exit 2; }
done
command -v ddsperf >/dev/null || { echo "cosim_bench: ddsperf missing (cyclonedds-tools)" >&2; exit 2; }
have_logger=0
[[ -x $bin/harbour-logger ]] && have_logger=1
have_cli=0
[[ -x $bin/harbour && $have_logger == 1 ]] && "$bin/harbour" campaign --help >/dev/null 2>&1 && have_cli=1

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
  [[ $have_logger == 1 ]] && readers=2
  # Start order matters: Cyclone sends a sample to its readers' locators in port order, and a
  # process started earlier gets a lower participant index, hence port. Pilot and plant first
  # put the logger last on every send of the lockstep exchange (measured: ~1.5x the rate of
  # logger-first; docs/benchmarks.md).
  "$bin/harbour-pilot" --domain 101 --log-level warn >"$tmp/pilot.log" 2>&1 &
  procs+=($!)
  "$bin/harbour-plant" --domain 101 --log-level warn --min-state-readers $readers >"$tmp/plant.log" 2>&1 &
  procs+=($!)
  if [[ $have_logger == 1 ]]; then
    rm -f "$tmp"/log.db*
    "$bin/harbour-logger" --domain 101 --db "$tmp/log.db" --log-level warn >"$tmp/logger.log" 2>&1 &
    procs+=($!)
  fi
  pids+=("${procs[@]}")
  "$bin/harbour-bench-cosim" --domain 101 --readers $readers --repeat "$repeat" --quiet >"$tmp/cosim.txt"
  kill -TERM "${procs[@]}"
  for p in "${procs[@]}"; do wait "$p"; done
  t1=$(date +%s.%N)
  # cosim: runs 13R docked D steps N wall W s steps/s R — per 13-run campaign: W/repeat
  awk -v all="$(echo "$t1 - $t0" | bc)" -v r="$repeat" \
    '/^cosim:/ {print $12, $9 / r, all - $9 + $9 / r, $5 / r}' "$tmp/cosim.txt"
}

# The user's command: `harbour campaign` starts logger, plant and pilot itself (own domain).
cli_campaign() {
  local t0 t1
  rm -f "$tmp"/cli.db*
  t0=$(date +%s.%N)
  if "$bin/harbour" campaign --conditions calm --headings -90:90:15 --db "$tmp/cli.db" --domain 102 \
      >"$tmp/cli.txt" 2>&1; then
    t1=$(date +%s.%N)
    echo "$(echo "$t1 - $t0" | bc) $(sqlite3 "$tmp/cli.db" 'select sum(steps) from runs;')"
  else
    cp "$tmp/cli.txt" "$build/cosim_bench_campaign_failure.txt"
    echo "cosim_bench: harbour campaign failed (output in $build/cosim_bench_campaign_failure.txt):" >&2
    tail -3 "$tmp/cli.txt" >&2
    echo "0 0"
  fi
}

echo "cosim_bench: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), logger $([[ $have_logger == 1 ]] && echo yes || echo no), $rounds rounds"
for f in rt rtw steps wall all cli ratio whole; do : >"$tmp/$f"; done
for ((i = 1; i <= rounds; i++)); do
  rt=$(ddsperf_rate listener)
  rtw=$(ddsperf_rate waitset)
  read -r sps wall all docked < <(cosim_run)
  cli=0 cli_steps=0
  [[ $have_cli == 1 ]] && read -r cli cli_steps < <(cli_campaign)
  whole=0
  [[ $cli != 0 ]] && whole=$(echo "scale=3; $cli_steps / $cli / $rt" | bc)
  printf 'round %d: ddsperf %6d round trips/s (waitset mode %6d) | lockstep %6.0f steps/s, campaign %.2f s (%.2f s with process start/stop), %s/13 docked | harbour campaign %.2f s whole, %s steps, ratio %s\n' \
    "$i" "$rt" "$rtw" "$sps" "$wall" "$all" "$docked" "$cli" "$cli_steps" "$whole"
  echo "$cli" >>"$tmp/cli"
  echo "$whole" >>"$tmp/whole"
  echo "scale=3; $sps / $rt" | bc >>"$tmp/ratio"
  echo "$rt" >>"$tmp/rt"; echo "$rtw" >>"$tmp/rtw"; echo "$sps" >>"$tmp/steps"
  echo "$wall" >>"$tmp/wall"; echo "$all" >>"$tmp/all"
done
rt=$(median <"$tmp/rt"); rtw=$(median <"$tmp/rtw"); sps=$(median <"$tmp/steps")
wall=$(median <"$tmp/wall"); all=$(median <"$tmp/all"); cli=$(median <"$tmp/cli")
ratio=$(median <"$tmp/ratio") # per round (the two measured back to back), then the median
whole=$(median <"$tmp/whole")
printf 'median: ddsperf %.0f round trips/s (waitset mode %.0f), lockstep %.0f steps/s, ratio %.2f (runs only); 13-run calm campaign %.2f s wall, %.2f s with process start/stop; harbour campaign %.2f s whole command, ratio %.2f (bar 0.50)\n' \
  "$rt" "$rtw" "$sps" "$ratio" "$wall" "$all" "$cli" "$whole"
