#!/usr/bin/env bash
# A single-node Slurm cluster from Debian's packages on loopback, in a private network namespace (munged, slurmctld and slurmd
# with a slurm.conf written here, in a private temporary directory), a small sweep submitted
# with `throwmap sweep submit --slurm` as a 2-shard job array plus the merge that depends on it,
# and the merged table compared byte for byte with the same sweep run locally. Prints the
# local and the Slurm wall times (BENCHMARKS.md). Its daemons are stopped on every exit.
#
#   scripts/slurm-test.sh [BUILD_DIR]      (default build; THROWMAP_BIN overrides the binary,
#                                          THROWMAP_SLURM_SWEEP the sweep's options)
#
# Installs munge, slurmctld, slurmd, slurm-client (and iproute2) with apt-get when missing (root
# only; their services are not started by the install). Runs as root: the jobs run as the
# submitting user. THROWMAP_SLURM_KEEP=1 keeps the temporary directory (configs, logs).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${THROWMAP_BIN:-$PWD/${1:-build}/cli/throwmap}
[ -x "$BIN" ] || { echo "slurm-test: $BIN is missing (build first: scripts/build.sh)" >&2; exit 2; }

need=()
for tool in munged:munge slurmctld:slurmctld slurmd:slurmd sbatch:slurm-client ip:iproute2 unshare:util-linux; do
  command -v "${tool%%:*}" >/dev/null 2>&1 || need+=("${tool#*:}")
done
if [ ${#need[@]} -gt 0 ]; then
  [ "$(id -u)" = 0 ] || { echo "slurm-test: needs root to install ${need[*]}" >&2; exit 2; }
  # No service may start during the install (ours run on their own config and ports).
  policy=/usr/sbin/policy-rc.d
  made_policy=0
  if [ ! -e "$policy" ]; then printf '#!/bin/sh\nexit 101\n' > "$policy"; chmod 755 "$policy"; made_policy=1; fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${need[@]}" ||
    { DEBIAN_FRONTEND=noninteractive apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${need[@]}"; }
  if [ "$made_policy" = 1 ]; then rm -f "$policy"; fi
fi

# Loopback only: slurmctld 22.05 listens on 0.0.0.0 whatever CommunicationParameters says, so
# the whole cluster (and this test) runs in a network namespace of its own whose only
# interface is the loopback one.
if [ "${THROWMAP_SLURM_NETNS:-0}" != 1 ]; then
  if unshare --net true 2>/dev/null; then
    exec unshare --net env THROWMAP_SLURM_NETNS=1 THROWMAP_BIN="$BIN" "$PWD/scripts/slurm-test.sh"
  fi
  echo "slurm-test: cannot make a private network namespace (unshare --net, root); not starting slurmctld, which would listen on every address" >&2
  exit 1
fi
ip link set lo up
# Slurm resolves with AI_ADDRCONFIG, which ignores loopback addresses: one more address on lo
# (nothing outside this namespace routes to it) makes IPv4 count as configured.
ip addr add 10.254.254.1/32 dev lo
if ip -o link show | grep -v -q ': lo:'; then echo "slurm-test: the namespace has more than loopback" >&2; exit 1; fi

T=$(mktemp -d /tmp/throwmap-slurm.XXXXXX)
chmod 700 "$T"
pids=()
cleanup() {
  local rc=$?
  export SLURM_CONF="$T/slurm.conf"
  if [ -f "$SLURM_CONF" ] && command -v scancel >/dev/null; then timeout 10 scancel --user "$(id -un)" >/dev/null 2>&1 || true; fi
  # The daemons this script started, by their process ids, newest first.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -TERM "${pids[i]}" 2>/dev/null || true; done
  for _ in $(seq 50); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.2
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  if [ "$rc" != 0 ]; then
    for f in "$T"/*.log "$T"/*.out "$T"/run/slurm/*.log; do [ -f "$f" ] && { echo "---- $f"; tail -n 30 "$f"; }; done >&2
  fi
  if [ "${THROWMAP_SLURM_KEEP:-0}" = 1 ]; then echo "slurm-test: kept $T" >&2; else rm -rf "$T"; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Free loopback ports for slurmctld and slurmd (a system Slurm may hold 6817/6818).
port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
CTLD_PORT=$(port)
SLURMD_PORT=$(port)
while [ "$SLURMD_PORT" = "$CTLD_PORT" ]; do SLURMD_PORT=$(port); done
NCPU=$(nproc)
USER_NAME=$(id -un)

dd if=/dev/urandom of="$T/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge.key"
munged --foreground --force --key-file="$T/munge.key" --socket="$T/munge.sock" --pid-file="$T/munged.pid" \
  --log-file="$T/munged.log" --seed-file="$T/munged.seed" > "$T/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$T/munge.sock" ] && break; sleep 0.1; done
[ -S "$T/munge.sock" ] || { echo "slurm-test: munged did not start" >&2; exit 1; }

mkdir -p "$T/state" "$T/spool"
cat > "$T/slurm.conf" <<EOF
# Written by scripts/slurm-test.sh: one node on loopback, nothing persistent.
ClusterName=throwmap-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=$USER_NAME
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge.sock
CredType=cred/munge
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SlurmdTimeout=60
InactiveLimit=0
MinJobAge=60
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$NCPU State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$T/slurm.conf"
# (0.0.0.0 in this namespace is the loopback interface alone.)
slurmctld -D -i -f "$SLURM_CONF" > "$T/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" > "$T/slurmd.out" 2>&1 &
pids+=($!)
ready=0
for _ in $(seq 120); do
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || { echo "slurm-test: a daemon exited (pid $p)" >&2; exit 1; }; done
  state=$(timeout 5 sinfo -h -n localhost -o %T 2>/dev/null || true)
  case "$state" in
    idle*) ready=1; break ;;
    down*|drain*) scontrol update nodename=localhost state=resume >/dev/null 2>&1 || true ;;
  esac
  sleep 0.5
done
[ "$ready" = 1 ] || { echo "slurm-test: the node did not come up (state '${state:-none}')" >&2; exit 1; }
echo "slurm-test: Slurm $(sinfo --version | awk '{print $2}') up on 127.0.0.1:$CTLD_PORT, $NCPU CPUs"

# The same small sweep both ways: 4 targets within reach, a 20,000-sample map, 2 Monte Carlo runs.
echo '{"max_candidates": 60}' > "$T/request.json"
# THROWMAP_SLURM_SWEEP replaces these options (BENCHMARKS.md: "--x 1.5:4:6 --y -1:1:5").
if [ -n "${THROWMAP_SLURM_SWEEP:-}" ]; then
  read -r -a SWEEP <<< "$THROWMAP_SLURM_SWEEP"
else
  SWEEP=(--x 1.4:1.6:2 --y -0.2:0:2 --request "$T/request.json" --srm-samples 20000 --monte-carlo 2)
fi
SWEEP+=(--srm-cache "$T/cache" --no-heatmap)
# The map first, into the cache both runs read, so that neither time includes sampling it.
samples=100000
for ((i = 0; i + 1 < ${#SWEEP[@]}; i++)); do [ "${SWEEP[i]}" = --srm-samples ] && samples=${SWEEP[i + 1]}; done
"$BIN" --threads 2 srm build --chain-tip rightHandGrasp --samples "$samples" --seed 1 --cache-dir "$T/cache" >/dev/null
t0=$(date +%s.%N)
"$BIN" --threads 2 sweep "${SWEEP[@]}" --no-progress --out "$T/local"
t1=$(date +%s.%N)
"$BIN" --threads 2 sweep submit --slurm --shards 2 --cpus-per-task 1 --time 00:10:00 --partition debug \
  "${SWEEP[@]}" --out "$T/run"
done_ok=0
for _ in $(seq 600); do
  queue=$(timeout 5 squeue -h 2>/dev/null || echo busy)
  if [ -f "$T/run/summary.json" ] && [ -z "$queue" ]; then done_ok=1; break; fi
  if [ -f "$T/run/slurm/merge.log" ] && [ -z "$queue" ]; then break; fi
  sleep 0.5
done
t2=$(date +%s.%N)
[ "$done_ok" = 1 ] || { echo "slurm-test: the array and its merge did not finish within 300 s" >&2; squeue >&2 || true; exit 1; }
for f in results.csv results.jsonl; do
  cmp "$T/local/$f" "$T/run/$f" || { echo "slurm-test: $f differs between the local run and the Slurm array + merge" >&2; exit 1; }
done
python3 - "$T/local/summary.json" "$T/run/summary.json" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for s in (a, b):
    s.pop("timing")
sys.exit(0 if a == b else "slurm-test: summary.json differs beyond its timing")
EOF
awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN { printf "slurm-test: passed: the 2-shard array + merge gave the local table byte for byte; local %.1f s, Slurm (submit to merged table) %.1f s\n", b - a, c - b }'
