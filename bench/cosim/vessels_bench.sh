#!/usr/bin/env bash
# Runs per second of a random-start campaign spread over K vessels in parallel, K = 1, 2, 4, 8,
# side by side in one go (each into a fresh log, on its own domain, loopback only):
#
#   bench/cosim/vessels_bench.sh [BUILD_DIR] [RUNS] [K ...]
#
# For each K: `harbour campaign --conditions calm --starts random:RUNS --vessels K`, timed as a
# whole command (processes started, runs, shutdown); then the log is read back for the steps and
# whether every run is logged complete. Prints one line per K and a table. The same seed every
# time, so every K flies exactly the same runs (and their logs are the same).
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
runs=${2:-200}
shift $(( $# > 2 ? 2 : $# ))
ks=("$@")
[[ ${#ks[@]} -gt 0 ]] || ks=(1 2 4 8)
bin=$build/bin
[[ -x $bin/harbour ]] || { echo "vessels_bench: $bin/harbour missing (build it first)" >&2; exit 2; }
command -v sqlite3 >/dev/null || { echo "vessels_bench: sqlite3 missing" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "vessels_bench: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $runs random starts per K"
printf '%4s %8s %10s %10s %12s %9s %9s\n' K wall_s runs/s steps/s complete docked exit
domain=205
for k in "${ks[@]}"; do
  db=$tmp/k$k.db
  t0=$(date +%s.%N)
  rc=0
  "$bin/harbour" campaign --conditions calm --starts "random:$runs" --vessels "$k" --db "$db" \
    --domain "$domain" --quiet >"$tmp/k$k.txt" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  domain=$((domain + 1))
  wall=$(echo "$t1 - $t0" | bc)
  read -r n steps complete docked < <(sqlite3 -separator ' ' "$db" \
    "select count(*), sum(steps), sum(complete = 1), sum(outcome = 'DOCKED') from runs;")
  printf '%4d %8.2f %10.1f %10.0f %8s/%-4s %9s %9s\n' "$k" "$wall" \
    "$(echo "$n / $wall" | bc -l)" "$(echo "$steps / $wall" | bc -l)" "$complete" "$n" "$docked" "$rc"
done
