#!/usr/bin/env bash
# One command: install the Debian packages, build, and start the server on the embedded
# Hubo KHR-4 model at http://127.0.0.1:8080 (flags after the script go to the server).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
exec build/server/throwmap-server "$@"
