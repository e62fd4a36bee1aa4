#!/usr/bin/env bash
# Runs every test: installs what is missing (scripts/install-deps.sh), configures the build
# when build/ is absent or half-configured (a configure that failed or was interrupted leaves
# CMakeCache.txt without a Makefile / build.ninja), builds, then ctest over the whole suite.
# Extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh

# Usable only when a configure of this source tree completed: the cache and the generator's file.
configured() {
  [[ -f build/CMakeCache.txt ]] || return 1
  [[ -f build/Makefile || -f build/build.ninja ]] || return 1
  local home
  home=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' build/CMakeCache.txt)
  [[ "$home" -ef . ]]
}

if ! configured; then
  echo "test: build/ is not a completed configure of this tree: configuring" >&2
  if [[ -f build/CMakeCache.txt ]]; then
    home=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' build/CMakeCache.txt)
    # A cache of another source tree cannot be reused at all.
    [[ "$home" -ef . ]] || rm -rf build/CMakeCache.txt build/CMakeFiles
  fi
  # Again over the old cache (it keeps the options given before, e.g. -DTHROWMAP_WERROR=ON);
  # if that fails too, once from a clean cache.
  type=()
  [[ -f build/CMakeCache.txt ]] || type=(-DCMAKE_BUILD_TYPE=Release)
  if ! cmake -S . -B build "${type[@]}"; then
    echo "test: configure failed over the old cache: configuring from a clean one" >&2
    rm -rf build/CMakeCache.txt build/CMakeFiles
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
  fi
fi
jobs=$(nproc 2>/dev/null || echo 2)
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs" "$@"
