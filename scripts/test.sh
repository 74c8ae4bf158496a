#!/usr/bin/env bash
# Set up (idempotent) and run the default test suite; extra arguments go to pytest.
#   scripts/test.sh            the default suite (its wall time: docs/performance.md, "The test suite")
#   scripts/test.sh -m slow    the long physics runs
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
exec .venv/bin/python -m pytest "$@"
