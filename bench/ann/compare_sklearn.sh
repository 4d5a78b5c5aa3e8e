#!/usr/bin/env bash
# Side-by-side benchmark of `harbour train` against scikit-learn's MLPRegressor: the
# same exported dataset, split, scalers and hyperparameters, one configuration at a time, both
# single-threaded. Prints seconds per configuration, test MSE of each and the ratios; writes
# OUT/results.jsonl and OUT/table.md.
#
#   bench/ann/compare_sklearn.sh [--db LOG] [--build DIR] [--epochs N] [--out DIR]
#                                [--seeds "0 1 2"] [--configs "relu:5:15 tanh:3:9 ..."]
#
# The split is the same for every run (--split-seed 0); each seed changes the initial weights
# and batch order of both trainers, since one seed's test MSE says little (SGD noise).
#
# Without --db it runs a calm campaign first (harbour campaign --conditions calm: the paper's
# 13 headings with the known-good pilot), so the data are real docking runs.
# Needs: a Release build (harbour, harbour-plant, harbour-pilot, harbour-logger for the
# campaign) and python3 with scikit-learn (Debian python3-sklearn; HARBOUR_BENCH_DEPS=1
# scripts/install-deps.sh installs it).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build="$root/build/release"
db=""
epochs=5000
seeds="0"
out=""
configs="relu:5:15 tanh:3:9 logistic:2:12 identity:1:6 relu:2:6"

while [[ $# -gt 0 ]]; do
  case "$1" in
    --db) db=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --epochs) epochs=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --configs) configs=$2; shift 2 ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) echo "compare_sklearn.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done

harbour="$build/bin/harbour"
[[ -x "$harbour" ]] || { echo "compare_sklearn.sh: no $harbour (build first)" >&2; exit 1; }
# Debian's scikit-learn lives in the system python; a pyenv/venv python3 may not see it.
python=${PYTHON:-}
if [[ -z "$python" ]]; then
  for p in /usr/bin/python3 python3; do
    if "$p" -c "import sklearn" 2>/dev/null; then python=$p; break; fi
  done
fi
[[ -n "$python" ]] || { echo "compare_sklearn.sh: no python3 with scikit-learn" >&2; exit 1; }

out=${out:-$(mktemp -d /tmp/harbour-bench-ann.XXXXXX)}
mkdir -p "$out"
if [[ -z "$db" ]]; then
  db="$out/calm.db"
  if [[ ! -s "$db" ]]; then
    echo "== calm campaign → $db"
    "$harbour" campaign --conditions calm --db "$db" --quiet | tail -1
  fi
fi

echo "== $(date -u +%FT%TZ)  $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); $epochs epochs; db $db"
# One thread each: harbour trains one configuration on one thread; numpy's BLAS would otherwise
# spread sklearn's matrix products over the cores.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
"$python" -c "import sklearn, numpy; print('   scikit-learn', sklearn.__version__, 'numpy', numpy.__version__)"
results="$out/results.jsonl"
: > "$results"
for c in $configs; do
  IFS=: read -r act layers width <<< "$c"
  for seed in $seeds; do
    tag="${act}_${layers}x${width}_s${seed}"
    # --validation-fraction 0: harbour trains on the whole 75 % training part, as sklearn does.
    "$harbour" train --db "$db" --condition calm --split random --test-fraction 0.25 \
      --validation-fraction 0 --epochs "$epochs" --layers "$layers" --width "$width" \
      --activation "$act" --seed "$seed" --split-seed 0 --out "$out/$tag.json" \
      --export-dataset "$out/data.csv" --quiet > "$out/$tag.harbour.txt"
    "$python" "$here/compare_sklearn.py" --data "$out/data.csv" --model "$out/$tag.json" \
      --layers "$layers" --width "$width" --activation "$act" --epochs "$epochs" --seed "$seed" \
      >> "$results"
  done
done

"$python" - "$results" "$out/table.md" <<'PY'
import json, sys
from collections import defaultdict
from statistics import mean
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
for r in rows:
    if abs(r["harbour_test_mse_recomputed"] - r["harbour_test_mse"]) > 1e-9 * max(1.0, r["harbour_test_mse"]):
        print(f"WARNING: {r['config']} seed {r['seed']}: the model file predicts test MSE "
              f"{r['harbour_test_mse_recomputed']} in numpy, harbour reported {r['harbour_test_mse']}")
by = defaultdict(list)
for r in rows:
    by[r["config"]].append(r)
lines = ["| configuration | epochs | train samples | seeds | harbour s/config | sklearn s/config | speed-up | harbour test MSE | sklearn test MSE | MSE ratio |",
         "|---|---|---|---|---|---|---|---|---|---|"]
for config, rs in by.items():
    hs, ss = mean(r["harbour_seconds"] for r in rs), mean(r["sklearn_seconds"] for r in rs)
    hm, sm = mean(r["harbour_test_mse"] for r in rs), mean(r["sklearn_test_mse"] for r in rs)
    lines.append(f"| {config} | {rs[0]['epochs']} | {rs[0]['train_samples']} | {len(rs)} | {hs:.1f} | "
                 f"{ss:.1f} | {ss / hs:.1f}× | {hm:.6f} | {sm:.6f} | {hm / sm:.2f} |")
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
print("(times and MSEs are means over the seeds; MSE on standardised targets, both outputs)")
PY
echo "== results in $out"
