#!/usr/bin/env bash
# CI's container step: builds the Dockerfile with podman on a bare Debian 12 (an mmdebstrap
# minbase, imported locally because no registry is reachable), so every landing proves
# scripts/install-deps.sh on a clean system, then smoke-tests the runtime image: the server
# runs from it as its non-root user on a /data volume (buildah run --isolation chroot,
# loopback only) and is driven from the host with curl: health, the image's own HEALTHCHECK,
# the token (from a file), the page, a paper-preset plan, a simulation, a PNG render, and a
# restart that keeps the data. Prints the runtime image size and the time from `podman
# build` to a healthy server. Needs root (CI runs as root); installs podman, buildah and
# mmdebstrap when missing. Every wait is bounded; containers it starts are removed.
#
# Cached between runs in THROWMAP_CI_CACHE (default /var/cache/throwmap-ci): the base
# tarball (rebuilt after THROWMAP_CI_BASE_MAX_AGE_DAYS, default 30), a ccache and the npm
# cache for the build stage; podman's layer cache keeps the install-deps layers.
#   scripts/container-check.sh               build, then smoke-test
#   scripts/container-check.sh --smoke-only  smoke-test the image the last run built
#   THROWMAP_CI_IMAGE_TESTS=1 scripts/container-check.sh   also build and run the whole suite
#                                            in the image's build stage
# Everything runs inside main, so bash has read the whole file before the first step
# (a checkout that changes under a running CI step cannot change what it runs).
main() {
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)

cache=${THROWMAP_CI_CACHE:-/var/cache/throwmap-ci}
max_age_days=${THROWMAP_CI_BASE_MAX_AGE_DAYS:-30}
build_timeout=${THROWMAP_CI_BUILD_TIMEOUT:-3600}   # seconds for podman build
# 1: the build stage also builds and runs the whole suite (Dockerfile THROWMAP_TESTS=1), which
# proves the test-only packages on the clean system too; off by default, .ci/run runs the suite
# on the host already.
image_tests=${THROWMAP_CI_IMAGE_TESTS:-0}
image=localhost/throwmap:ci
base_tar=$cache/debian12-minbase.tar
t_start=$(date +%s)
smoke_only=0
case "${1:-}" in
  "") ;;
  --smoke-only) smoke_only=1 ;;
  *) echo "usage: scripts/container-check.sh [--smoke-only]" >&2; exit 2 ;;
esac

log() { echo "container-check: $*"; }
die() { echo "container-check: FAIL: $*" >&2; exit 1; }

[[ $(id -u) -eq 0 ]] || die "needs root (podman build and buildah run as root, as CI does)"

need=()
for tool in podman buildah mmdebstrap curl python3 flock setsid timeout; do
  command -v "$tool" >/dev/null 2>&1 || need+=("$tool")
done
if [[ ${#need[@]} -gt 0 ]]; then
  log "installing ${need[*]}"
  pkgs=()
  for tool in "${need[@]}"; do
    case $tool in flock|setsid|timeout) pkgs+=(util-linux coreutils) ;; *) pkgs+=("$tool") ;; esac
  done
  export DEBIAN_FRONTEND=noninteractive
  timeout 600 apt-get update -qq
  timeout 900 apt-get install -y -qq --no-install-recommends "${pkgs[@]}"
fi

mkdir -p "$cache/mnt/ccache" "$cache/mnt/npm"
# One container check at a time on this machine (they share the cache and the image tag).
exec 9>"$cache/lock"
timeout 3600 flock 9 || die "another container check held $cache/lock for an hour"

tmp=$(mktemp -d /tmp/throwmap-container-check.XXXXXX)
ctr=""
server_pid=""
stop_server() {
  [[ -n "$server_pid" ]] || return 0
  kill -TERM "$server_pid" 2>/dev/null || true   # timeout and buildah pass it on to the server
  for _ in $(seq 1 60); do kill -0 "$server_pid" 2>/dev/null || break; sleep 0.5; done
  # Not gone in 30 s: kill its whole process group (setsid gave it one of its own).
  if kill -0 "$server_pid" 2>/dev/null; then kill -KILL -- "-$server_pid" 2>/dev/null || true; fi
  wait "$server_pid" 2>/dev/null || true
  server_pid=""
}
cleanup() {
  stop_server
  [[ -z "$ctr" ]] || buildah rm "$ctr" >/dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT

shopt -s nullglob
cas=(/usr/local/share/ca-certificates/*.crt)   # a TLS-intercepting proxy's CAs, if the host has any
shopt -u nullglob

if [[ $smoke_only -eq 1 ]]; then
  podman image exists "$image" || die "no image $image to smoke-test: run without --smoke-only"
  size_bytes=$(podman image inspect --format '{{.Size}}' "$image")
  t_build=$(date +%s)
  t_built=$t_build
else
  # --- the base image: a Debian 12 minbase made by mmdebstrap, cached -------------------
  if [[ -f "$base_tar" ]] && [[ -n $(find "$base_tar" -mtime +"$max_age_days" 2>/dev/null) ]]; then
    log "base tarball older than $max_age_days days: rebuilding it"
    rm -f "$base_tar"
  fi
  if [[ ! -f "$base_tar" ]]; then
    log "mmdebstrap --variant=minbase bookworm -> $base_tar"
    timeout 1200 nice -n 19 mmdebstrap --quiet --variant=minbase --include=ca-certificates --format=tar \
      bookworm "$base_tar.part" || die "mmdebstrap failed"
    mv "$base_tar.part" "$base_tar"
  fi
  base_sum=$(sha256sum "$base_tar" | cut -c1-64)
  # Import only when the tagged image is not this tarball: a fresh import is a new image id,
  # which would throw away podman's layer cache.
  have_sum=$(podman image inspect --format '{{index .Labels "org.throwmap.base-sha256"}}' \
    docker.io/library/debian:12 2>/dev/null || true)
  if [[ "$have_sum" != "$base_sum" ]]; then
    log "importing the base image (tarball $base_sum)"
    podman import --quiet --change "LABEL org.throwmap.base-sha256=$base_sum" "$base_tar" \
      localhost/throwmap-ci/debian:12-minbase >/dev/null
    podman tag localhost/throwmap-ci/debian:12-minbase docker.io/library/debian:12 docker.io/library/debian:12-slim
  fi

  # --- the image build ---------------------------------------------------------------------
  build_args=(--isolation chroot --format docker --layers --pull=never -t "$image"
    --volume "$cache/mnt:/mnt" --build-arg CCACHE_DIR=/mnt/ccache --build-arg npm_config_cache=/mnt/npm)
  [[ "$image_tests" != 1 ]] || build_args+=(--build-arg THROWMAP_TESTS=1)
  if [[ ${#cas[@]} -gt 0 ]]; then
    # The host trusts a TLS-intercepting proxy: hand its CAs to npm in the build stage, mounted
    # read-only for the build only.
    mkdir -p "$tmp/ca"
    cat "${cas[@]}" > "$tmp/ca/extra-ca.pem"
    build_args+=(--volume "$tmp/ca:/media:ro" --build-arg NODE_EXTRA_CA_CERTS=/media/extra-ca.pem)
    log "passing ${#cas[@]} CA certificate(s) from /usr/local/share/ca-certificates to the build"
  fi
  log "podman build ${build_args[*]} ."
  t_build=$(date +%s)
  if ! timeout "$build_timeout" nice -n 19 podman build "${build_args[@]}" "$src" > "$cache/build.log" 2>&1; then
    tail -n 60 "$cache/build.log" >&2
    die "podman build failed (last 60 lines above, all of it in $cache/build.log)"
  fi
  t_built=$(date +%s)
  grep -E "STEP [0-9]+/|Using cache" "$cache/build.log" | sed 's/^/  /' || true
  size_bytes=$(podman image inspect --format '{{.Size}}' "$image")
  log "built $image in $((t_built - t_build)) s, $((size_bytes / 1000000)) MB"

    # Each run leaves an untagged build-stage image (sources + build tree, several hundred MB of
  # its own) and the previous runtime image: drop those older than an hour. Images that later
  # ones build on (the install-deps layers) are parents, not dangling, so the cache stays.
  podman image prune -f --filter "until=${THROWMAP_CI_PRUNE_AFTER:-1h}" >/dev/null 2>&1 || true
fi

# --- the smoke test ------------------------------------------------------------------------
podman image inspect "$image" > "$tmp/inspect.json"
read_config() {   # entrypoint + cmd, the HEALTHCHECK test, the user, as the image declares them
  python3 - "$tmp/inspect.json" "$1" <<'EOF'
import json, shlex, sys
img = json.load(open(sys.argv[1]))[0]
cfg = img.get("Config", {})
what = sys.argv[2]
if what == "command":
    print(shlex.join((cfg.get("Entrypoint") or []) + (cfg.get("Cmd") or [])))
elif what == "health":
    hc = img.get("Healthcheck") or img.get("HealthCheck") or cfg.get("Healthcheck") or {}
    test = hc.get("Test") or []
    if test[:1] == ["CMD-SHELL"] and len(test) == 2:
        print(test[1])
    elif test[:1] == ["CMD"]:
        print(shlex.join(test[1:]))
elif what == "user":
    print(cfg.get("User", ""))
EOF
}
entry=$(read_config command)
health_cmd=$(read_config health)
image_user=$(read_config user)
[[ -n "$entry" ]] || die "the image declares no ENTRYPOINT/CMD"
[[ -n "$health_cmd" ]] || die "the image has no HEALTHCHECK (built without --format docker?)"
[[ "$image_user" == throwmap ]] || die "the image runs as '$image_user', not the non-root user throwmap"

ctr=$(buildah from --pull-never --name "throwmap-ci-smoke-$$" "$image")
brun() { timeout 120 buildah run --isolation chroot "$@"; }

# Every shared library the shipped binaries need is in the runtime image.
brun "$ctr" -- sh -c 'for f in /opt/throwmap/bin/throwmap /opt/throwmap/bin/throwmap-server; do
    ldd "$f" | grep "not found" && exit 1; done; exit 0' \
  || die "a shared library of the shipped binaries is missing from the runtime list (install-deps.sh --runtime)"
uid=$(brun "$ctr" -- id -u throwmap)

# Nothing of the build's mounts (CA, ccache, npm cache) or of the proxy CA is in the image.
python3 -c 'import json, sys; env = json.load(open(sys.argv[1]))[0]["Config"].get("Env") or []
sys.exit(any(e.split("=")[0] in ("NODE_EXTRA_CA_CERTS", "CCACHE_DIR", "npm_config_cache") for e in env))' \
  "$tmp/inspect.json" || die "the runtime image's environment names a build-time CA or cache"
brun --user root "$ctr" -- sh -c '[ -z "$(ls -A /mnt)$(ls -A /media)" ] && [ ! -e /root/.npm ] && [ ! -e /ca ]' \
  || die "the runtime image holds build mounts or caches (/mnt, /media, /root/.npm, /ca)"
for ca in "${cas[@]}"; do
  line=$(sed -n 2p "$ca")   # the first base64 line of the certificate
  [[ -n "$line" ]] || continue
  rc=0
  brun --user root "$ctr" -- grep -rqF -- "$line" /etc/ssl /usr/local/share /opt/throwmap 2>/dev/null || rc=$?
  [[ $rc -ne 0 ]] || die "the runtime image holds the host's CA $ca"
  [[ $rc -eq 1 ]] || die "could not search the runtime image for the host's CA $ca (grep exit $rc)"
done

mkdir -p "$tmp/data" "$tmp/secrets"
chown "$uid" "$tmp/data"
token=$(python3 -c 'import secrets; print(secrets.token_hex(16))')
printf '%s\n' "$token" > "$tmp/secrets/throwmap-token"
chown "$uid" "$tmp/secrets/throwmap-token"
chmod 0400 "$tmp/secrets/throwmap-token"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
base="http://127.0.0.1:$port"

start_server() {   # $1: log file. The image's own entry point and user; loopback only.
  local log_file=$1   # before `set --` below replaces the positional parameters
  # shellcheck disable=SC2086 # $entry is the image's command, word-split as shlex wrote it
  eval "set -- $entry"
  setsid timeout 3600 buildah run --isolation chroot --user throwmap \
    --volume "$tmp/data:/data" --volume "$tmp/secrets:/run/secrets:ro" \
    --env THROWMAP_HOST=127.0.0.1 --env THROWMAP_PORT="$port" \
    --env THROWMAP_TOKEN_FILE=/run/secrets/throwmap-token \
    "$ctr" -- "$@" > "$log_file" 2>&1 &
  server_pid=$!
}
wait_healthy() {   # up to 120 s
  for _ in $(seq 1 240); do
    if curl -fsS --max-time 2 "$base/api/health" >/dev/null 2>&1; then return 0; fi
    kill -0 "$server_pid" 2>/dev/null || { cat "$1" >&2; die "the server exited before it was healthy"; }
    sleep 0.5
  done
  cat "$1" >&2
  die "the server was not healthy within 120 s"
}
# req METHOD PATH [JSON]: prints the status code, the body goes to $tmp/body.
req() {
  local args=(-sS --max-time "${REQ_TIMEOUT:-60}" -o "$tmp/body" -w '%{http_code}' -X "$1"
    -H "Authorization: Bearer $token")
  [[ $# -lt 3 ]] || args+=(-H 'Content-Type: application/json' --data "$3")
  curl "${args[@]}" "$base$2" || echo 000
}
expect() {   # expect CODE METHOD PATH [JSON]
  local want=$1 got
  shift
  got=$(req "$@")
  [[ "$got" == "$want" ]] || { head -c 600 "$tmp/body" >&2; echo >&2; die "$1 $2 answered $got, expected $want"; }
}
json() { python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); print(eval(sys.argv[2], {"d": d}))' "$tmp/body" "$1"; }

t_run=$(date +%s)
start_server "$tmp/server1.log"
wait_healthy "$tmp/server1.log"
t_healthy=$(date +%s)
log "healthy on $base $((t_healthy - t_run)) s after buildah run" \
  "$([[ $smoke_only -eq 1 ]] || echo "($((t_healthy - t_build)) s after podman build started)")"

# The image's HEALTHCHECK, run inside the container as the image declares it.
brun --user throwmap --env THROWMAP_PORT="$port" "$ctr" -- /bin/sh -c "$health_cmd" \
  || die "the image's HEALTHCHECK failed against a healthy server"

# The token is read from the file: /api needs it, health does not.
code=$(curl -sS --max-time 10 -o /dev/null -w '%{http_code}' "$base/api/robot" || echo 000)
[[ "$code" == 401 ]] || die "GET /api/robot without the token answered $code, expected 401"
expect 200 GET /api/robot
expect 200 GET /api/render/status
log "render status: $(head -c 300 "$tmp/body")"
code=$(curl -sS --max-time 10 -o "$tmp/page" -w '%{http_code}' "$base/" || echo 000)
[[ "$code" == 200 ]] && grep -qi "<html" "$tmp/page" || die "the page / answered $code without HTML"

# A plan with the paper preset (the first one builds the default map: allow 15 min).
t0=$(date +%s)
REQ_TIMEOUT=900 expect 201 POST /api/plans '{"preset": "paper"}'
[[ $(json 'd["status"]') == ok ]] || die "the paper plan's status is $(json 'd["status"]'), not ok"
plan=$(json 'd["id"]')
log "plan $plan (paper preset) in $(( $(date +%s) - t0 )) s"
expect 200 GET "/api/plans/$plan"
sha256sum < "$tmp/body" > "$tmp/plan.sha"

# A simulation of it, polled to the end (bounded).
t0=$(date +%s)
code=$(req POST /api/simulations "{\"plan\": \"$plan\", \"wait_ms\": 10000}")
[[ "$code" == 201 || "$code" == 202 ]] || { head -c 600 "$tmp/body" >&2; die "POST /api/simulations answered $code"; }
sim=$(json 'd["id"]')
for _ in $(seq 1 300); do
  expect 200 GET "/api/simulations/$sim"
  state=$(json 'd["state"]')
  [[ "$state" == queued || "$state" == running ]] || break
  sleep 2
done
[[ "$state" == done ]] || { head -c 600 "$tmp/body" >&2; die "simulation $sim ended '$state', not done"; }
log "simulation $sim done in $(( $(date +%s) - t0 )) s"

# A render of the simulated throw: a PNG from Mesa's EGL in the image.
REQ_TIMEOUT=120 expect 200 GET "/api/render.png?width=320&height=240&simulation=$sim"
[[ $(head -c 8 "$tmp/body" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || die "render.png is not a PNG"
log "render 320x240: $(stat -c %s "$tmp/body") bytes of PNG"

# A restart keeps the data: the same plan, the simulation, and nothing owned by root.
stop_server
if brun --user throwmap --env THROWMAP_PORT="$port" "$ctr" -- /bin/sh -c "$health_cmd" >/dev/null 2>&1; then
  die "the image's HEALTHCHECK passed with the server stopped"
fi
[[ -z $(find "$tmp/data" ! -uid "$uid" -print -quit) ]] || die "files in /data not owned by the throwmap user"
start_server "$tmp/server2.log"
wait_healthy "$tmp/server2.log"
expect 200 GET "/api/plans/$plan"
sha256sum < "$tmp/body" | cmp -s - "$tmp/plan.sha" || die "plan $plan changed across the restart"
expect 200 GET "/api/simulations/$sim"
[[ $(json 'd["state"]') == done ]] || die "simulation $sim is not done after the restart"
log "restart: plan $plan and simulation $sim kept"
stop_server

t_end=$(date +%s)
if [[ $smoke_only -eq 1 ]]; then
  log "OK: image $((size_bytes / 1000000)) MB (smoke test only), whole step $((t_end - t_start)) s"
else
  log "OK: image $((size_bytes / 1000000)) MB, podman build $((t_built - t_build)) s," \
    "podman build to healthy server $((t_healthy - t_build)) s, whole step $((t_end - t_start)) s"
fi
}

main "$@"
exit
