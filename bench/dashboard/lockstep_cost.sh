#!/usr/bin/env bash
# What an open dashboard costs a lockstep campaign (docs/benchmarks.md, "Dashboard on a lockstep
# campaign").
#
#   bench/dashboard/lockstep_cost.sh [BUILD_DIR] [ROUNDS] [STARTS] [PAGE]
#
# Per round, on the loopback Cyclone config and domain 205: `harbour campaign --conditions calm
# --starts random:STARTS:7` alone, then the same campaign with harbour-dashboard on its domain
# and a page open on it (PAGE: ws, a bare WebSocket client; chromium, the real page in Debian's
# chromium; default ws). Rounds alternate which goes first, so load drifts hit both alike. Printed:
# each campaign's wall time (its own "runs … s wall"), the medians, the median of the per-round
# ratios, the states the page got, and whether every run of every campaign was logged complete.
# Every child is stopped and reaped on exit, whatever happens.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
rounds=${2:-5}
starts=${3:-60}
page=${4:-ws}
bin=$build/bin
for exe in harbour harbour-dashboard; do
  [[ -x $bin/$exe ]] || { echo "lockstep_cost: $bin/$exe missing (build it first)" >&2; exit 2; }
done
[[ $page == ws || $page == chromium || $page == none ]] || { echo "lockstep_cost: PAGE must be ws, chromium or none" >&2; exit 2; }
command -v node >/dev/null || { echo "lockstep_cost: node missing (scripts/install-deps.sh)" >&2; exit 2; }

export CYCLONEDDS_URI=file://$root/deploy/dds/cyclonedds-loopback.xml
domain=205
tmp=$(mktemp -d)
dash_pid=""
page_pid=""
stop_watchers() {
  if [[ -n $page_pid ]]; then kill -TERM "$page_pid" 2>/dev/null || true; wait "$page_pid" 2>/dev/null || true; page_pid=""; fi
  if [[ -n $dash_pid ]]; then kill -TERM "$dash_pid" 2>/dev/null || true; wait "$dash_pid" 2>/dev/null || true; dash_pid=""; fi
}
cleanup() { stop_watchers; rm -rf "$tmp"; }
trap cleanup EXIT

start_watchers() {
  [[ $page == none ]] && return 0 # the noise floor: the same campaign twice, nothing watching
  "$bin/harbour-dashboard" --domain ${DASHBOARD_DOMAIN:-$domain} --http 127.0.0.1:0 >"$tmp/dash.log" 2>&1 &
  dash_pid=$!
  local url
  # The dashboard's start-up line names the port it listens on.
  url=$(timeout 10 tail -n +1 -f "$tmp/dash.log" | grep -m1 -o 'http://127\.0\.0\.1:[0-9]*/' || true)
  [[ -n $url ]] || { echo "lockstep_cost: the dashboard did not start" >&2; cat "$tmp/dash.log" >&2; exit 1; }
  node "$root/bench/dashboard/page.js" "$page" "$url" >"$tmp/page.out" 2>"$tmp/page.err" &
  page_pid=$!
  # The campaign starts once the page is open (the client says so), so that neither the page's
  # start-up (node, or a whole chromium) nor its first frames overlap the measured runs.
  timeout 30 tail -n +1 -f "$tmp/page.err" | grep -m1 -q 'page: open' || true
}

# campaign NAME → prints the wall seconds of its runs; fails unless every run docked and logged
campaign() {
  local db=$tmp/$1.db
  rm -f "$db" "$db"-wal "$db"-shm
  "$bin/harbour" campaign --conditions calm --starts "random:$starts:7" --db "$db" \
    --domain $domain --quiet >"$tmp/$1.out" 2>&1 || { cat "$tmp/$1.out" >&2; exit 1; }
  local wall
  wall=$(grep -o 'runs [0-9.]* s wall' "$tmp/$1.out" | awk '{print $2}')
  local total complete
  total=$("$bin/harbour" runs --db "$db" --json | node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>{const r=JSON.parse(s);const a=Array.isArray(r)?r:r.runs;console.log(a.length+" "+a.filter(x=>x.complete===true).length)})')
  complete=${total#* }
  total=${total% *}
  [[ $total == "$starts" && $complete == "$starts" ]] || { echo "lockstep_cost: $1: $complete of $total runs logged complete (want $starts)" >&2; exit 1; }
  echo "$wall"
}

alone=()
watched=()
ratios=()
states_total=0
echo "lockstep_cost: $rounds rounds of $starts calm lockstep runs, alone and with the dashboard and a $page page"
for r in $(seq "$rounds"); do
  if (( r % 2 == 1 )); then
    a=$(campaign alone)
    start_watchers; w=$(campaign watched); stop_watchers
  else
    start_watchers; w=$(campaign watched); stop_watchers
    a=$(campaign alone)
  fi
  n=$(grep -so 'page: [0-9]* states' "$tmp/page.out" | awk '{print $2}' || true)
  states_total=$((states_total + ${n:-0}))
  ratio=$(awk -v a="$a" -v w="$w" 'BEGIN{printf "%.4f", w/a}')
  alone+=("$a"); watched+=("$w"); ratios+=("$ratio")
  echo "round $r: alone $a s, with dashboard $w s, ratio $ratio, page got ${n:-0} states; every run logged complete"
done
median() { printf '%s\n' "$@" | sort -g | awk '{v[NR]=$1} END{ if (NR%2) print v[(NR+1)/2]; else printf "%.4f\n", (v[NR/2]+v[NR/2+1])/2 }'; }
ma=$(median "${alone[@]}"); mw=$(median "${watched[@]}"); mr=$(median "${ratios[@]}")
echo "median: alone $ma s, with dashboard $mw s; median ratio $mr ($(awk -v r="$mr" 'BEGIN{printf "%+.1f", (r-1)*100}') %); page states $states_total"
