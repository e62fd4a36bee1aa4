#!/usr/bin/env bash
# Configures and builds throwmap (Release) into ./build. Extra args go to cmake configure.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j"$jobs"
scripts/build-web.sh   # the web front end -> web/dist (npm ci when needed, then vite build)
