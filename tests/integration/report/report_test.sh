#!/usr/bin/env bash
# The demo's report on a real log: a calm and a waves campaign (26 runs through real processes,
# a few seconds), then scripts/report/harbour_report.py on that log must write the report with a
# campaign figure per condition. CTest's timeout (60 s) catches a report that scans the log per
# sample (a query without the vessel key took minutes on the demo's log).
#   tests/integration/report/report_test.sh BIN_DIR
set -euo pipefail
bin=$(cd "${1:?usage: report_test.sh BIN_DIR}" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin/harbour" campaign --conditions calm,waves --db "$work/runs.db" --domain 97 --quiet >"$work/campaign.out" 2>&1 \
  || { cat "$work/campaign.out"; exit 1; }
grep -q "26 of 26 docked" "$work/campaign.out" || { tail -3 "$work/campaign.out"; exit 1; }
start=$(date +%s.%N)
/usr/bin/python3 "$bin/../share/harbour/report/harbour_report.py" --db "$work/runs.db" --out "$work/report" \
  >"$work/report.out" 2>&1 || { cat "$work/report.out"; exit 1; }
took=$(echo "$(date +%s.%N) - $start" | bc)
for f in index.html campaign_calm.png campaign_waves.png; do
  [[ -s $work/report/$f ]] || { echo "FAIL: no $f"; ls "$work/report"; exit 1; }
done
grep -q "campaign_waves.png" "$work/report/index.html" || { echo "FAIL: index.html does not show the waves campaign"; exit 1; }
echo "report of 26 runs in ${took} s: $(ls "$work/report" | wc -l) files"
