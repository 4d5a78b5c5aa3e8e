#!/usr/bin/env bash
# Container tier: the compose profiles under podman (docs/deploy.md), one after the other on one
# project's volumes, as a user would bring them up.
#
#   tests/container/compose_profiles_test.sh BUILD_DIR
#
# With the runtime image of BUILD_DIR (tests/container/common.sh) and docker-compose 1.29 driving
# podman through its Docker-compatible socket, on the host network, domain 151:
#   sim    plant, wave provider, logger and pilot come up; the one-shot campaign job attaches to
#          them and exits 0 with every run docked; the runs are in the log volume, DOCKED and
#          logged complete; `down` (volumes kept)
#   hil    the plant as a simulated receiver, gpsd, harbour-nav, a controller with no model yet
#          and the logger come up
#   train  the one-shot trainer learns from the sim runs in the log volume, writes the model to
#          the models volume and publishes it; it exits 0 only once the hil controller took it
#   then   `harbour predict --attach --feed nmea` in a container flies one real-time run through
#          receiver → gpsd → nav → controller: it docks, and the log volume holds it (commander
#          controller, source gnss, complete) beside the plant's truth
# `down -v` leaves no container of the project and no volume. Exit 77 (skipped) where containers
# cannot run.
set -euo pipefail
build=$(cd "${1:?usage: compose_sim_test.sh BUILD_DIR}" && pwd)
project=harbour-ci-compose-$$
work=$(mktemp -d)
source "$(dirname "$0")/common.sh"
compose() { docker-compose -p "$project" -f "$root/deploy/compose/compose.yaml" "$@"; }
all_profiles=(--profile sim --profile hil --profile train)
finish() {
  local rc=$?
  if [[ -n ${DOCKER_HOST:-} ]]; then
    compose "${all_profiles[@]}" down -v --timeout 5 >/dev/null 2>&1 || true
  fi
  rm -rf "$work"
  [[ $rc == 77 ]] || echo "$passed passed, $failed failed"
}
trap finish EXIT
setup_podman --service
ensure_image "$build"
export HARBOUR_IMAGE=$image HARBOUR_DOMAIN=151 HARBOUR_HEADINGS=-60:60:30

# The campaign job ends by itself: its exit status is the campaign's.
run_sim_campaign
check "the campaign job attaches to the running processes and docks every run" "$([[ $rc == 0 && $got == "5 of 5 docked"* ]] && echo 1 || echo 0)" \
  "exit $rc after $(( $(date +%s) - start )) s: $got"
[[ $rc == 0 ]] || { tail -20 "$work/campaign.log"; compose --profile sim logs --no-color --tail 10 >&2 || true; }
check "it started no process of its own" "$(grep -q "attached to the processes on the domain (commander 'pilot')" "$work/campaign.log" && echo 1 || echo 0)"

# The record is in the named volume: read it from another container on that volume.
volume=$(log_volume)
runs=$(volume_runs "$volume")
n_docked=$(printf '%s' "$runs" | grep -o '"outcome": *"DOCKED"' | wc -l)
n_complete=$(printf '%s' "$runs" | grep -o '"complete": *true' | wc -l)
check "the log volume holds the runs, docked and logged complete" "$([[ $n_docked == 5 && $n_complete == 5 ]] && echo 1 || echo 0)" \
  "volume $volume: $n_docked DOCKED, $n_complete complete"
healthy=$(podman inspect --format '{{.State.Health.Status}}' "$(compose --profile sim ps -q logger)" 2>/dev/null || echo none)
echo "(logger health: $healthy)"

compose --profile sim down --timeout 5 >"$work/down-sim.log" 2>&1
left=$(podman ps -a --filter "label=com.docker.compose.project=$project" -q | wc -l)
check "sim down: no container left, the volumes kept" "$([[ $left == 0 ]] && podman volume exists "$volume" && echo 1 || echo 0)" "$left containers"

# hil: everything but the model, which the train job brings.
start=$(date +%s)
compose --profile hil up -d >"$work/up-hil.log" 2>&1 || { tail -20 "$work/up-hil.log"; check "compose --profile hil up -d" 0; exit 1; }
status=$(podman run --rm --network host "$image" harbour status --domain 151 \
  --expect plant,nav,controller,logger --timeout 30 2>&1) && ok=1 || ok=0
check "compose --profile hil up -d: plant, nav, controller and logger announced" "$ok" "$(( $(date +%s) - start )) s"
[[ $ok == 1 ]] || echo "$status"

# train: the five sim runs → /models/calm.json → the hil controller.
export HARBOUR_TRAIN_FLAGS="--epochs 1000 --layers 2 --width 12 --seed 1 --test-fraction 0.01 --validation-fraction 0"
compose --profile train run --rm train >"$work/train.log" 2>&1 && rc=0 || rc=$?
check "the train job learns from the log volume and the hil controller takes its model" \
  "$([[ $rc == 0 ]] && grep -q "5 runs" "$work/train.log" && echo 1 || echo 0)" \
  "exit $rc: $(grep -E "^published|^data:" "$work/train.log" | tr '\n' ' ')"
[[ $rc == 0 ]] || tail -5 "$work/train.log"

# One real-time run through the whole navigation path, from a state under way 28 m short of the
# berth (a pilot run passes it), driven from a container on the log volume.
start=$(date +%s)
podman run --rm --network host -v "$volume:/data" "$image" harbour predict --attach --domain 151 \
  --db /data/harbour.db --feed nmea --initial 50.242,28.424,14.816,0.9124,-0.0006,-0.0143 --json \
  >"$work/predict.json" 2>"$work/predict.err" && rc=0 || rc=$?
outcome=$(tail -1 "$work/predict.json" | python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["outcome"], j["feed"], j["run_id"])' 2>/dev/null || echo "?")
check "harbour predict --attach --feed nmea docks through gpsd and harbour-nav" \
  "$([[ $rc == 0 && $outcome == "DOCKED nmea "* ]] && echo 1 || echo 0)" "exit $rc after $(( $(date +%s) - start )) s: $outcome"
[[ $rc == 0 ]] || { tail -5 "$work/predict.err"; compose --profile hil logs --no-color --tail 10 >&2 || true; }
run_id=${outcome##* }
runs=$(volume_runs "$volume")
row=$(printf '%s' "$runs" | python3 -c '
import json, sys
rid = int(sys.argv[1]) if sys.argv[1].isdigit() else -1
runs = json.loads(sys.stdin.read())
runs = runs["runs"] if isinstance(runs, dict) else runs
got = {r["vessel_id"]: r for r in runs if r["run_id"] == rid}
m, t = got.get("boat1", {}), got.get("boat1.truth", {})
print(m.get("commander"), m.get("outcome"), m.get("source"), m.get("complete"), "truth" if t else "no-truth")
' "$run_id" 2>&1 || true)
check "the log volume holds the hil run beside the plant's truth" \
  "$([[ $row == "controller DOCKED gnss True truth" ]] && echo 1 || echo 0)" "run $run_id: $row"

check_down_leaves_nothing "${all_profiles[@]}"
[[ $failed == 0 ]]
