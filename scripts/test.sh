#!/usr/bin/env bash
# The README's test command: set-up, build, and every test tier under CTest.
# Every DDS test pins itself to loopback (deploy/dds/cyclonedds-loopback.xml) with its own domain.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
ctest --preset release -j "$(nproc)" "$@"
