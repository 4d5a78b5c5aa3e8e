#!/bin/bash
# The fault matrix's rows that are not a signal (docs/reliability.md), with real processes on
# loopback, domains 128–130:
#   - a disk that fills up under the logger (a 400 kB tmpfs): the campaign stops naming the
#     logger, the logger says the disk is full, and every transaction committed before is intact;
#   - a truncated or garbage log, model or ship file: one line naming the file, exit 2, the file
#     untouched;
#   - a DDS partition: the pilot's traffic cut for 2 s in a real-time run (iptables on lo, only
#     the pilot's own ports): the plant holds rpm 0 within 0.5 s and the pilot commands again once
#     the link is back.
# The tmpfs and the firewall rules are removed and every process stopped on every path. The
# disk and partition parts need root (mount, iptables) and are skipped, saying so, without it.
# Usage: disk_files_partition_test.sh BIN_DIR WORK_DIR
set -u
bin=$1
work=$2/disk-files-$$
source "$(dirname "$0")/../common/script_checks.sh"
mounted=""
rules=()
cleanup() {
  local r
  stop_processes
  for r in "${rules[@]}"; do iptables -D $r 2>/dev/null; done
  [[ -n $mounted ]] && umount "$mounted" 2>/dev/null
  return 0
}
trap cleanup EXIT
mkdir -p "$work"
cd "$work" || exit 1
h="$bin/harbour"
ms() { echo $(($(date +%s%N) / 1000000)); }
one_line() { [[ $(wc -l <"$1") == 1 ]] && echo 1 || echo 0; }

# A campaign's log to damage, and a model to damage.
"$h" campaign --conditions calm --headings -30:30:30 --db good.db --domain 128 --quiet >good.log 2>&1
check "a small campaign logs 3 runs" "$([[ $? == 0 ]] && grep -q "3 of 3 docked" good.log && echo 1 || echo 0)" \
  "$(tail -1 good.log)"
"$h" train --db good.db --condition calm --epochs 50 --layers 1 --width 4 --seed 1 \
  --test-fraction 0.01 --validation-fraction 0 --out good.json >train.log 2>&1

# Damaged files: one line naming the file, exit 2, nothing written to them.
size=$(stat -c %s good.db)
head -c $((size / 2)) good.db >truncated.db
head -c 3000 /dev/urandom >garbage.db
head -c $(($(stat -c %s good.json) / 2)) good.json >truncated.json
printf '[ship]\nlength_m = 9.45\nmass_kg = ' >truncated.toml
for f in truncated.db garbage.db; do
  sum=$(md5sum <"$f")
  "$h" runs --db "$f" >runs-$f.txt 2>&1
  rc=$?
  check "harbour runs refuses $f" "$([[ $rc == 2 && $(one_line runs-$f.txt) == 1 ]] \
    && grep -q "$f: damaged log database" runs-$f.txt && echo 1 || echo 0)" "exit $rc: $(cat runs-$f.txt)"
  timeout 20 "$bin/harbour-logger" --db "$f" --domain 128 >logger-$f.txt 2>&1
  rc=$?
  check "harbour-logger refuses $f" "$([[ $rc == 2 ]] && grep -q "$f: damaged log database" logger-$f.txt \
    && echo 1 || echo 0)" "exit $rc: $(tail -1 logger-$f.txt)"
  check "$f is left as it was" "$([[ $(md5sum <"$f") == "$sum" ]] && echo 1 || echo 0)"
done
timeout 20 "$bin/harbour-controller" --model truncated.json --domain 128 >controller-bad.txt 2>&1
rc=$?
check "harbour-controller refuses a truncated model" "$([[ $rc == 2 && $(one_line controller-bad.txt) == 1 ]] \
  && grep -q "truncated.json: not a valid model file" controller-bad.txt && echo 1 || echo 0)" \
  "exit $rc: $(cat controller-bad.txt)"
timeout 20 "$bin/harbour-plant" --config truncated.toml --domain 128 >plant-bad.txt 2>&1
rc=$?
check "harbour-plant refuses a truncated ship file, naming file:line" \
  "$([[ $rc == 2 && $(one_line plant-bad.txt) == 1 ]] && grep -q "truncated.toml:3:" plant-bad.txt \
  && echo 1 || echo 0)" "exit $rc: $(cat plant-bad.txt)"

# A disk that fills up under the logger.
if [[ $(id -u) == 0 ]] && mkdir -p disk && mount -t tmpfs -o size=400k tmpfs disk 2>/dev/null; then
  mounted=$work/disk
  "$h" campaign --conditions calm --headings -60:60:10 --db disk/log.db --domain 129 \
    >full.log 2>&1
  rc=$?
  check "a full disk stops the campaign, naming the logger" \
    "$([[ $rc == 1 ]] && grep -q "logger (exit 1) exited" full.log && echo 1 || echo 0)" \
    "exit $rc: $(tail -1 full.log)"
  check "the logger says the disk is full" \
    "$(grep -q "\[logger\].*database or disk is full" full.log && echo 1 || echo 0)" \
    "$(grep "\[logger\]" full.log | head -2 | tr '\n' ' ')"
  check "the logger's exit reason is the full disk" \
    "$(grep "\[logger\] harbour-logger:" full.log | grep -q "disk is full" && echo 1 || echo 0)" \
    "$(grep "\[logger\] harbour-logger:" full.log)"
  integrity=$(sqlite3 disk/log.db "pragma integrity_check" 2>&1)
  check "what was committed is intact" "$([[ $integrity == ok ]] && echo 1 || echo 0)" "$integrity"
  committed=$(sqlite3 disk/log.db "select count(*) from states" 2>&1)
  check "the committed states are readable" "$([[ $committed =~ ^[0-9]+$ && $committed -gt 0 ]] \
    && echo 1 || echo 0)" "$committed states"
  "$h" runs --db disk/log.db --json >full-runs.json 2>&1
  check "harbour runs reads the full disk's log" "$([[ $? == 0 ]] && echo 1 || echo 0)" \
    "$(head -c 200 full-runs.json)"
  umount "$mounted" && mounted=""
else
  echo "SKIP disk full: needs root and tmpfs (mount -t tmpfs)"
fi

# A partition: the pilot's traffic cut for 2 s in a real-time run.
domain=130
if [[ $(id -u) == 0 ]] && iptables -L OUTPUT -n >/dev/null 2>&1; then
  bg logger.log "$bin/harbour-logger" --domain $domain --db part.db
  bg plant.log "$bin/harbour-plant" --domain $domain --wait-for logger
  bg pilot.log "$bin/harbour-pilot" --domain $domain
  pilot=${pids[2]}
  # The client reads the logger's file: once the logger has made it.
  for _ in $(seq 100); do grep -q "logging domain" logger.log && break; sleep 0.1; done
  bg client.log "$h" campaign --attach --conditions calm --domain $domain --db part.db \
    --mode realtime --warp 4 \
    --headings 30 --time-limit 60 --run-timeout 60
  client=${pids[3]}
  for _ in $(seq 100); do grep -q "commands from 'pilot' in force" plant.log && break; sleep 0.1; done
  sleep 1
  ports=$(ss -Huapn | grep "pid=$pilot," | awk '{print $4}' | sed 's/.*://' | sort -u)
  check "the pilot's ports are known" "$([[ -n $ports ]] && echo 1 || echo 0)" "$(echo $ports)"
  mark=$(wc -c <plant.log)
  cut_at=$(ms)
  for p in $ports; do
    for r in "INPUT -i lo -p udp --dport $p -j DROP" "OUTPUT -o lo -p udp --sport $p -j DROP"; do
      iptables -I $r && rules+=("$r")
    done
  done
  said=""
  for _ in $(seq 300); do
    if tail -c +$((mark + 1)) plant.log | grep -q "rpm 0"; then said=$(ms); break; fi
    sleep 0.01
  done
  sleep 2
  # Marked before the first rule goes: the pilot may answer as soon as one direction is open.
  back_mark=$(wc -c <plant.log)
  for r in "${rules[@]}"; do iptables -D $r; done
  rules=()
  took=$((${said:-999999} - cut_at))
  check "cut off, the pilot's commands go stale: rpm 0 within 0.5 s" \
    "$([[ -n $said && $took -lt 500 ]] && echo 1 || echo 0)" "${took} ms: $(tail -c +$((mark + 1)) plant.log | grep "rpm 0" | head -1)"
  for _ in $(seq 100); do tail -c +$((back_mark + 1)) plant.log | grep -q "commands from 'pilot' in force" && break; sleep 0.1; done
  check "the link back, the pilot commands again" \
    "$(tail -c +$((back_mark + 1)) plant.log | grep -q "commands from 'pilot' in force" && echo 1 || echo 0)"
  wait "$client"
  rc=$?
  check "the run is reported and logged" "$(grep -qE "DOCKED|TIMEOUT" client.log && echo 1 || echo 0)" \
    "exit $rc: $(tail -1 client.log)"
  stop_processes
  pids=()
else
  echo "SKIP partition: needs root and iptables"
fi

echo "disk_files_partition: $passed passed, $failed failed"
[[ $failed == 0 ]]
