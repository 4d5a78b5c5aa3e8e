#!/usr/bin/env bash
# Installs the Debian 12 packages harbour builds, tests and benchmarks with (docs/dependencies.md).
# Idempotent: packages already present are skipped, so running it twice costs a dpkg query.
# Must run as root (or with sudo available); nothing is downloaded outside Debian's archive.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  cyclonedds-dev cyclonedds-tools
  libeigen3-dev libspdlog-dev libfmt-dev libcxxopts-dev libsqlite3-dev sqlite3
  libtomlplusplus-dev nlohmann-json3-dev
  libgeographiclib-dev libgps-dev gpsd gpsd-clients
  clang libclang-rt-14-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy
)
# Benchmark-only: scikit-learn, the reference bench/ann/compare_sklearn.sh measures `harbour train`
# against, and hyperfine. Installed only when asked for.
if [[ "${HARBOUR_BENCH_DEPS:-0}" == "1" ]]; then
  packages+=(python3-sklearn hyperfine)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null; then sudo_cmd=(sudo); else
    echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1; fi
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
