#!/usr/bin/env bash
# What DDS-Security costs (docs/benchmarks.md, "DDS-Security"): the same lockstep campaign
# without and with security, alternating which goes first each round.
#
#   bench/security/cost.sh [BUILD_DIR] [ROUNDS] [STARTS]
#
# Per round, on the loopback Cyclone config and domain 206: `harbour campaign --conditions calm
# --starts random:STARTS:7` plain, then with --security (a directory made once by `harbour
# security init`: authentication, access control, payload encryption). A lockstep step is one
# round trip plant → commander → plant, so steps per second of run wall time is the round-trip
# rate. Printed: per campaign its steps, run wall time and steps/s; then the medians and the
# median of the per-round ratios; the start-up (discovery) time of each too.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
rounds=${2:-5}
starts=${3:-40}
h=$build/bin/harbour
[[ -x $h ]] || { echo "cost.sh: $h missing (build it first)" >&2; exit 2; }
export CYCLONEDDS_URI=file://$root/deploy/dds/cyclonedds-loopback.xml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$h" security init "$tmp/sec" --days 2 >/dev/null

# One campaign: prints "STEPS WALL_S DISCOVERY_S".
run() { # plain|secured
  local extra=() db=$tmp/$1-$RANDOM.db out
  [[ $1 == secured ]] && extra=(--security "$tmp/sec")
  out=$("$h" campaign --conditions calm --starts "random:$starts:7" --db "$db" --domain 206 \
    --quiet "${extra[@]}")
  local wall disc steps
  wall=$(grep -o 'runs [0-9.]* s wall' <<<"$out" | awk '{print $2}')
  disc=$(grep -o 'discovery [0-9.]* s' <<<"$out" | awk '{print $2}')
  steps=$(sqlite3 "$db" "select count(*) from commands")
  grep -q "$starts of $starts docked" <<<"$out" || { echo "cost.sh: a $1 campaign did not dock every run" >&2; exit 1; }
  echo "$steps $wall $disc"
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

printf "%-6s %-8s %8s %9s %10s %12s\n" round kind steps wall_s steps_per_s discovery_s
: >"$tmp/plain" ; : >"$tmp/secured"; : >"$tmp/ratio"
for r in $(seq "$rounds"); do
  order=(plain secured)
  (( r % 2 == 0 )) && order=(secured plain)
  declare -A rate
  for kind in "${order[@]}"; do
    read -r steps wall disc < <(run "$kind")
    rate[$kind]=$(awk -v s="$steps" -v w="$wall" 'BEGIN {printf "%.0f", s / w}')
    printf "%-6s %-8s %8s %9s %10s %12s\n" "$r" "$kind" "$steps" "$wall" "${rate[$kind]}" "$disc"
    echo "${rate[$kind]} $disc" >>"$tmp/$kind"
  done
  awk -v p="${rate[plain]}" -v s="${rate[secured]}" 'BEGIN {printf "%.3f\n", s / p}' >>"$tmp/ratio"
done
echo
for kind in plain secured; do
  echo "$kind: median $(cut -d' ' -f1 "$tmp/$kind" | median) round trips/s, median discovery $(cut -d' ' -f2 "$tmp/$kind" | median) s"
done
echo "secured / plain round-trip rate: median ratio $(median <"$tmp/ratio") over $rounds rounds"
