#!/usr/bin/env bash
# The README's main command: set-up, build, then `harbour demo` — the whole paper in one go
# (campaigns in calm water and waves, training, Table 4 predictions, report). Output in DIR
# (default out/): harbour.db, models/, train/, predictions.json, report/index.html.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
./build/release/bin/harbour demo --out "${1:-out}"
