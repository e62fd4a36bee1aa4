#!/usr/bin/env bash
# Builds the web front end into web/dist (served by throwmap-server), or into OUT_DIR.
# Runs `npm ci` only when web/node_modules is missing or older than web/package-lock.json,
# then `vite build`.
#   scripts/build-web.sh [OUT_DIR]
set -euo pipefail
out=""
if [[ $# -gt 0 ]]; then out=$(realpath -m "$1"); fi
cd "$(dirname "$0")/../web"
for tool in node npm; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "build-web: '$tool' not found: install Node.js 18+ and npm (scripts/install-deps.sh installs Debian's nodejs and npm)" >&2
    exit 1
  fi
done
major=$(node -p 'process.versions.node.split(".")[0]')
if [[ "$major" -lt 18 ]]; then
  echo "build-web: Node.js $(node --version) is too old: the front end needs 18 or later" >&2
  exit 1
fi
stamp=node_modules/.package-lock.json   # written by npm after every install
if [[ ! -f "$stamp" || package-lock.json -nt "$stamp" ]]; then
  npm ci --no-audit --no-fund
fi
if [[ -n "$out" ]]; then
  npm run --silent build -- --outDir "$out" --emptyOutDir
  echo "build-web: built into $out"
else
  npm run --silent build
  echo "build-web: web/dist is up to date"
fi
