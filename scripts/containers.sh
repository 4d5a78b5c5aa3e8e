#!/usr/bin/env bash
# Podman for harbour's container tier and compose deployments on a Debian 12 host without a
# Docker engine (docs/deploy.md, "Containers on a host without Docker"). Prints the lines to
# eval, e.g.  eval "$(scripts/containers.sh --service)".
#
#   scripts/containers.sh [--service] [--base IMAGE] [DIR]
#
# - installs podman, runc, debootstrap and docker-compose from Debian's archive when missing;
# - writes DIR/containers.conf (default DIR /tmp/harbour-podman), changing no system file:
#   runc as the OCI runtime (crun fails on a cgroup-v1 hybrid host), ulimits a VM can grant,
#   host networking for every container (DDS discovery across containers on one host, and no
#   bridge network putting traffic on private addresses), cgroupfs, a file events logger; its
#   netavark stand-in refuses bridge networks, so a compose file asking for one fails loudly;
# - with --service: starts `podman system service` on DIR/podman.sock once (its pid in
#   DIR/service.pid) and prints DOCKER_HOST, for docker-compose and the docker CLI;
# - with --base IMAGE: makes IMAGE (e.g. localhost/bookworm-min) from Debian's archive with
#   debootstrap unless it exists — a Debian 12 base image where no registry can be reached.
# Exit status 3 (with the reason on stderr) where containers cannot run: not root, podman not
# installable, or podman unable to start a container (inside a container without the privileges,
# for one: marker files such as /.dockerenv say too little, so it is tried).
set -euo pipefail
service=0
base=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --service) service=1; shift ;;
    --base) base=$2; shift 2 ;;
    -*) echo "containers.sh: unknown flag $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
dir=${1:-/tmp/harbour-podman}
cannot() { echo "containers.sh: containers cannot run here: $*" >&2; exit 3; }
[[ $(id -u) -eq 0 ]] || cannot "rootful podman needs root"
mkdir -p "$dir/helpers"
need=()
for tool in podman runc debootstrap docker-compose; do command -v "$tool" >/dev/null || need+=("$tool"); done
if [[ ${#need[@]} -gt 0 ]]; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    podman runc debootstrap docker-compose catatonit conmon >"$dir/apt.log" 2>&1 \
    || cannot "apt-get install ${need[*]} failed (see $dir/apt.log)"
fi
printf '#!/bin/sh\necho "harbour: bridge networking is not used here; use network_mode: host" >&2\nexit 1\n' \
  >"$dir/helpers/netavark"
chmod +x "$dir/helpers/netavark"
ln -sf /usr/bin/catatonit "$dir/helpers/catatonit"
cat >"$dir/containers.conf" <<CONF
[containers]
default_ulimits = ["nofile=20000:20000", "nproc=32768:32768"]
netns = "host"
[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"
conmon_path = ["/usr/bin/conmon"]
helper_binaries_dir = ["$dir/helpers"]
CONF
export CONTAINERS_CONF=$dir/containers.conf
echo "export CONTAINERS_CONF=$dir/containers.conf"
if [[ -n $base ]] && ! podman image exists "$base"; then
  rootfs=$(mktemp -d)
  trap 'rm -rf "$rootfs"' EXIT
  echo "containers.sh: making $base with debootstrap (about a minute)" >&2
  debootstrap --variant=minbase bookworm "$rootfs" http://deb.debian.org/debian >"$dir/debootstrap.log" 2>&1 \
    || cannot "debootstrap failed (see $dir/debootstrap.log)"
  tar -C "$rootfs" -c . | podman import --change 'CMD ["/bin/bash"]' - "$base" >/dev/null 2>&1
fi
if [[ -n $base ]] && ! podman run --rm --network host "$base" true >"$dir/run.log" 2>&1; then
  cannot "podman cannot run a container: $(tail -1 "$dir/run.log")"
fi
if [[ $service == 1 ]]; then
  if [[ ! -S $dir/podman.sock ]] || ! podman --url "unix://$dir/podman.sock" info >/dev/null 2>&1; then
    setsid podman system service --time=0 "unix://$dir/podman.sock" >"$dir/service.log" 2>&1 </dev/null &
    echo $! >"$dir/service.pid"
    # The socket appears once the service listens.
    timeout 10 bash -c "until [[ -S '$dir/podman.sock' ]]; do sleep 0.1; done" \
      || cannot "podman system service did not start (see $dir/service.log)"
  fi
  echo "export DOCKER_HOST=unix://$dir/podman.sock"
fi
