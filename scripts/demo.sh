#!/usr/bin/env bash
# The main job: set up, then run `symsup demo` on its defaults (extra arguments are passed on).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/symsup demo "$@"
