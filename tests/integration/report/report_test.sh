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
# The demo's beyond-the-paper stage hands the report its evaluations (harbour evaluate --json).
cat >"$work/beyond.json" <<'JSON'
[{"name": "random starts, calm", "rounds": 2, "round_runs": 16, "berths": false,
  "before": {"docked": 41, "total": 50, "time_s": {"p10": 101.0, "p50": 150.5, "p90": 205.0}, "failures": [{}, {}]},
  "after": {"docked": 50, "total": 50, "time_s": {"p10": 110.0, "p50": 160.2, "p90": 215.0}, "failures": []}},
 {"name": "random starts and berths, calm", "rounds": 2, "round_runs": 16, "berths": true,
  "before": {"docked": 12, "total": 50, "time_s": {"p10": null, "p50": null, "p90": null}, "failures": []},
  "after": {"docked": 47, "total": 50, "time_s": {"p10": 99.0, "p50": 149.0, "p90": 230.0}, "failures": [{}, {}, {}]}}]
JSON
start=$(date +%s.%N)
/usr/bin/python3 "$bin/../share/harbour/report/harbour_report.py" --db "$work/runs.db" --out "$work/report" \
  --beyond "$work/beyond.json" >"$work/report.out" 2>&1 || { cat "$work/report.out"; exit 1; }
took=$(echo "$(date +%s.%N) - $start" | bc)
for f in index.html campaign_calm.png campaign_waves.png; do
  [[ -s $work/report/$f ]] || { echo "FAIL: no $f"; ls "$work/report"; exit 1; }
done
grep -q "campaign_waves.png" "$work/report/index.html" || { echo "FAIL: index.html does not show the waves campaign"; exit 1; }
[[ -s $work/report/beyond.png ]] || { echo "FAIL: no beyond.png"; exit 1; }
for want in "Beyond the paper" "41/50" "50/50" "47/50" "<td>160.2</td>"; do
  grep -qF "$want" "$work/report/index.html" || { echo "FAIL: index.html lacks '$want'"; exit 1; }
done
echo "report of 26 runs in ${took} s: $(ls "$work/report" | wc -l) files"
