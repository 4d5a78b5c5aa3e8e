#!/usr/bin/env bash
# Container tier: the Debian package on a bare Debian 12, in a container (docs/deploy.md).
#
#   tests/container/deb_image_test.sh BUILD_DIR
#
# 1. packs BUILD_DIR with CPack (harbour_<version>_amd64.deb; the build the other tiers used);
# 2. makes the base image localhost/bookworm-min with debootstrap when it is missing (a minimal
#    Debian 12 from Debian's archive: no registry needed);
# 3. builds docker/Dockerfile.runtime on it: `apt-get install ./harbour_….deb` alone must pull in
#    every runtime dependency;
# 4. in that image, as its non-root user: `harbour --version` is the build's, a one-run campaign
#    docks through real processes, and with HARBOUR_CONTAINER_FULL=1 `harbour demo` (without the
#    Fig. 9 grid) runs to its end — campaigns, training, the four Table 4 predictions docked, the
#    report written.
# Removes its containers on every path. Exit 77 (CTest: skipped) where containers cannot run.
set -euo pipefail
build=$(cd "${1:?usage: deb_image_test.sh BUILD_DIR}" && pwd)
name=harbour-deb-test-$$
work=$(mktemp -d)
source "$(dirname "$0")/common.sh"
finish() {
  local rc=$?
  podman rm -f "$name" >/dev/null 2>&1 || true
  rm -rf "$work"
  [[ $rc == 77 ]] || echo "$passed passed, $failed failed"
}
trap finish EXIT
setup_podman
rm -f "$build"/harbour_*.deb # packed afresh from this build
ensure_image "$build"

check "cpack makes harbour_${version}_amd64.deb" 1 "$(du -h "$deb" | cut -f1)"
depends=$(dpkg-deb -f "$deb" Depends)
check "its Depends come from dpkg-shlibdeps and the programs' needs" "$([[ $depends == *libddsc0debian* && $depends == *python3-matplotlib* && $depends == *openssl* ]] && echo 1 || echo 0)" "$depends"
check "apt-get install ./harbour_${version}_amd64.deb on a bare Debian 12 (debootstrap minbase)" 1 "$image"

in_image() { podman run --rm --name "$name" --network host "$image" "$@"; }
got=$(in_image harbour --version 2>&1 || true)
check "harbour --version in the image" "$([[ $got == "harbour $version" ]] && echo 1 || echo 0)" "$got"
got=$(in_image harbour-plant --version 2>&1 || true)
check "every service has --version" "$([[ $got == "harbour-plant $version" ]] && echo 1 || echo 0)" "$got"
got=$(in_image id -un 2>&1 || true)
check "the image runs as its non-root user" "$([[ $got == harbour ]] && echo 1 || echo 0)" "$got"

# The package alone drives a run through real processes in the image: DDS on the host network,
# a domain of its own.
set +e
in_image harbour campaign --conditions calm --headings 0 --db runs.db --domain 204 --quiet \
  >"$work/campaign.log" 2>&1
rc=$?
set -e
got=$(grep -E "of .* docked" "$work/campaign.log" || true)
check "a campaign docks in the image" "$([[ $rc == 0 && $got == "1 of 1 docked"* ]] && echo 1 || echo 0)" "exit $rc: $got"

# The whole demo (campaigns, training, the four Table 4 predictions, the report) takes a few
# minutes more: with HARBOUR_CONTAINER_FULL=1 (CI leaves it out to stay within its time).
if [[ ${HARBOUR_CONTAINER_FULL:-0} == 1 ]]; then
  start=$(date +%s)
  set +e
  in_image bash -c 'harbour demo --out demo --grid-epochs 0 --domain 204 && test -s demo/report/index.html' \
    >"$work/demo.log" 2>&1
  rc=$?
  set -e
  took=$(( $(date +%s) - start ))
  check "harbour demo runs to its end in the image" "$([[ $rc == 0 ]] && echo 1 || echo 0)" "exit $rc after ${took} s"
  [[ $rc == 0 ]] || tail -30 "$work/demo.log"
else
  echo "(harbour demo in the image: HARBOUR_CONTAINER_FULL=1)"
fi
[[ $failed == 0 ]]
