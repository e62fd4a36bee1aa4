#!/usr/bin/env bash
# The OpenAPI checks (check.mjs): installs the pinned tools with `npm ci` from the committed
# package-lock.json when node_modules is missing or older than the lock, then runs them.
set -euo pipefail
cd "$(dirname "$0")"
for tool in node npm; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "openapi: '$tool' not found: scripts/install-deps.sh installs Debian's nodejs and npm" >&2
    exit 1
  fi
done
if ! node -e 'const [a,b]=process.versions.node.split(".").map(Number); process.exit(a>18||(a===18&&b>=17)?0:1)'; then
  echo "openapi: Node.js $(node --version) is too old: the checks need 18.17 or later" >&2
  exit 1
fi
stamp=node_modules/.package-lock.json   # written by npm after every install
if [[ ! -f "$stamp" || package-lock.json -nt "$stamp" ]]; then
  npm ci --no-audit --no-fund
fi
exec node check.mjs "$@"
