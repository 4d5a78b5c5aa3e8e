#!/usr/bin/env bash
# Container tier: the compose sim profile with DDS-Security (docs/security.md, "Using it"), as a
# deployment would run it: `harbour security init` on the host, the directory handed to the
# image's user without the CA key, and HARBOUR_SECURITY_DIR / HARBOUR_SECURITY set for compose.
#
#   tests/container/compose_security_test.sh BUILD_DIR
#
# With the runtime image of BUILD_DIR (tests/container/common.sh), docker-compose driving podman,
# on the host network, domain 222:
#   - every service of the sim profile comes up secured, each as its own role, and the one-shot
#     campaign job (as operator) docks every run;
#   - a secured operator in another container sees plant, pilot, wave provider and logger, and
#     each service's health check (`harbour status` as operator) passes;
#   - an unsecured participant sees no process at all;
#   - an operator whose identity comes from another CA sees no plant and cannot start a run;
#   - the log volume holds exactly the campaign's runs;
#   - `down -v` leaves no container of the project and no volume.
# Exit 77 (skipped) where containers cannot run.
set -euo pipefail
build=$(cd "${1:?usage: compose_security_test.sh BUILD_DIR}" && pwd)
project=harbour-ci-secure-$$
work=$(mktemp -d)
source "$(dirname "$0")/common.sh"
compose() { docker-compose -p "$project" -f "$root/deploy/compose/compose.yaml" "$@"; }
domain=222
finish() {
  local rc=$?
  if [[ -n ${DOCKER_HOST:-} ]]; then
    compose --profile sim down -v --timeout 5 >/dev/null 2>&1 || true
  fi
  rm -rf "$work"
  [[ $rc == 77 ]] || echo "$passed passed, $failed failed"
}
trap finish EXIT
setup_podman --service
ensure_image "$build"
h=$build/bin/harbour

# The deployment's identities; the directory that goes to the boat has no CA key (only renew
# needs it) and belongs to the image's user.
"$h" security init "$work/sec" --days 30 >"$work/init.log" 2>&1 \
  || { cat "$work/init.log"; check "harbour security init" 0; exit 1; }
"$h" security init "$work/other" --days 30 >/dev/null 2>&1
rm -f "$work/sec/ca.key"
chown -R 10001:10001 "$work/sec"

export HARBOUR_IMAGE=$image HARBOUR_DOMAIN=$domain HARBOUR_HEADINGS=-30:30:30
export HARBOUR_SECURITY_DIR=$work/sec HARBOUR_SECURITY=/etc/harbour/security

run_sim_campaign "secured "
check "the secured campaign job docks every run" "$([[ $rc == 0 && $got == "3 of 3 docked"* ]] && echo 1 || echo 0)" \
  "exit $rc after $(( $(date +%s) - start )) s: $got"
[[ $rc == 0 ]] || { tail -20 "$work/campaign.log"; compose --profile sim logs --no-color --tail 10 >&2 || true; }

# Each service joined as its role: a secured operator in a container of its own sees them.
podman run --rm --network host -v "$work/sec:/etc/harbour/security:ro" \
  -e HARBOUR_SECURITY=/etc/harbour/security "$image" \
  harbour status --domain $domain --expect plant,pilot,wave,logger --timeout 20 >"$work/status.txt" 2>&1 && ok=1 || ok=0
check "a secured operator in another container sees plant, pilot, wave provider and logger" "$ok" \
  "$(head -1 "$work/status.txt")"
[[ $ok == 1 ]] || cat "$work/status.txt"

# The health checks join as operator too: run each once (podman runs them on a timer only where
# systemd is there).
unhealthy=()
for svc in logger plant wave pilot; do
  podman healthcheck run "$(compose --profile sim ps -q "$svc")" >/dev/null 2>&1 || unhealthy+=("$svc")
done
check "every service's health check passes secured" "$([[ ${#unhealthy[@]} == 0 ]] && echo 1 || echo 0)" \
  "${unhealthy[*]:-logger, plant, wave, pilot healthy}"

# Outsiders, from the host: no security at all, and a certificate from another CA.
# (HARBOUR_SECURITY is exported for compose: the outsiders must not inherit it.)
env -u HARBOUR_SECURITY "$h" status --domain $domain --timeout 3 >"$work/plain.txt" 2>&1 || true
check "an unsecured participant sees no process" \
  "$(grep -q "^domain $domain: 0 processes" "$work/plain.txt" && echo 1 || echo 0)" "$(head -1 "$work/plain.txt")"
env -u HARBOUR_SECURITY "$h" status --security "$work/other" --domain $domain --expect plant --timeout 3 >"$work/other.txt" 2>&1 && rc=0 || rc=$?
check "an operator from another CA sees no plant" \
  "$([[ $rc == 1 ]] && ! grep -q "^  plant" "$work/other.txt" && echo 1 || echo 0)" "exit $rc: $(grep "^domain" "$work/other.txt" | head -1)"
env -u HARBOUR_SECURITY "$h" campaign --attach --security "$work/other" --domain $domain --headings 0 --db "$work/other.db" \
  --attach-timeout 3 --quiet >"$work/other-campaign.txt" 2>&1 && rc=0 || rc=$?
check "an operator from another CA cannot start a run" \
  "$([[ $rc != 0 ]] && grep -q "a plant" "$work/other-campaign.txt" && echo 1 || echo 0)" \
  "exit $rc: $(tail -1 "$work/other-campaign.txt")"

# The record: the campaign's three runs and nothing else.
runs=$(volume_runs "$(log_volume)")
n_runs=$(printf '%s' "$runs" | grep -o '"run_id"' | wc -l)
n_docked=$(printf '%s' "$runs" | grep -o '"outcome": *"DOCKED"' | wc -l)
n_complete=$(printf '%s' "$runs" | grep -o '"complete": *true' | wc -l)
check "the log volume holds the three runs, docked and logged complete, and no other" \
  "$([[ $n_runs == 3 && $n_docked == 3 && $n_complete == 3 ]] && echo 1 || echo 0)" \
  "$n_runs runs, $n_docked DOCKED, $n_complete complete"

check_down_leaves_nothing --profile sim
[[ $failed == 0 ]]
