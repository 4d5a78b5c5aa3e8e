#!/bin/bash
# Two hosts on one DDS domain over unicast (docs/deploy.md, "Two hosts"): a boat and a shore, each
# in a network namespace this test makes, joined by one veth pair with link-local addresses and
# nothing else. Every process uses deploy/dds/two-host.xml (multicast off, the two addresses as
# peers) on its side's veth end.
#
#   boat:  logger, ANN controller (no model at start), and the plant standing in for the boat's
#          positioning feed (a lockstep run, so the test is quick)
#   shore: the shipped shore launch file (dashboard and the shore's copy of the log) under
#          `harbour up`, the trainer (`harbour train --publish`) and the operator's run
#          (`harbour predict --attach`)
#
# Checks: discovery both ways; the model trained on the shore reaches the boat's controller
# (train exits 0 only when the controller announces taking it); a run started from the shore
# docks; the boat's log and the shore's copy both hold it whole. Everything is stopped and both
# namespaces removed at the end, whatever happened. Skipped (exit 77) where namespaces cannot be
# made. Usage: two_host_test.sh SOURCE_DIR BIN_DIR WORK_DIR
set -u
src=$1
bin=$2
work=$3/two-host-$$
domain=57
boat_addr=169.254.77.1
shore_addr=169.254.77.2

source "$(dirname "$0")/../common/script_checks.sh"

boat_ns=hb-boat-$$
shore_ns=hb-shore-$$
boat_if=hbb$$
shore_if=hbs$$
cleanup() {
  stop_processes
  ip netns del "$boat_ns" 2>/dev/null
  ip netns del "$shore_ns" 2>/dev/null
}
trap cleanup EXIT

mkdir -p "$work"
if ! ip netns add "$boat_ns" 2>"$work/netns.err"; then
  echo "SKIP: cannot make a network namespace here ($(head -c 200 "$work/netns.err"));" \
    "the two-host test needs root and ip netns"
  exit 77
fi
ip netns add "$shore_ns"
ip link add "$boat_if" type veth peer name "$shore_if"
ip link set "$boat_if" netns "$boat_ns"
ip link set "$shore_if" netns "$shore_ns"
ip -n "$boat_ns" addr add "$boat_addr/16" dev "$boat_if"
ip -n "$shore_ns" addr add "$shore_addr/16" dev "$shore_if"
for ns in "$boat_ns" "$shore_ns"; do ip -n "$ns" link set lo up; done
ip -n "$boat_ns" link set "$boat_if" up
ip -n "$shore_ns" link set "$shore_if" up
# Nothing but the pair: no route out of either namespace.
routes=$(ip -n "$boat_ns" route; ip -n "$shore_ns" route)
check "only the link-local pair" "$([[ $routes != *default* ]] && echo 1 || echo 0)" \
  "$(echo "$routes" | tr '\n' ';')"

export CYCLONEDDS_URI=file://$src/deploy/dds/two-host.xml
export HARBOUR_BOAT_ADDRESS=$boat_addr HARBOUR_SHORE_ADDRESS=$shore_addr
on_boat() { HARBOUR_DDS_INTERFACE=$boat_if ip netns exec "$boat_ns" "$@"; }
on_shore() { HARBOUR_DDS_INTERFACE=$shore_if ip netns exec "$shore_ns" "$@"; }
# In the background, as the program itself (`ip netns exec` execs it), so that $! is its pid.
boat_bg() { # LOG PROGRAM ARGS...
  local log=$1
  shift
  (export HARBOUR_DDS_INTERFACE=$boat_if; exec ip netns exec "$boat_ns" "$@" >"$log" 2>&1) &
  pids+=($!)
}

# Training data from earlier runs: a small pilot campaign, on this host's loopback.
CYCLONEDDS_URI=file://$src/deploy/dds/cyclonedds-loopback.xml \
  "$bin/harbour" campaign --conditions calm --headings -60:60:30 --db "$work/earlier.db" --quiet \
  --domain 58 >"$work/campaign.log" 2>&1
check "earlier runs logged" "$([[ $? == 0 ]] && echo 1 || echo 0)" "$(tail -1 "$work/campaign.log")"

# The boat.
boat_bg "$work/boat-logger.log" "$bin/harbour-logger" --domain $domain --db "$work/boat.db"
boat_bg "$work/boat-plant.log" "$bin/harbour-plant" --domain $domain --wait-for logger
boat_bg "$work/boat-controller.log" "$bin/harbour-controller" --domain $domain

# The shore: the shipped launch file on this test's domain, its files in the work directory.
sed -e "s/\"42\"/\"$domain\"/g" "$src/deploy/launch/shore.toml" >"$work/shore.toml"
(cd "$work" && exec env HARBOUR_DDS_INTERFACE=$shore_if ip netns exec "$shore_ns" \
  "$bin/harbour" up "$work/shore.toml") >"$work/shore-up.log" 2>&1 &
pids+=($!)

on_shore "$bin/harbour" status --domain $domain --expect plant,controller,logger --timeout 20 \
  >"$work/status-shore.txt" 2>&1
check "the shore sees the boat's processes" "$([[ $? == 0 ]] && echo 1 || echo 0)" \
  "$(tr '\n' ';' <"$work/status-shore.txt")"
on_boat "$bin/harbour" status --domain $domain --expect dashboard --timeout 20 \
  >"$work/status-boat.txt" 2>&1
check "the boat sees the shore's dashboard" "$([[ $? == 0 ]] && echo 1 || echo 0)" \
  "$(tr '\n' ';' <"$work/status-boat.txt")"

on_shore "$bin/harbour" train --db "$work/earlier.db" --condition calm --epochs 1000 --layers 2 \
  --width 12 --seed 1 --test-fraction 0.01 --validation-fraction 0 --out "$work/calm.json" \
  --publish --domain $domain --model-version 7 --publish-wait 20 >"$work/train.log" 2>&1
check "the shore's model is taken by the boat's controller" \
  "$([[ $? == 0 ]] && echo 1 || echo 0)" "$(tail -1 "$work/train.log")"
on_shore "$bin/harbour" status --domain $domain >"$work/status-model.txt" 2>&1
grep -q "controller.*model calm v7" "$work/status-model.txt"
check "the boat announces the model in force" "$([[ $? == 0 ]] && echo 1 || echo 0)" \
  "$(grep controller "$work/status-model.txt" | head -1)"

on_shore timeout 120 "$bin/harbour" predict --attach --domain $domain --db "$work/boat.db" \
  --initial 0,0,15 --json --quiet >"$work/predict.json" 2>"$work/predict.err"
rc=$?
outcome=$(python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).read().splitlines()[-1])["outcome"])' \
  "$work/predict.json" 2>/dev/null)
check "a run started from the shore docks on the boat" \
  "$([[ $rc == 0 && $outcome == DOCKED ]] && echo 1 || echo 0)" "exit $rc, outcome ${outcome:-?}"

# Both logs hold the run whole (the shore's copy is written by its own logger over the link).
for side in boat shore; do
  db=$work/$side.db
  [[ $side == shore ]] && db=$work/harbour-shore.db
  # predict returns on the first logger's LOGGED; the other may still be deciding the run.
  for _ in $(seq 100); do
    [[ $(sqlite3 "$db" "select complete is not null from runs order by run_id desc limit 1" \
      2>/dev/null) == 1 ]] && break
    sleep 0.1
  done
  row=$(sqlite3 "$db" "select commander || ' ' || outcome || ' ' || complete || ' ' ||
    (select count(*) from states s where s.run_id = r.run_id and s.vessel_id = r.vessel_id)
    from runs r order by run_id desc limit 1" 2>&1)
  check "the $side's log holds the run" \
    "$([[ $row =~ ^controller\ DOCKED\ 1\ [0-9]+$ ]] && echo 1 || echo 0)" "$row"
done

# Every process stops on SIGTERM while its network is still there, and exits 0.
stopped=0
for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
for p in "${pids[@]}"; do
  for _ in $(seq 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  if ! kill -0 "$p" 2>/dev/null; then
    wait "$p" && stopped=$((stopped + 1))
  fi
done
check "every process exits 0 on SIGTERM" "$([[ $stopped == "${#pids[@]}" ]] && echo 1 || echo 0)" \
  "$stopped of ${#pids[@]}"

if [[ $failed != 0 ]]; then
  for f in "$work"/*.log "$work"/predict.err; do echo "== $f"; tail -5 "$f"; done
fi
echo "$passed passed, $failed failed"
[[ $failed == 0 ]]
