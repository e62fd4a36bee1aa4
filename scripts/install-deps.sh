#!/usr/bin/env bash
# Installs every system package throwmap needs to build, test and run on Debian 12.
# Used by the README, .ci/run and the Dockerfile, so all three stay identical. The lists are
# complete for a clean Debian 12 minbase: .ci/run's container step (scripts/container-check.sh)
# builds the Dockerfile from one, so a package missing here fails CI.
#   scripts/install-deps.sh            build + test dependencies
#   scripts/install-deps.sh --runtime  only what the built server needs at run time
set -euo pipefail

runtime_only=0
[[ "${1:-}" == "--runtime" ]] && runtime_only=1

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi

RUNTIME_PKGS=(
  libbullet3.24 libassimp5 liburdfdom-model3.0 liburdfdom-world3.0 libtinyxml2.6.2v5
  libconsole-bridge1.0 libfcl0.7 libccd2 libpng16-16 libglpk40 zlib1g libbullet-extras3.24 libmeshoptimizer2d
  libegl1 libegl-mesa0 libgl1-mesa-dri libgles2 libopengl0 ca-certificates curl
)
BUILD_PKGS=(
  build-essential cmake pkg-config git ccache
  libbullet-dev libbullet-extras-dev libmeshoptimizer-dev libeigen3-dev libassimp-dev libboost1.81-dev nlohmann-json3-dev
  liburdfdom-dev libtinyxml-dev libfcl-dev libccd-dev libcli11-dev libnanoflann-dev
  libgtest-dev libgmock-dev libbenchmark-dev libglpk-dev
  libpng-dev zlib1g-dev libstb-dev libegl-dev libgles-dev libopengl-dev libgl1-mesa-dri libegl-mesa0
  curl python3
  wrk clang libclang-rt-14-dev
  gnuplot-nox ffmpeg
  chromium
)
# The web front end's build (Node.js 18+, npm); a Node.js already on the PATH is kept.
{ command -v node && command -v npm; } >/dev/null 2>&1 || BUILD_PKGS+=(nodejs npm)

export DEBIAN_FRONTEND=noninteractive
if [[ $runtime_only -eq 1 ]]; then
  pkgs=("${RUNTIME_PKGS[@]}")
else
  pkgs=("${BUILD_PKGS[@]}")
fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "install-deps: all ${#pkgs[@]} packages present"
