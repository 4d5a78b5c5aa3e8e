# Sourced by the integration tier's shell tests: one line per check, and the processes a test
# started stopped and reaped on every path.
#   check NAME OK(1|0) [DETAIL]   prints PASS/FAIL NAME: DETAIL and counts it
#   pids+=($!)                    a process to stop at the end (its own pid, not a subshell's)
#   stop_processes                SIGTERM each, SIGKILL after 5 s, reap; safe to call twice
#   bg LOG PROGRAM ARGS...        PROGRAM in the background, output to LOG, added to pids
passed=0
failed=0
pids=()
check() {
  if [[ $2 == 1 ]]; then passed=$((passed + 1)); echo "PASS $1${3:+: $3}"; else
    failed=$((failed + 1)); echo "FAIL $1${3:+: $3}"; fi
}
stop_processes() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null
    wait "$p" 2>/dev/null
  done
  return 0
}
bg() {
  local log=$1
  shift
  (exec "$@" >"$log" 2>&1) &
  pids+=($!)
}
