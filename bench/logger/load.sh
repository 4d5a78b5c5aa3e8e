#!/usr/bin/env bash
# The logger under load (docs/benchmarks.md, "The logger under load"), against SQLite's own
# batched insert rate measured in the same run.
#
#   bench/logger/load.sh [BUILD_DIR] [VESSELS] [RUNS]
#
# 1. A lockstep campaign of RUNS random starts spread over VESSELS vessels at once (`harbour
#    campaign --vessels`, loopback, domain 207): every step is one ShipState and one ShipCommand
#    the logger must keep. Printed: the samples logged, the run wall time, the sustained
#    samples/s, that rate as a multiple of the nominal one (one boat at 10 Hz: 20 samples/s),
#    whether every run is logged complete with no gap, and `PRAGMA integrity_check`.
# 2. SQLite alone: as many state and command rows, made by SQLite itself in key order, inserted
#    into a fresh file with the logger's own schema (taken from that log) and journal settings,
#    1000 of each per transaction, from the sqlite3 shell: what the engine does without DDS,
#    decoding or the logger's checks.
# 3. The ratio of the two.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
vessels=${2:-8}
runs=${3:-64}
h=$build/bin/harbour
[[ -x $h ]] || { echo "load.sh: $h missing (build it first)" >&2; exit 2; }
command -v sqlite3 >/dev/null || { echo "load.sh: sqlite3 missing" >&2; exit 2; }
export CYCLONEDDS_URI=file://$root/deploy/dds/cyclonedds-loopback.xml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ms() { echo $(( $(date +%s%N) / 1000000 )); }

echo "load.sh: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); $runs random starts over $vessels vessels"
out=$("$h" campaign --conditions calm --starts "random:$runs:11" --vessels "$vessels" \
  --db "$tmp/log.db" --domain 207 --quiet)
wall=$(grep -o 'runs [0-9.]* s wall' <<<"$out" | awk '{print $2}')
read -r states commands < <(sqlite3 -separator ' ' "$tmp/log.db" \
  "select (select count(*) from states), (select count(*) from commands)")
read -r n complete gaps < <(sqlite3 -separator ' ' "$tmp/log.db" \
  "select count(*), sum(complete = 1), coalesce(sum(gaps), 0) from runs")
integrity=$(sqlite3 "$tmp/log.db" "pragma integrity_check")
samples=$((states + commands))
rate=$(awk -v s="$samples" -v w="$wall" 'BEGIN {printf "%.0f", s / w}')
echo "logger: $samples samples ($states states, $commands commands) in $wall s of runs:" \
  "$rate samples/s = $(awk -v r="$rate" 'BEGIN {printf "%.0f", r / 20}')x one boat at 10 Hz;" \
  "runs complete $complete/$n, gaps $gaps, integrity $integrity"

# SQLite alone, the same rows into the same schema.
sqlite3 "$tmp/log.db" ".schema states" ".schema commands" >"$tmp/schema.sql"
sqlite3 "$tmp/raw.db" <"$tmp/schema.sql"
{
  echo "pragma journal_mode=wal; pragma synchronous=normal;"
  batches=$(( (states + 999) / 1000 ))
  for b in $(seq 0 $((batches - 1))); do
    lo=$((b * 1000)) hi=$((b * 1000 + 999))
    # Rows of the logger's shape in key order, made by SQLite itself (nothing read).
    echo "begin;"
    echo "with recursive c(i) as (select $lo union all select i + 1 from c where i < $hi)" \
      "insert into states (vessel_id, run_id, step, t, x, y, psi, u, v, r, valid, measured_ns)" \
      "select 'boat' || (i % $vessels), i / 4000, i % 4000, i * 0.1, i * 0.5, i * 0.25, 0.3, 0.7," \
      "0.01, 0.001, 7, i * 100000000 from c;"
    echo "with recursive c(i) as (select $lo union all select i + 1 from c where i < $hi)" \
      "insert into commands (vessel_id, run_id, step, t, rudder, rpm, source)" \
      "select 'boat' || (i % $vessels), i / 4000, i % 4000, i * 0.1, 0.2, 600.0, 'PILOT' from c;"
    echo "commit;"
  done
} >"$tmp/insert.sql"
t0=$(ms)
sqlite3 "$tmp/raw.db" ".read $tmp/insert.sql" >/dev/null
t1=$(ms)
raw=$(awk -v s="$((batches * 2000))" -v t="$((t1 - t0))" 'BEGIN {printf "%.0f", s / (t / 1000)}')
echo "sqlite alone: as many rows ($((batches * 2000))) in $((t1 - t0)) ms: $raw rows/s (1000-row transactions)"
echo "logger / sqlite: $(awk -v a="$rate" -v b="$raw" 'BEGIN {printf "%.2f", a / b}')"
