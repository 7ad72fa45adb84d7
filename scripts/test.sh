#!/usr/bin/env bash
# The test suite: set up, then run pytest (fast tests; add `-m slow` for the long ones).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/python -m pytest "$@"
