#!/usr/bin/env bash
# Container tier, last: removes the runtime image the tier's tests made (the base image
# localhost/bookworm-min is kept, so the next run does not debootstrap again).
set -euo pipefail
build=$(cd "${1:?usage: image_cleanup.sh BUILD_DIR}" && pwd)
export CONTAINERS_CONF=${CONTAINERS_CONF:-/tmp/harbour-podman/containers.conf}
command -v podman >/dev/null && [[ -f $CONTAINERS_CONF ]] || { echo "nothing to remove"; exit 0; }
version=$("$build/bin/harbour" --version | cut -d' ' -f2)
podman rmi -f "localhost/harbour-ci:${version//+/_}" >/dev/null 2>&1 || true
echo "removed localhost/harbour-ci:${version//+/_}"
# The podman service the compose test started (scripts/containers.sh --service), by its pid.
pidfile=$(dirname "$CONTAINERS_CONF")/service.pid
if [[ -f $pidfile ]]; then
  kill "$(cat "$pidfile")" 2>/dev/null || true
  rm -f "$pidfile" "$(dirname "$CONTAINERS_CONF")/podman.sock"
  echo "stopped the podman service"
fi
