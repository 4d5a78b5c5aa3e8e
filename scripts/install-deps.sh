#!/usr/bin/env bash
# Installs the Debian 12 packages harbour builds, tests and benchmarks with (docs/dependencies.md).
# Idempotent: packages already present are skipped, so running it twice costs a dpkg query.
# Must run as root (or with sudo available). Downloads come from Debian's archive, and for the
# browser tests the exact npm packages of tests/browser/package-lock.json; never a browser build.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git dpkg-dev file
  cyclonedds-dev cyclonedds-tools
  libeigen3-dev libspdlog-dev libfmt-dev libcxxopts-dev libsqlite3-dev sqlite3
  libtomlplusplus-dev nlohmann-json3-dev libboost-dev
  libgeographiclib-dev libgps-dev gpsd gpsd-clients
  clang libclang-rt-14-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy iproute2 openssl
  chromium nodejs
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
# Debian's nodejs ships npm apart; a nodejs that bundles its own npm needs no second one.
if ! command -v npm >/dev/null && [[ " ${missing[*]} " != *" npm "* ]]; then
  missing+=(npm)
fi

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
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
fi

# The browser tests' node packages, at the exact versions of tests/browser/package-lock.json.
# Playwright must not fetch a browser of its own: the tests drive Debian's /usr/bin/chromium.
browser_dir="$(dirname "$0")/../tests/browser"
if [[ -f "$browser_dir/package-lock.json" && ! -d "$browser_dir/node_modules" ]]; then
  echo "install-deps: npm ci in tests/browser"
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --prefix "$browser_dir" --no-audit --no-fund >/dev/null
fi
