#!/usr/bin/env bash
# Set up (idempotent) and start the web explorer on the embedded default
# (local process pool, SQLite file).  Arguments go to `crackscope serve`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec bash scripts/serve.sh "$@"
