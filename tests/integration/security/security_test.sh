#!/bin/bash
# DDS-Security with real processes on loopback (docs/security.md), domain 63:
#   - `harbour security init` makes the directory; `config` prints a role's configuration and
#     refuses an unknown role;
#   - a secured campaign docks (its log then teaches the controller);
#   - a secured deployment (plant, logger, controller with that model) next to three rogues:
#     a pilot and a logger with identities from another CA, and a pilot holding a valid
#     identity of the logger role (no ShipCommand rights). The pilot with the logger's identity
#     exits non-zero naming the refused ShipCommand writer; the secured operator's run docks
#     with the legitimate controller; the other-CA logger logged nothing; an operator from the
#     other CA and an unsecured one see no process at all;
#   - expired permissions are refused at start-up, naming the renewal command.
# Every process is stopped at the end, whatever happened.
# Usage: security_test.sh BIN_DIR WORK_DIR
set -u
bin=$1
work=$2/security-$$
domain=63
source "$(dirname "$0")/../common/script_checks.sh"
cleanup() { stop_processes; }
trap cleanup EXIT
mkdir -p "$work"
cd "$work" || exit 1
h="$bin/harbour"

"$h" security init sec --vessel boat1 --days 30 >init.log 2>&1
check "security init makes the CA, identities and permissions" \
  "$([[ $? == 0 && -s sec/ca.pem && -s sec/plant/permissions.p7s && -s sec/governance.p7s ]] && echo 1 || echo 0)" \
  "$(cat init.log)"
"$h" security init other --days 30 >/dev/null 2>&1
"$h" security config sec plant >plant.xml 2>&1
check "security config prints the role's Cyclone configuration" \
  "$(grep -q "<IdentityCertificate>file:$work/sec/plant/cert.pem" plant.xml && grep -q "<CycloneDDS" plant.xml && echo 1 || echo 0)"
"$h" security config sec rogue >rogue.txt 2>&1
rc=$?
check "an unknown role is one line and exit 2" "$([[ $rc == 2 && $(wc -l <rogue.txt) == 1 ]] && echo 1 || echo 0)" \
  "exit $rc: $(cat rogue.txt)"

# A secured campaign (every child and the client with their identities) docks.
start=$(date +%s%N)
"$h" campaign --security sec --conditions calm --headings -60:60:30 --db secured.db --quiet \
  --domain $domain >campaign.log 2>&1
rc=$?
took=$(( ($(date +%s%N) - start) / 1000000 ))
check "a secured campaign docks" "$([[ $rc == 0 ]] && grep -q "5 of 5 docked" campaign.log && echo 1 || echo 0)" \
  "exit $rc, ${took} ms: $(tail -1 campaign.log)"
"$h" train --db secured.db --condition calm --epochs 1000 --layers 2 --width 12 --seed 1 \
  --test-fraction 0.01 --validation-fraction 0 --out calm.json >train.log 2>&1

# The secured deployment and the rogues beside it.
bg plant.log "$bin/harbour-plant" --security sec --domain $domain --wait-for logger
bg logger.log "$bin/harbour-logger" --security sec --domain $domain --db deployment.db
bg controller.log "$bin/harbour-controller" --security sec --domain $domain --model calm.json
bg rogue-pilot.log "$bin/harbour-pilot" --security other --domain $domain --name rogue
bg rogue-logger.log "$bin/harbour-logger" --security other --domain $domain --db rogue.db
timeout 20 "$bin/harbour-pilot" --security sec --security-role logger --domain $domain \
  --name insider >insider.log 2>&1
rc=$?
check "a valid identity without ShipCommand rights cannot make the writer, and says so" \
  "$([[ $rc != 0 && $rc != 124 ]] && grep -q "dds_create_writer.*harbour_ShipCommand.*DDS-Security" insider.log && echo 1 || echo 0)" \
  "exit $rc: $(tail -1 insider.log)"

"$h" status --security sec --domain $domain --expect plant,controller,logger --timeout 20 >status.txt 2>&1
check "the secured operator sees the secured plant, controller and logger only" \
  "$([[ $? == 0 ]] && ! grep -q rogue status.txt && echo 1 || echo 0)" "$(tr '\n' ';' <status.txt)"
"$h" predict --attach --security sec --domain $domain --db deployment.db --initial 0,0,15 --json \
  --quiet >predict.json 2>predict.err
rc=$?
outcome=$(python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).read().splitlines()[-1])["outcome"])' predict.json 2>/dev/null)
check "the legitimate controller docks the secured plant next to the rogues" \
  "$([[ $rc == 0 && $outcome == DOCKED ]] && echo 1 || echo 0)" "exit $rc, ${outcome:-?}"
row=$(sqlite3 deployment.db "select commander || ' ' || outcome from runs order by run_id desc limit 1" 2>&1)
commands=$(sqlite3 deployment.db "select count(*) from commands c join runs r using (vessel_id, run_id) where r.commander = 'controller'" 2>&1)
check "the secured log holds the run, commanded by the controller" \
  "$([[ $row == "controller DOCKED" && $commands -gt 0 ]] && echo 1 || echo 0)" "$row, $commands commands"
rogue_states=$(sqlite3 rogue.db "select count(*) from states" 2>/dev/null || echo 0)
check "the other CA's logger received nothing" "$([[ ${rogue_states:-0} == 0 ]] && echo 1 || echo 0)" \
  "${rogue_states:-0} states"
"$h" status --security other --domain $domain --expect plant --timeout 3 >other-status.txt 2>&1
rc=$?
check "an operator from another CA sees no secured process" \
  "$([[ $rc == 1 ]] && grep -q "^domain $domain: [0-2] processes" other-status.txt && ! grep -q "^  plant" other-status.txt && echo 1 || echo 0)" \
  "$(head -1 other-status.txt)"
"$h" predict --attach --security other --domain $domain --db deployment.db --initial 0,0,15 \
  --attach-timeout 3 --quiet >other-predict.txt 2>&1
rc=$?
check "it cannot start a run on the secured plant" \
  "$([[ $rc != 0 ]] && grep -q "a plant" other-predict.txt && echo 1 || echo 0)" "exit $rc: $(tail -1 other-predict.txt)"
"$h" status --domain $domain --timeout 2 >plain-status.txt 2>&1
check "an unsecured participant sees nothing" \
  "$(grep -q "^domain $domain: 0 processes" plain-status.txt && echo 1 || echo 0)" "$(head -1 plain-status.txt)"
runs_before=$(sqlite3 deployment.db "select count(*) from runs")
check "no rogue started or ended a run" "$([[ $runs_before == 1 ]] && echo 1 || echo 0)" "$runs_before runs"

# A deployment sets HARBOUR_SECURITY once instead of a flag per process (compose does).
bg env-plant.log env HARBOUR_SECURITY="$work/sec" "$bin/harbour-plant" --domain 64 --name env-plant
"$h" status --security sec --domain 64 --expect env-plant --timeout 10 >env-status.txt 2>&1
check "a service takes the directory from HARBOUR_SECURITY" "$([[ $? == 0 ]] && echo 1 || echo 0)" \
  "$(grep env-plant env-status.txt | head -1)"

# Expired permissions: refused before the process joins, naming the renewal.
cp -r sec expired
"$h" security renew expired --until 2026-01-01T00:00:00 >/dev/null 2>&1
timeout 10 "$bin/harbour-plant" --security expired --domain $domain >expired.log 2>&1
rc=$?
check "expired permissions are refused with a clear message" \
  "$([[ $rc == 2 ]] && grep -q "expired at 2026-01-01T00:00:00 UTC (harbour security renew" expired.log && echo 1 || echo 0)" \
  "exit $rc: $(tail -1 expired.log)"

if [[ $failed != 0 ]]; then
  for f in *.log predict.err; do echo "== $f"; tail -4 "$f"; done
fi
echo "$passed passed, $failed failed"
[[ $failed == 0 ]]
