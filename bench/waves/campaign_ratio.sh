#!/usr/bin/env bash
# Waves campaign against calm campaign wall time (bar: waves ≤ 2× calm; docs/benchmarks.md),
# interleaved so machine load hits both alike.
#
#   bench/waves/campaign_ratio.sh [BUILD_DIR] [ROUNDS] [CAMPAIGN FLAGS...]
#
# Extra flags go to both campaigns, e.g. `--pin off` to leave CPU placement to the scheduler.
#
# Per round: `harbour campaign --conditions calm` then `--conditions waves` (13 headings of the
# paper's Table 3, lockstep, logger + plant + pilot [+ harbour-wave] as processes, domain 105),
# each into a fresh log. Reports per campaign the runs' wall time (discovery excluded) and the
# steps integrated (from the table) and the whole command's wall time, then the medians: the
# campaign ratio (runs only, and whole command) and the per-step ratio (the waves runs are longer
# in sim time: the drift slows the boat, so they have more steps).
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
rounds=${2:-5}
shift $(($# < 2 ? $# : 2))
extra=("$@")
bin=$build/bin
for exe in harbour harbour-plant harbour-pilot harbour-logger harbour-wave; do
  [[ -x $bin/$exe ]] || { echo "campaign_ratio: $bin/$exe missing (build it first)" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

run() { # condition round → "wall_s steps total_s"
  local out=$tmp/$1-$2.txt t0 t1
  t0=$(date +%s.%N)
  if ! "$bin/harbour" campaign --db "$tmp/$1-$2.db" --conditions "$1" --domain 105 --quiet "${extra[@]}" >"$out" 2>&1; then
    echo "campaign_ratio: $1 campaign failed:" >&2; cat "$out" >&2; exit 1
  fi
  t1=$(date +%s.%N)
  local wall steps
  wall=$(sed -n 's/.*runs \([0-9.]*\) s wall.*/\1/p' "$out")
  steps=$(awk '$4 == "DOCKED" {s += $9} END {print s}' "$out")
  echo "$wall $steps $(awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}')"
}

: >"$tmp/calm"; : >"$tmp/waves"
for ((i = 1; i <= rounds; i++)); do
  for c in calm waves; do
    read -r wall steps total < <(run "$c" "$i")
    echo "$wall $steps $total" >>"$tmp/$c"
    printf 'round %d %-5s: runs %6.2f s wall, %6d steps, %6.1f us/step; whole command %6.2f s\n' \
      "$i" "$c" "$wall" "$steps" "$(awk -v w="$wall" -v s="$steps" 'BEGIN {print 1e6 * w / s}')" "$total"
  done
done
# Paired statistics: each round's waves campaign against the calm campaign run just before it
# (machine load drifts over minutes and moves both), then the median over rounds. The ratio of
# the two medians is printed as well.
paste "$tmp/calm" "$tmp/waves" >"$tmp/pairs" # calm: wall steps total | waves: wall steps total
r_runs=$(awk '{print $4 / $1}' "$tmp/pairs" | median)
r_step=$(awk '{print ($4 / $5) / ($1 / $2)}' "$tmp/pairs" | median)
r_total=$(awk '{print $6 / $3}' "$tmp/pairs" | median)
cw=$(awk '{print $1}' "$tmp/calm" | median); ww=$(awk '{print $1}' "$tmp/waves" | median)
ct=$(awk '{print $3}' "$tmp/calm" | median); wt=$(awk '{print $3}' "$tmp/waves" | median)
cs=$(awk '{print 1e6 * $1 / $2}' "$tmp/calm" | median); ws=$(awk '{print 1e6 * $1 / $2}' "$tmp/waves" | median)
printf 'per-round ratio waves/calm, median of %d: runs %.2f, per step %.2f, whole command %.2f\n' \
  "$rounds" "$r_runs" "$r_step" "$r_total"
printf 'medians: calm runs %.2f s (%.1f us/step), whole %.2f s; waves runs %.2f s (%.1f us/step), whole %.2f s; ratio of medians: runs %.2f, whole %.2f (load %s)\n' \
  "$cw" "$cs" "$ct" "$ww" "$ws" "$wt" "$(awk -v a="$ww" -v b="$cw" 'BEGIN {print a / b}')" \
  "$(awk -v a="$wt" -v b="$ct" 'BEGIN {print a / b}')" "$(cut -d' ' -f1-3 /proc/loadavg)"
