#!/bin/sh
# The container's entry point: starts throwmap-server on THROWMAP_HOST:THROWMAP_PORT
# (default 0.0.0.0:8080) with its data in THROWMAP_DATA_DIR (default /data). Arguments are
# passed on to the server. The bearer token comes from THROWMAP_TOKEN or from the file
# named by THROWMAP_TOKEN_FILE (a secret mount), never from the command line, where any
# user of the host could read it in the process list.
set -eu
if [ -n "${THROWMAP_TOKEN_FILE:-}" ]; then
  if [ ! -r "$THROWMAP_TOKEN_FILE" ]; then
    echo "throwmap-entrypoint: THROWMAP_TOKEN_FILE '$THROWMAP_TOKEN_FILE' is not a readable file" >&2
    exit 2
  fi
  THROWMAP_TOKEN=$(cat "$THROWMAP_TOKEN_FILE")   # $(...) drops the trailing newline
  if [ -z "$THROWMAP_TOKEN" ]; then
    echo "throwmap-entrypoint: THROWMAP_TOKEN_FILE '$THROWMAP_TOKEN_FILE' is empty" >&2
    exit 2
  fi
  export THROWMAP_TOKEN
fi
exec throwmap-server --host "${THROWMAP_HOST:-0.0.0.0}" --port "${THROWMAP_PORT:-8080}" \
  --data-dir "${THROWMAP_DATA_DIR:-/data}" "$@"
