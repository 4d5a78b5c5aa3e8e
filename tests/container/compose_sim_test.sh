#!/usr/bin/env bash
# Container tier: `docker-compose --profile sim up` under podman (docs/deploy.md).
#
#   tests/container/compose_sim_test.sh BUILD_DIR
#
# With the runtime image of BUILD_DIR (tests/container/common.sh) and docker-compose 1.29 driving
# podman through its Docker-compatible socket: the sim profile of deploy/compose/compose.yaml
# comes up (plant, wave provider, logger, pilot on the host network, domain 151), its one-shot
# campaign job attaches to them and exits 0 with every run docked; the runs are in the log
# volume, DOCKED and logged complete (read by a container on that volume); `down -v` leaves no
# container of the project and no volume. Exit 77 (skipped) where containers cannot run.
set -euo pipefail
build=$(cd "${1:?usage: compose_sim_test.sh BUILD_DIR}" && pwd)
project=harbour-ci-sim-$$
work=$(mktemp -d)
source "$(dirname "$0")/common.sh"
compose() { docker-compose -p "$project" -f "$root/deploy/compose/compose.yaml" --profile sim "$@"; }
finish() {
  local rc=$?
  if [[ -n ${DOCKER_HOST:-} ]]; then
    compose down -v --timeout 5 >/dev/null 2>&1 || true
  fi
  rm -rf "$work"
  [[ $rc == 77 ]] || echo "$passed passed, $failed failed"
}
trap finish EXIT
setup_podman --service
ensure_image "$build"
export HARBOUR_IMAGE=$image HARBOUR_DOMAIN=151 HARBOUR_HEADINGS=-30,0,30

start=$(date +%s)
compose up -d >"$work/up.log" 2>&1 || { tail -20 "$work/up.log"; check "compose --profile sim up -d" 0; exit 1; }
check "compose --profile sim up -d" 1 "$(( $(date +%s) - start )) s"
# The campaign job ends by itself: its exit status is the campaign's.
campaign=$(compose ps -q campaign)
rc=$(timeout 180 podman wait "$campaign" 2>/dev/null || echo timeout)
podman logs "$campaign" >"$work/campaign.log" 2>&1 || true
got=$(grep -E "of .* docked" "$work/campaign.log" | tail -1 || true)
check "the campaign job attaches to the running processes and docks every run" "$([[ $rc == 0 && $got == "3 of 3 docked"* ]] && echo 1 || echo 0)" \
  "exit $rc after $(( $(date +%s) - start )) s: $got"
[[ $rc == 0 ]] || { tail -20 "$work/campaign.log"; compose logs --no-color --tail 10 >&2 || true; }
check "it started no process of its own" "$(grep -q "attached to the processes on the domain (commander 'pilot')" "$work/campaign.log" && echo 1 || echo 0)"

# The record is in the named volume: read it from another container on that volume.
volume=$(podman volume ls -q | grep "^${project//-/}_harbour-log$\|^${project}_harbour-log$" | head -1)
runs=$(podman run --rm --network host -v "$volume:/data:ro" "$image" harbour runs --db /data/harbour.db --json 2>&1 || true)
n_docked=$(printf '%s' "$runs" | grep -o '"outcome": *"DOCKED"' | wc -l)
n_complete=$(printf '%s' "$runs" | grep -o '"complete": *true' | wc -l)
check "the log volume holds the runs, docked and logged complete" "$([[ $n_docked == 3 && $n_complete == 3 ]] && echo 1 || echo 0)" \
  "volume $volume: $n_docked DOCKED, $n_complete complete"
healthy=$(podman inspect --format '{{.State.Health.Status}}' "$(compose ps -q logger)" 2>/dev/null || echo none)
echo "(logger health: $healthy)"

compose down -v --timeout 5 >"$work/down.log" 2>&1
left=$(podman ps -a --filter "label=com.docker.compose.project=$project" -q | wc -l)
vols=$(podman volume ls -q | grep -c "$project\|${project//-/}" || true)
check "down -v leaves no container and no volume" "$([[ $left == 0 && $vols == 0 ]] && echo 1 || echo 0)" "$left containers, $vols volumes"
[[ $failed == 0 ]]
