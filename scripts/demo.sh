#!/usr/bin/env bash
# The README's main command: set-up, build, then the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
out=${1:-out}
mkdir -p "$out"
./build/release/bin/harbour simulate --initial 0,0,0 --rudder-deg 0 --rpm 600 --duration 200 \
  --out "$out/simulate.csv"
echo "demo: open-loop run of 200 s at 600 rpm written to $out/simulate.csv"
