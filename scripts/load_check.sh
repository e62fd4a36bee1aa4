#!/usr/bin/env bash
# Load check of throwmap-server on loopback with wrk (bounded in time): requests/s and
# latency for a small JSON endpoint and for forward kinematics, errors, and the server's
# RSS before and after. Starts its own server on a free port unless URL is given.
#   scripts/load_check.sh                 10 s per endpoint
#   scripts/load_check.sh --soak          60 s FK run, RSS sampled every 10 s
#   scripts/load_check.sh --buffer        time to deliver a 1,000,000-point SRM buffer
#                                         (builds the map on the small test arm first)
#   scripts/load_check.sh --plan          p99 latency of plan creation (POST /api/plans, the
#                                         paper preset) under 8 concurrent clients
#   scripts/load_check.sh --busy          /api/health (a 20 ms probe, then wrk) and FK
#                                         latency while a SRM build (SAMPLES, default
#                                         1000000) and a plan load (4 wrk clients) run
#   scripts/load_check.sh --readers       server RSS while 5 slow clients (READERS, RATE per
#                                         client, default 1M/s) read points.csv of a 5M-sample
#                                         map (SAMPLES) on the small test arm
#   SERVER=build/server/throwmap-server THREADS=2 CONNS=32 WRK_THREADS=1 scripts/load_check.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
duration="${DURATION:-10s}"
mode="${1:-rps}"
server="${SERVER:-}"
if [[ -z "$server" ]]; then
  for c in "$root/build/server/throwmap-server" "$root/build/throwmap-server"; do
    [[ -x "$c" ]] && server="$c" && break
  done
fi
[[ -x "$server" ]] || { echo "load_check: no throwmap-server binary (set SERVER=)" >&2; exit 2; }
command -v wrk >/dev/null || { echo "load_check: wrk missing (scripts/install-deps.sh)" >&2; exit 2; }
threads="${THREADS:-1}"      # server io threads
conns="${CONNS:-16}"
wrk_threads="${WRK_THREADS:-1}"

work="$(mktemp -d)"
cleanup() {
  [[ -n "${pid:-}" ]] && kill -TERM "$pid" 2>/dev/null && wait "$pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

model_args=()
[[ ( "$mode" == "--buffer" || "$mode" == "--readers" ) && -z "${MODEL:-}" ]] && MODEL="$root/tests/server/data/arm/arm.urdf"
[[ -n "${MODEL:-}" ]] && model_args=(--model "$MODEL")
"$server" --host 127.0.0.1 --port 0 --port-file "$work/port" --data-dir "$work/data" --threads "$threads" \
  --max-samples 20000000 "${model_args[@]}" >"$work/server.log" 2>&1 &
pid=$!
for _ in $(seq 200); do [[ -s "$work/port" ]] && break; sleep 0.05; done
[[ -s "$work/port" ]] || { cat "$work/server.log" >&2; exit 1; }
port="$(cat "$work/port")"
base="http://127.0.0.1:$port"   # loopback only, by construction

rss_kb() { awk '/VmRSS/ {print $2}' "/proc/$pid/status"; }
nq="$(curl -sf "$base/api/robot" | python3 -c 'import json,sys; print(json.load(sys.stdin)["nq"])')"
q="$(python3 -c "print(','.join(['0.1']*$nq))")"
cat >"$work/fk.lua" <<LUA
wrk.method = "POST"
wrk.body = '{"q": [$q]}'
wrk.headers["Content-Type"] = "application/json"
LUA
# Counts non-2xx answers (wrk reports them but does not fail on them).
cat >"$work/report.lua" <<'LUA'
done = function(summary, latency, requests)
  io.write(string.format("  p50 %.3f ms  p99 %.3f ms  max %.3f ms\n",
    latency:percentile(50) / 1000, latency:percentile(99) / 1000, latency.max / 1000))
end
LUA
cat "$work/report.lua" >>"$work/fk.lua"

run() {  # name, script or "", path
  local name="$1" script="$2" path="$3"
  echo "== $name: wrk -t$wrk_threads -c$conns -d$duration $base$path (server threads $threads)"
  local args=(-t"$wrk_threads" -c"$conns" -d"$duration" --latency)
  [[ -n "$script" ]] && args+=(-s "$script")
  wrk "${args[@]}" "$base$path" | grep -E "Requests/sec|Non-2xx|Socket errors|Latency|99%|p50|Transfer/sec" || true
}

echo "server $server pid $pid port $port, RSS before: $(rss_kb) kB"
case "$mode" in
  rps)
    run "small JSON (/api/health)" "$work/report.lua" /api/health
    run "forward kinematics (POST /api/robot/fk)" "$work/fk.lua" /api/robot/fk
    ;;
  --soak)
    duration="${DURATION_SOAK:-60s}"
    (for _ in 1 2 3 4 5 6; do sleep 10; echo "  RSS $(rss_kb) kB"; done) &
    sampler=$!
    run "soak: forward kinematics" "$work/fk.lua" /api/robot/fk
    wait "$sampler" 2>/dev/null || true
    ;;
  --buffer)
    points="${POINTS:-1000000}"
    samples="${SAMPLES:-$((points * 13 / 10))}"
    id="$(curl -sf -H 'Content-Type: application/json' -d "{\"chain_base\": \"base\", \"chain_tip\": \"tool\", \"samples\": $samples}" \
      "$base/api/srm" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')"
    echo "building SRM $id ($samples samples)"
    for _ in $(seq 600); do
      state="$(curl -sf "$base/api/jobs/$id" | python3 -c 'import json,sys; print(json.load(sys.stdin)["state"])')"
      [[ "$state" == done || "$state" == failed || "$state" == cancelled ]] && break
      sleep 0.5
    done
    [[ "$state" == done ]] || { echo "load_check: SRM job $state" >&2; exit 1; }
    n="$(curl -sf "$base/api/srm/$id" | python3 -c 'import json,sys; print(json.load(sys.stdin)["result"]["points"])')"
    echo "map has $n points ($((n * 12)) bytes); 10 downloads of /api/srm/$id/points:"
    for _ in $(seq 10); do
      curl -s -o /dev/null -w '%{http_code} %{size_download} %{time_total}\n' "$base/api/srm/$id/points"
    done >"$work/times"
    bad="$(awk -v want="$((n * 12))" '$1 != 200 || $2 != want' "$work/times" | wc -l)"
    awk '{ printf "%.1f\n", $3 * 1000 }' "$work/times" | sort -n | tr '\n' ' ' |
      awk -v bad="$bad" '{ printf "  ms sorted: %s\n  median %.1f ms  min %.1f ms  max %.1f ms  errors %d\n", $0, ($5 + $6) / 2, $1, $10, bad }'
    ;;
  --plan)
    conns="${CONNS_PLAN:-8}"
    cat >"$work/plan.lua" <<'LUA'
wrk.method = "POST"
wrk.body = '{"preset": "paper", "request": {"retarget": true}}'
wrk.headers["Content-Type"] = "application/json"
LUA
    cat "$work/report.lua" >>"$work/plan.lua"
    # The first plan builds (or loads) the default right-arm map: not part of the figure.
    curl -sf -H 'Content-Type: application/json' -d '{"preset": "paper"}' "$base/api/plans" >/dev/null
    run "plan creation (POST /api/plans, paper preset, retargeted)" "$work/plan.lua" /api/plans
    ;;
  --busy)
    samples="${SAMPLES:-1000000}"
    curl -sf -H 'Content-Type: application/json' -d '{"preset": "paper"}' "$base/api/plans" >/dev/null  # default map
    id="$(curl -sf -H 'Content-Type: application/json' \
      -d "{\"chain_base\": \"Torso\", \"chain_tip\": \"rightHandGrasp\", \"samples\": $samples, \"seed\": 2}" \
      "$base/api/srm" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')"
    echo "building SRM $id ($samples samples) and planning with 4 clients meanwhile"
    cat >"$work/plan.lua" <<'LUA'
wrk.method = "POST"
wrk.body = '{"preset": "paper", "request": {"retarget": true}}'
wrk.headers["Content-Type"] = "application/json"
LUA
    wrk -t1 -c4 -d"$duration" -s "$work/plan.lua" "$base/api/plans" >"$work/plans.out" &
    planner=$!
    srm_state() { curl -sf "$base/api/jobs/$id" | python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["state"], round(j["progress"], 2))'; }
    # What a monitor sees: one GET /api/health every 20 ms on a keep-alive connection (not
    # a saturating client), while the SRM build and the plan load run.
    echo "== health probe: ${PROBES:-250} sequential GET /api/health, 20 ms apart (server threads $threads)"
    python3 - "$port" "${PROBES:-250}" <<'PY'
import http.client, sys, time
port, n = int(sys.argv[1]), int(sys.argv[2])
c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
ms = []
for _ in range(n):
    t0 = time.perf_counter()
    c.request("GET", "/api/health")
    r = c.getresponse(); r.read()
    assert r.status == 200, r.status
    ms.append((time.perf_counter() - t0) * 1e3)
    time.sleep(0.02)
ms.sort()
pick = lambda q: ms[min(len(ms) - 1, int(q * len(ms)))]
print("  p50 %.3f ms  p99 %.3f ms  max %.3f ms  (%d probes)" % (pick(0.5), pick(0.99), ms[-1], len(ms)))
PY
    echo "  SRM job after the probe: $(srm_state)"
    run "health under load" "$work/report.lua" /api/health
    echo "  SRM job after the health run: $(srm_state)"
    run "forward kinematics under load" "$work/fk.lua" /api/robot/fk
    wait "$planner" || true
    grep -E "Requests/sec" "$work/plans.out" | sed 's/^/  plans: /'
    echo "  SRM job at the end: $(srm_state)"
    curl -sf -X POST "$base/api/jobs/$id/cancel" >/dev/null || true
    ;;
  --readers)
    samples="${SAMPLES:-5000000}"
    readers="${READERS:-5}"
    rate="${RATE:-1M}"
    id="$(curl -sf -H 'Content-Type: application/json' -d "{\"chain_base\": \"base\", \"chain_tip\": \"tool\", \"samples\": $samples, \"seed\": 1}" \
      "$base/api/srm" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')"
    echo "building SRM $id ($samples samples)"
    for _ in $(seq 1200); do
      state="$(curl -sf "$base/api/jobs/$id" | python3 -c 'import json,sys; print(json.load(sys.stdin)["state"])')"
      [[ "$state" == done || "$state" == failed || "$state" == cancelled ]] && break
      sleep 0.5
    done
    [[ "$state" == done ]] || { echo "load_check: SRM job $state" >&2; exit 1; }
    n="$(curl -sf "$base/api/srm/$id" | python3 -c 'import json,sys; print(json.load(sys.stdin)["result"]["points"])')"
    idle="$(rss_kb)"
    echo "map has $n points; RSS idle after the build: $idle kB"
    # One full-speed read first (the map is not decoded into memory for a CSV: each read
    # streams from the file; a plan, slice or PLY would have cached it).
    curl -s -o /dev/null -w "  one full read: %{http_code} %{size_download} bytes in %{time_total} s\n" "$base/api/srm/$id/points.csv"
    cached="$(rss_kb)"
    echo "  RSS after one full read: $cached kB"
    curls=()
    for _ in $(seq "$readers"); do
      curl -s -o /dev/null --limit-rate "$rate" "$base/api/srm/$id/points.csv" &
      curls+=($!)
    done
    peak=0
    for _ in $(seq "${READ_SECONDS:-20}"); do
      sleep 1
      r="$(rss_kb)"
      ((r > peak)) && peak=$r
      t0=$(date +%s%N)
      curl -sf -o /dev/null "$base/api/health"
      echo "  RSS $r kB, health $(( ($(date +%s%N) - t0) / 1000000 )) ms (curl, process start included)"
    done
    kill "${curls[@]}" 2>/dev/null || true
    wait "${curls[@]}" 2>/dev/null || true
    echo "  $readers readers at $rate/s: peak RSS $peak kB = $(( (peak - idle) / 1024 )) MB above idle, $(( (peak - cached) / 1024 )) MB above the RSS after one full read"
    ;;
  *) echo "load_check: unknown mode $mode" >&2; exit 2 ;;
esac
echo "RSS after: $(rss_kb) kB"
kill -0 "$pid" || { echo "load_check: the server died" >&2; exit 1; }
curl -sf "$base/api/health" >/dev/null && echo "server healthy after the run"
