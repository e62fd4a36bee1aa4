#!/usr/bin/env bash
# Builds the request-decoder fuzzer with clang (libFuzzer + ASan + UBSan) and runs it for
# a bounded time. Exit status non-zero on a crash, leak or abort (the target aborts on
# any 5xx answer to bad input).
#   scripts/fuzz.sh            60 s
#   scripts/fuzz.sh 300        5 minutes
#   FUZZ_BUILD_DIR=/tmp/x scripts/fuzz.sh
set -euo pipefail
seconds="${1:-60}"
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="${FUZZ_BUILD_JOBS:-2}"

command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ missing (scripts/install-deps.sh)" >&2; exit 2; }
san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DTHROWMAP_FUZZ=ON -DTHROWMAP_BUILD_TESTS=OFF -DTHROWMAP_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" --target fuzz_request -j "$jobs"

corpus="$build/fuzz-corpus"
mkdir -p "$corpus"
# Seeds: a few well-formed requests so the fuzzer starts past the HTTP grammar.
printf 'GET /api/health HTTP/1.1\r\nHost: x\r\n\r\n' >"$corpus/health"
printf 'POST /api/robot/fk HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 18\r\n\r\n{"q": [0, 0, 0.5]}' >"$corpus/fk"
printf '{"q": {"j2": 1e999}, "mode": "proxy"}' >"$corpus/json"
printf 'GET /%%2e%%2e/etc/passwd?x=%%zz&y=1 HTTP/1.1\r\n\r\n' >"$corpus/traversal"
printf '{"chain_base": "base", "chain_tip": "tool", "samples": 8, "active_joints": ["j1"]}' >"$corpus/srm"
printf '{"preset": "paper", "request": {"t_e": 0.1, "ik": {"method": "dls", "gain": 0.5}, "q_initial": {"j1": 0.2}}}' >"$corpus/plan"
printf '{"target": [3, 0, -1], "pitch_deg": 45, "style": "underhand", "entry": "moving", "seed": 18446744073709551615}' >"$corpus/request"
printf '{"plan": "0123456789abcdef", "options": {"dt": 0.001}, "monte_carlo": {"runs": 3}, "wait_ms": 0}' >"$corpus/simulation"

cd "$build"
ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" \
  ./server/fuzz_request -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 "$corpus"
