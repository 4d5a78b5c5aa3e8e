#!/usr/bin/env bash
# Builds the libFuzzer targets with clang 14 in their own sanitized tree and runs each for a
# bounded time, starting from its seed corpus (made at build time: the real receiver logs cut into
# pieces, the shipped files, real IDL samples serialized by Cyclone; docs/reliability.md).
#   scripts/fuzz.sh [SECONDS]      (default 20 s in all, shared between the targets)
# HARBOUR_FUZZ_BUILD_DIR: the tree (default build/fuzz under the repository); HARBOUR_FUZZ_JOBS:
# compile jobs (default: the number of cores). Exit status: 0 no
# finding, 1 a finding (the crashing input is left in the tree's fuzz/findings/), 2 bad usage.
set -euo pipefail

seconds=${1:-20}
if ! [[ $seconds =~ ^[0-9]+$ ]] || (( seconds < 1 )); then
  echo "usage: scripts/fuzz.sh [SECONDS]  (a whole number of seconds >= 1, got '$seconds')" >&2
  exit 2
fi
root=$(cd "$(dirname "$0")/.." && pwd)
build=${HARBOUR_FUZZ_BUILD_DIR:-$root/build/fuzz}
cc=$(command -v clang-14 || command -v clang || true)
cxx=$(command -v clang++-14 || command -v clang++ || true)
if [[ -z $cc || -z $cxx ]]; then
  echo "scripts/fuzz.sh: clang 14 not found (apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 2
fi

targets=(nmea_reader_fuzz files_fuzz samples_fuzz)
if [[ ! -f $build/CMakeCache.txt ]]; then
  CC=$cc CXX=$cxx cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DHARBOUR_BUILD_FUZZ=ON -DHARBOUR_BUILD_TESTS=OFF -DHARBOUR_BUILD_BENCH=OFF >/dev/null
fi
# Only the fuzz targets and the libraries they link, not the whole project. At -O1 (not
# RelWithDebInfo's -O2) this sanitized tree, which CI builds inside its test phase, compiles
# faster, and the targets still run thousands of inputs a second.
cmake --build "$build" -j "${HARBOUR_FUZZ_JOBS:-$(nproc)}" --target "${targets[@]}"

per_target=$(( seconds / ${#targets[@]} ))
(( per_target >= 1 )) || per_target=1
status=0
for t in "${targets[@]}"; do
  work=$build/fuzz/corpus/${t%_fuzz}_work
  findings=$build/fuzz/findings/$t
  mkdir -p "$work" "$findings"
  echo "scripts/fuzz.sh: $t for ${per_target} s"
  # New inputs go to the work corpus; the seeds are read only.
  if ! "$build/bin/$t" -max_total_time="$per_target" -max_len=16384 -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$findings/" \
      "$work" "$build/fuzz/corpus/${t%_fuzz}_seed" 2>"$build/fuzz/$t.log"; then
    echo "scripts/fuzz.sh: $t found a problem; see $build/fuzz/$t.log and $findings/" >&2
    tail -n 40 "$build/fuzz/$t.log" >&2
    status=1
  else
    grep -E "^stat::number_of_executed_units|^#[0-9]+ *DONE" "$build/fuzz/$t.log" || true
  fi
done
exit $status
