#!/usr/bin/env bash
# Regenerates docs/speed-after-cut.png: `harbour speed-cut` (in-process dynamics + waves) writes
# the speed records, scripts/plot-speed-after-cut.py draws them. Usage:
#   scripts/speed-after-cut.sh [BIN_DIR] [OUT.png]     (default build/release/bin, docs/…png)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release/bin}
out=${2:-docs/speed-after-cut.png}
csv=$(mktemp --suffix=.csv)
trap 'rm -f "$csv"' EXIT
"$bin/harbour" speed-cut --out "$csv"
"${PYTHON:-/usr/bin/python3}" scripts/plot-speed-after-cut.py "$csv" "$out"
