# Shared by the container tier's scripts (sourced): podman set up or the test skipped, and the
# runtime image of this build tree made once — localhost/harbour-ci:<version>, from the .deb
# CPack packs of the build — and reused by every test of the tier until the cleanup test removes
# it. Each script defines `work` (a temporary directory) before sourcing, and prints
# "$passed passed, $failed failed" at its end.
passed=0
failed=0
check() { # NAME OK(1|0) DETAIL: one line per check
  if [[ $2 == 1 ]]; then passed=$((passed + 1)); echo "PASS $1${3:+: $3}"; else
    failed=$((failed + 1)); echo "FAIL $1${3:+: $3}"; fi
}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
base=localhost/bookworm-min

# Podman ready (CONTAINERS_CONF exported), the base image made; exit 77 (skipped) where
# containers cannot run.
setup_podman() {
  local env_lines rc
  set +e
  env_lines=$("$root/scripts/containers.sh" "$@" --base "$base" 2>"$work/containers.err")
  rc=$?
  set -e
  if [[ $rc == 3 ]]; then
    echo "SKIP: $(cat "$work/containers.err")"
    exit 77
  fi
  if [[ $rc != 0 ]]; then
    cat "$work/containers.err" >&2
    check "podman is set up" 0 "scripts/containers.sh exit $rc"
    exit 1
  fi
  eval "$env_lines"
}

# ensure_image BUILD_DIR: sets `deb`, `version` (the package's, which must be the build's) and
# `image`; packs and builds only what is missing.
ensure_image() {
  local build=$1
  if ! ls "$build"/harbour_*_amd64.deb >/dev/null 2>&1; then
    ( cd "$build" && cpack -G DEB >"$work/cpack.log" 2>&1 ) \
      || { tail -20 "$work/cpack.log"; check "cpack makes the package" 0; exit 1; }
  fi
  deb=$(ls -t "$build"/harbour_*_amd64.deb | head -1)
  version=$(dpkg-deb -f "$deb" Version)
  local built
  built=$("$build/bin/harbour" --version | cut -d' ' -f2)
  if [[ $built != "$version" ]]; then
    check "the package is of this build" 0 "package $version, build $built: rebuild, then test"
    exit 1
  fi
  image=localhost/harbour-ci:${version//+/_}
  if ! podman image exists "$image"; then
    mkdir -p "$work/ctx"
    cp "$deb" "$work/ctx/"
    podman build --network host -q -f "$root/docker/Dockerfile.runtime" --build-arg "BASE=$base" \
      -t "$image" "$work/ctx" >"$work/build.log" 2>&1 \
      || { tail -20 "$work/build.log"; check "the runtime image builds from the package" 0; exit 1; }
  fi
}

# The compose scripts' shared steps. Each script defines `project` and a `compose` function
# (docker-compose -p "$project" -f deploy/compose/compose.yaml "$@") before calling them.

# run_sim_campaign [LABEL]: `compose --profile sim up -d` (a check named "LABELcompose --profile
# sim up -d"), then waits for the one-shot campaign job. Sets `start` (s since the epoch), `rc`
# (the job's exit status, or "timeout" after 180 s) and `got` (its last "n of N docked" line);
# its output is kept in $work/campaign.log.
run_sim_campaign() {
  local label=${1:-} campaign
  start=$(date +%s)
  compose --profile sim up -d >"$work/up.log" 2>&1 \
    || { tail -20 "$work/up.log"; check "${label}compose --profile sim up -d" 0; exit 1; }
  check "${label}compose --profile sim up -d" 1 "$(( $(date +%s) - start )) s"
  campaign=$(compose --profile sim ps -q campaign)
  rc=$(timeout 180 podman wait "$campaign" 2>/dev/null || echo timeout)
  podman logs "$campaign" >"$work/campaign.log" 2>&1 || true
  got=$(grep -E "of .* docked" "$work/campaign.log" | tail -1 || true)
}

# The project's log volume (docker-compose 1.29 names it with or without the dashes).
log_volume() {
  podman volume ls -q | grep "^${project//-/}_harbour-log$\|^${project}_harbour-log$" | head -1
}

# volume_runs VOLUME: `harbour runs --json` of the log in VOLUME, read from another container.
volume_runs() {
  podman run --rm --network host -v "$1:/data:ro" "$image" harbour runs --db /data/harbour.db \
    --json 2>&1 || true
}

# check_down_leaves_nothing PROFILE_FLAGS...: `down -v` with those profiles, then no container
# and no volume of the project may be left.
check_down_leaves_nothing() {
  local left vols
  compose "$@" down -v --timeout 5 >"$work/down.log" 2>&1
  left=$(podman ps -a --filter "label=com.docker.compose.project=$project" -q | wc -l)
  vols=$(podman volume ls -q | grep -c "$project\|${project//-/}" || true)
  check "down -v leaves no container and no volume" "$([[ $left == 0 && $vols == 0 ]] && echo 1 || echo 0)" \
    "$left containers, $vols volumes"
}
