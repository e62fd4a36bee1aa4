#!/usr/bin/env bash
# Runs the Google Benchmark binaries (Release build) and writes JSON + console output to
# bench-results/. Usage: scripts/bench.sh [filter-regex]   e.g. scripts/bench.sh collision
set -euo pipefail
cd "$(dirname "$0")/.."
filter="${1:-.}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DTHROWMAP_BUILD_BENCH=ON >/dev/null
cmake --build build -j"$(nproc 2>/dev/null || echo 2)"
mkdir -p bench-results
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs) x $(nproc)"
  echo "commit: $(git rev-parse --short HEAD 2>/dev/null || echo none)"
} | tee bench-results/machine.txt
for exe in build/bench/bench_*; do
  name=$(basename "$exe")
  [[ -x "$exe" && "$name" =~ $filter ]] || continue
  echo "== $name"
  "$exe" --benchmark_out="bench-results/$name.json" --benchmark_out_format=json | tee "bench-results/$name.txt"
done
