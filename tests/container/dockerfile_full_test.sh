#!/usr/bin/env bash
# Container tier: the full multi-stage docker/Dockerfile (docs/deploy.md, "Images").
#
#   HARBOUR_CONTAINER_FULL=1 tests/container/dockerfile_full_test.sh BUILD_DIR
#
# Builds docker/Dockerfile from the repository on localhost/bookworm-min: the build stage installs
# the build dependencies from Debian's archive, compiles harbour and packs the .deb; the runtime
# stage installs only that package. Then, in the image: the version is the build's (passed as
# HARBOUR_VERSION), it runs as its non-root user, it holds none of the build stage's tools, and a one-run
# campaign docks. The compile takes about ten minutes on two cores, so it runs only with
# HARBOUR_CONTAINER_FULL=1 (skipped otherwise, exit 77); CI uses the runtime image made from the
# tests' own build instead (deb_image_test.sh). The image is removed at the end.
set -euo pipefail
build=$(cd "${1:?usage: dockerfile_full_test.sh BUILD_DIR}" && pwd)
name=harbour-full-test-$$
work=$(mktemp -d)
source "$(dirname "$0")/common.sh"
tag=localhost/harbour-full-test:$$
finish() {
  local rc=$?
  podman rm -f "$name" >/dev/null 2>&1 || true
  podman rmi -f "$tag" >/dev/null 2>&1 || true
  rm -rf "$work"
  [[ $rc == 77 ]] || echo "$passed passed, $failed failed"
}
trap finish EXIT
if [[ ${HARBOUR_CONTAINER_FULL:-0} != 1 ]]; then
  echo "SKIP: the full multi-stage build compiles harbour again (about 10 min on 2 cores);" \
    "set HARBOUR_CONTAINER_FULL=1 to run it"
  exit 77
fi
setup_podman
version=$("$build/bin/harbour" --version | cut -d' ' -f2)

start=$(date +%s)
set +e
podman build --network host -f "$root/docker/Dockerfile" --build-arg "BASE=$base" \
  --build-arg "HARBOUR_VERSION=$version" -t "$tag" "$root" >"$work/build.log" 2>&1
rc=$?
set -e
took=$(( $(date +%s) - start ))
size=$(podman image inspect --format '{{.Size}}' "$tag" 2>/dev/null || echo 0)
check "docker/Dockerfile builds both stages on $base" "$([[ $rc == 0 ]] && echo 1 || echo 0)" \
  "exit $rc after ${took} s; runtime image $(( size / 1000000 )) MB"
[[ $rc == 0 ]] || { tail -30 "$work/build.log"; exit 1; }

in_image() { podman run --rm --name "$name" --network host "$tag" "$@"; }
got=$(in_image harbour --version 2>&1 || true)
check "harbour --version in the image is the build's" "$([[ $got == "harbour $version" ]] && echo 1 || echo 0)" "$got"
got=$(in_image id -un 2>&1 || true)
check "the image runs as its non-root user" "$([[ $got == harbour ]] && echo 1 || echo 0)" "$got"
# Not g++: Debian's python3-pythran (under python3-scipy, which matplotlib's chain pulls in)
# depends on it at run time. The build stage's own tools and -dev packages must be absent.
got=$(in_image sh -c 'command -v cmake ninja idlc; dpkg -l cyclonedds-dev libeigen3-dev 2>/dev/null | grep "^ii" ; true' 2>&1 || true)
check "the runtime stage holds none of the build stage's tools or -dev packages" "$([[ -z $got ]] && echo 1 || echo 0)" "${got:-none}"
# The image's own HEALTHCHECK survives only in docker format, and podman here runs health checks
# through systemd, which a CI machine lacks: the compose services carry their own checks.
set +e
in_image harbour campaign --conditions calm --headings 0 --db runs.db --domain 152 --quiet \
  >"$work/campaign.log" 2>&1
rc=$?
set -e
got=$(grep -E "of .* docked" "$work/campaign.log" || true)
check "a campaign docks in the image" "$([[ $rc == 0 && $got == "1 of 1 docked"* ]] && echo 1 || echo 0)" "exit $rc: $got"
[[ $failed == 0 ]]
